// The CAN-to-PointCloud aggregator core (no ROS): per-unit cycle assembly,
// measurement times, the transform to base_link and one aggregated cloud per
// cycle of all units; vehicle twist from the speed and yaw-rate frames.
//
// Cycle assembly (Continental ARS408 documentation): a unit's status frame
// opens a cycle and announces N detections; the N detection frames follow,
// then, when the unit's SendQuality is on, N quality frames (a quality frame
// before its detection is held and matched, so either order is accepted).
// Whether a unit sends quality is learned per unit: RadarState's SendQuality
// when the unit sends RadarState, else whether its last cycle carried quality
// (until that is known, a cycle whose detections are in waits `quality_wait`
// for a first quality frame, which on the documented bus follows at once). The cycle closes when its N detections
// and, for a unit that sends quality, their N quality frames are in; at the
// unit's next status frame; or at `cycle_timeout`. It is short when
// detections are missing; a short cycle is published and counted, never
// dropped.
//
// Vehicle frames: with a per-sensor mapping the vehicle sends one copy of
// speed and yaw rate per sensor id. One copy is read (`vehicle_sensor_id`, or
// auto: the first copy seen, kept while it keeps coming), so four copies
// make one twist per vehicle update; the other copies are counted as
// vehicle_copy_ignored.
//
// Books: after finish(), stats().frames == used + the frames rejected by
// reason (time_backwards is an event, not a frame rejection). A jump back in
// time publishes what was assembled before it, then resets the assembly.
//
// Aggregation: closed unit cycles gather in a pending cloud, which is
// published when every configured unit has contributed, when a unit comes
// round again before the others, or one period plus the cycle timeout after
// its first cycle (a silent unit then shows in `missing_unit`).
//
// Everything is driven by the frames' own timestamps, so a replay gives the
// same clouds as the live run; `flush(now)` lets a live node close cycles
// when the bus goes quiet.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "radar_slam/aggregator/options.h"
#include "radar_slam/aggregator/types.h"
#include "radar_slam/can/frame.h"
#include "radar_slam/can/radar_protocol.h"
#include "radar_slam/config.h"

namespace radar_slam {

// Why a frame was rejected. Every rejection is counted by reason and unit.
enum class Reject : uint8_t {
  kUnknownId,             // not a mapped message (ignored, counted)
  kWrongDlc,              // known id, wrong payload length
  kOutOfRange,            // a signal outside its DBC [min|max]
  kUnitNotConfigured,     // a radar sensor id no configured unit has
  kWrongInterface,        // the sensor id belongs to a unit on another interface
  kNoCycle,               // a detection with no open cycle
  kExtraDetection,        // more detections than the status frame announced
  kDuplicateDetection,    // the same detection id twice in a cycle
  kOutOfOrderDetection,   // a detection id lower than the previous one
  kQualityWithoutDetection,
  kYawWithoutSpeed,       // a yaw-rate frame with no recent speed frame
  kTimeBackwards,         // a frame more than `backwards_tolerance` older than the last
  kCanFrameType,          // RTR, error or FD frame where a classic data frame is mapped
  kDuplicateFrame,        // the same id and payload at the same time on the same interface again
  kObjectList,            // the unit sends its object list (output type objects), not clusters
  kVehicleCopyIgnored,    // a vehicle frame at another sensor id than the one read (ignored, counted)
  kLateQuality,           // a quality frame after its cycle closed (the unit just turned quality on)
  kCount
};
const char* rejectName(Reject r);
// Frames that are ignored by design (unknown_id, vehicle_copy_ignored) are not errors.
bool isError(Reject r);
// time_backwards is counted per event; the frame itself is still processed.
bool isFrameReject(Reject r);
constexpr size_t kRejectCount = static_cast<size_t>(Reject::kCount);

struct UnitStats {
  uint64_t cycles = 0;
  uint64_t short_cycles = 0;
  uint64_t detections = 0;
  uint64_t quality_frames = 0;           // matched to a detection
  uint64_t cycles_missing_quality = 0;   // all detections in, but not all their quality frames
  uint64_t padded_frames = 0;            // longer than the DBC message (decoded the same)
  uint64_t missing_in_cloud = 0;  // clouds published without this unit
  Time last_cycle = -1.0;
  int sends_quality = -1;  // learned from the bus: -1 not yet known, 0 no, 1 yes
  // The latest RadarState and VersionID of the unit.
  uint64_t state_frames = 0, version_frames = 0;
  Time state_stamp = -1.0;
  can::RadarStateFields state;
  can::VersionFields version;
  std::array<uint64_t, kRejectCount> rejected{};
};

struct AggregatorStats {
  uint64_t frames = 0;
  uint64_t used = 0;    // decoded and used
  uint64_t padded = 0;  // of which longer than the DBC message
  uint64_t clouds = 0;
  uint64_t twists = 0;
  uint64_t resets = 0;  // time jumped backwards
  std::array<uint64_t, kRejectCount> rejected{};
  std::vector<UnitStats> units;  // by position in VehicleConfig::units
};

class Aggregator {
 public:
  struct Output {
    std::vector<UnitCycle> cycles;  // closed unit cycles (radar/detections)
    std::vector<Cloud> clouds;      // radar/points
    std::vector<VehicleTwist> twists;
    void clear() {
      cycles.clear();
      clouds.clear();
      twists.clear();
    }
  };
  // Called on every rejection with the reason and a detail naming the id or signal.
  using RejectHook = std::function<void(Reject, const can::Received&, const std::string& detail)>;

  // With the configuration's own options (its `aggregation:` section) or others.
  Aggregator(const VehicleConfig& config, const can::RadarProtocol& protocol)
      : Aggregator(config, protocol, config.aggregation) {}
  Aggregator(const VehicleConfig& config, const can::RadarProtocol& protocol, const AggregatorOptions& options);

  void push(const can::Received& r, Output& out);
  // Closes what is due at time `now` (live nodes call this when the bus is quiet).
  void flush(Time now, Output& out);
  // End of input: closes every open cycle and publishes the pending cloud.
  void finish(Output& out);
  // Starts over for a deliberate restart of the input (a looping replay):
  // assembly state and the time reference are cleared, statistics kept.
  void restart();

  void setRejectHook(RejectHook hook) { hook_ = std::move(hook); }
  const AggregatorStats& stats() const { return stats_; }
  const VehicleConfig& config() const { return config_; }
  Time lastStamp() const { return last_stamp_; }

 private:
  struct OpenCycle {
    bool open = false;
    UnitCycle cycle;
    int last_id = -1;
    std::array<uint64_t, 4> seen{};  // detection ids 0..255
    unsigned with_quality = 0;       // detections with their quality frame
    Time last_detection = -1.0;      // receive time of the last detection frame
    std::vector<can::QualityFields> early_quality;  // quality before its detection
    std::vector<can::Received> early_frames;        // (for the reject hook)
    bool last_closed_complete = false;
    Time last_closed_status = -1.0;
    std::array<uint64_t, 4> last_closed_ids{};  // detection ids of the last closed cycle
  };
  struct UnitGeom {
    double c = 1, s = 0, x = 0, y = 0, z = 0;
  };

  // Counts a rejection; `detail()` (a callable returning the one-line
  // reason) is called only when a reject hook is set.
  template <class Detail>
  void reject(Reject why, int unit_pos, const can::Received& r, const Detail& detail);
  void rejectHeldQuality(int unit_pos, const char* why);  // the quality frames held for a detection
  // A quality frame still held for a detection that never came is rejected
  // with held_quality_why as its detail's end.
  static constexpr const char* kNoSuchDetection = " (no such detection in the cycle)";
  void closeCycle(int unit_pos, bool short_cycle, Output& out, const char* held_quality_why = kNoSuchDetection);
  void closeAll(const char* held_quality_why, Output& out);  // every open cycle, then the pending cloud
  void maybeClose(int unit_pos, Output& out);
  bool expectQuality(int unit_pos) const;
  bool qualityUnknown(int unit_pos) const;
  // push()'s steps: the time reference, refusals before the unit is known,
  // then one handler per kind of frame.
  void noteTime(const can::Received& r, Time t, Output& out);
  bool rejectedUnmapped(const can::Classified& cls, const can::Received& r);
  bool rejectedDuplicate(const can::Received& r);
  void pushVehicle(const can::Classified& cls, const can::Received& r, Time t, Output& out);
  void pushUnitInfo(const can::Classified& cls, int pos, const can::Received& r, Time t);
  void pushStatus(int pos, const can::Received& r, Time t, Output& out);
  void pushDetection(int pos, const can::Received& r, Time t, Output& out);
  void pushQuality(int pos, const can::Received& r, Time t, Output& out);
  // The one decode-or-reject step: true when decoded, else rejected as
  // wrong_dlc or signal_out_of_range with the decoder's reason.
  bool decodedOrRejected(can::DecodeStatus st, int pos, const can::Received& r, const std::string& why);
  // A frame used (and counted as padded when longer than its DBC message).
  void accept(can::FrameKind kind, int pos, const can::Received& r);
  void countPadding(can::FrameKind kind, int pos, const can::Received& r);
  bool duplicateFrame(const can::Received& r);
  void addToCloud(int unit_pos, const UnitCycle& c, Output& out);
  void publishPending(Output& out);
  void expire(Time now, Output& out);
  void reset();
  int unitPosition(const can::Received& r, int sensor_id);

  VehicleConfig config_;
  const can::RadarProtocol& protocol_;
  AggregatorOptions options_;
  RejectHook hook_;
  AggregatorStats stats_;
  std::vector<OpenCycle> open_;
  std::vector<UnitGeom> geom_;

  // The pending cloud.
  Cloud pending_;
  std::vector<Time> pending_point_time_;  // measurement time per point
  std::vector<bool> pending_has_unit_;
  Time pending_first_ = -1.0;  // status stamp of the first cycle in it

  Time last_stamp_ = -1.0;
  Time last_speed_stamp_ = -1.0;
  double last_speed_ = 0.0;
  int vehicle_copy_ = -1;  // the sensor id whose vehicle frames are read (-1: none yet)

  // Frames seen at the current receive time (duplicate detection).
  int64_t same_time_us_ = -1;
  std::vector<can::Received> same_time_;
};

}  // namespace radar_slam
