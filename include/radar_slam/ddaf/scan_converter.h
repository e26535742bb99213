// Radar clouds to LaserScan: DDAF (thesis §4.4.2) and the standard
// closest-point converter (thesis Algorithm 1) behind one interface and one
// timing stage, free of ROS.
//
// Timing (README, Conventions, "The timing contract"): every buffered detection is kept
// in odom, moved there at its own measurement time. A scan has N beams;
// in `sweep` mode beam i is at stamp + i * scan_time / N, in `instant` mode
// all beams are at stamp. Each detection is expressed in base_link as it was
// at the time of the beam it falls in, and binned there. The stamp is chosen
// so that the last beam is at the newest detection's time, so the odometry
// needed is exactly the odometry needed to place the newest detection.
//
// DDAF: per sector, the radial bin (bin_length) of highest density (count
// over the annulus-sector area) is chosen; fewer than `lnib` detections ->
// +Inf; range = mean range of its detections; intensity = their maximum RCS
// (dBsm is not averaged). Closest: per sector the nearest detection of the
// latest cloud, its RCS.
#pragma once

#include <cstdint>
#include <vector>

#include "radar_slam/cloud.h"
#include "radar_slam/ddaf/cell_locator.h"
#include "radar_slam/ddaf/options.h"
#include "radar_slam/ddaf/sector_lookup.h"
#include "radar_slam/geometry.h"
#include "radar_slam/scan.h"

namespace radar_slam {

// The point a beam stands for: its range at its angle, at its own time, in odom.
struct BeamPoint {
  float x = 0, y = 0, z = 0;  // m, odom
  float rcs = 0;              // dBsm
  float t = 0;                // s, beam time minus scan stamp
};

struct ScanOutput {
  Scan scan;                        // in base_link
  std::vector<BeamPoint> points;    // one per finite beam, in odom
  std::vector<uint32_t> used_tags;  // tags of the detections that make the finite beams (if tags were given)
};

struct ConverterStats {
  uint64_t clouds = 0;            // clouds accepted into the buffer
  uint64_t detections = 0;        // finite detections accepted
  uint64_t non_finite = 0;        // NaN/Inf detections dropped
  uint64_t below_min_rcs = 0;     // detections weaker than min_rcs, not binned
  uint64_t dropped_no_odom = 0;   // clouds dropped: no odometry at their detection times
  uint64_t resets = 0;            // time went backwards: buffer cleared
  uint64_t scans = 0;
  uint64_t beams_valid = 0;       // finite beams over all scans (the thesis's detection count)
};

class ScanConverter {
 public:
  enum class Status {
    kScan,          // `out` holds a new scan
    kBuffering,     // accepted; DDAF waits for a full buffer
    kNeedOdometry,  // odometry does not reach the newest detection yet: call again later
    kNoOdometry,    // odometry will never cover it (too old): dropped and counted
    kTimeBackwards  // the cloud is older than the last: buffer cleared, cloud taken as the first
  };

  // Throws std::invalid_argument naming a parameter out of range.
  explicit ScanConverter(const ConverterOptions& options);

  // `tags`, if given, has one entry per cloud point; the tags of detections
  // that reach finite beams come back in out.used_tags.
  Status addCloud(const Cloud& cloud, const PoseLookup& odom, ScanOutput& out,
                  const std::vector<uint32_t>* tags = nullptr);

  void clear();
  const ConverterOptions& options() const { return o_; }
  const ConverterStats& stats() const { return stats_; }
  size_t bufferFill() const { return slots_used_; }
  Time lastCloudStamp() const { return last_stamp_; }

 private:
  struct Slot {  // one buffered cloud: its detections are the next n after the older clouds'
    size_t n = 0;
    Time newest = 0.0;
  };
  static constexpr size_t kPad = 8;  // harmless points after the last: the vector loop reads whole groups
  bool insert(const Cloud& cloud, const PoseLookup& odom, const std::vector<uint32_t>* tags, Time& newest,
              Status& why);
  void reservePoints(size_t n);
  size_t makeRoom(size_t m);
  void makeScan(const PoseLookup& odom, Time newest, ScanOutput& out, bool want_tags);
  void beamFrames(const PoseLookup& odom, Time stamp, double dt);
  void binDdaf();
  void binClosest();
  const Slot& slotAge(size_t k) const { return slots_[(head_ + slots_.size() - 1 - k) % slots_.size()]; }

  ConverterOptions o_;
  int n_beams_;
  int n_bins_;
  int row_stride_;  // cells per sector row: n_bins_ rounded up to 8 (vector rows)
  double alpha_;
  SectorLookup sectors_;
  std::vector<Slot> slots_;  // ring of the buffered clouds
  size_t head_ = 0;          // next slot to write (the oldest, once the ring is full)
  size_t slots_used_ = 0;
  // The buffered detections in odom, oldest cloud first, contiguous in
  // [first_, end_) (structure of arrays): one pass of the vector loop over
  // all of them. A new cloud is written at end_, the oldest leaves by moving
  // first_; when the end is reached the live points move to the front.
  std::vector<float> x_, y_, rcs_;
  std::vector<uint32_t> tag_;
  size_t first_ = 0, end_ = 0;
  Time last_stamp_ = -1.0;
  ConverterStats stats_;

  // Scratch, reused every scan: no allocation in the hot loop.
  CellGrid grid_;
  std::vector<Pose2D> beam_pose_;
  std::vector<BeamRecord> beam_rec_;  // per beam: frame at its time (per scan), sector edges (fixed)
  std::vector<float> beam_cos_, beam_sin_;            // beam centre directions in base_link
  std::vector<float> beam_x_, beam_y_;                // base_link's position in odom at each beam time
  std::vector<int32_t> point_cell_;                   // per buffered point: its cell (grid_.outside() if none)
  std::vector<float> point_range_;                    // per buffered point: its range at its beam's time
  // DDAF cells ((n_beams + 1) rows of row_stride_, the last for detections
  // out of range): the counts alone (densestBins reads them as vectors), and
  // per cell {sum of ranges, maximum RCS} side by side (one cache line per
  // update). Zero (maximum: -inf) between scans: densestBins clears the
  // counts it reads, the sums are reset after the output.
  std::vector<uint32_t> cell_count_;
  std::vector<float> cell_acc_;
  // Closest: per sector the nearest range, its RCS and the point's index.
  std::vector<float> closest_r_, closest_rcs_;
  std::vector<uint32_t> closest_idx_;
  std::vector<int> best_bin_;         // per sector: the chosen bin, -1 if none
  std::vector<uint32_t> best_count_;  // its detections
};

}  // namespace radar_slam
