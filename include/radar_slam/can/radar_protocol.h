// The radar protocol: a DBC plus a small mapping file (config/ars408_mapping.yaml)
// that says which messages open a cycle and carry detections, which signals
// are position, range rate and RCS, and where the vehicle's speed and yaw rate
// are. Another radar needs another DBC and mapping, not code.
//
// Decoding and encoding both go through the compiled DBC signal codecs, so the
// simulator writes exactly the frames the aggregator reads.
//
// DLC: a frame is decoded when it is at least as long as the message's DBC
// signals need; a longer frame (padded to 8 by some gateways and loggers) is
// decoded the same and reported as padded; a shorter one is kWrongDlc.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "radar_slam/can/codec.h"
#include "radar_slam/can/dbc.h"

namespace radar_slam {
namespace can {

enum class FrameKind : uint8_t {
  kUnknown,
  kCycleStart,
  kDetection,
  kQuality,
  kSpeed,
  kYawRate,
  kRadarState,  // the unit's configuration and faults (ARS408 RadarState)
  kVersion,     // firmware version (ARS408 VersionID)
  kObjectList,  // a message of the other output type (ARS408 object list): not decoded
  kCount
};

struct Classified {
  FrameKind kind = FrameKind::kUnknown;
  int sensor_id = -1;  // radar messages, and vehicle messages when they are per sensor
};

struct StatusFields {
  unsigned count = 0;    // detections announced for this cycle
  unsigned counter = 0;  // measurement cycle counter
};

struct DetectionFields {
  unsigned id = 0;        // detection (cluster) id within the cycle
  double x = 0, y = 0;    // m, sensor frame
  double range = 0;       // m
  double azimuth = 0;     // rad, counter-clockwise from boresight
  double vx = 0, vy = 0;  // m/s relative velocity (0 when the protocol has only radial)
  double range_rate = 0;  // m/s, positive receding
  double rcs = 0;         // dBsm
  int dyn_prop = -1;
};

struct QualityFields {
  unsigned id = 0;
  double dist_long_rms = -1, dist_lat_rms = -1, vrel_long_rms = -1, vrel_lat_rms = -1;  // raw codes
  int pdh0 = -1, ambig_state = -1, invalid_state = -1;
};

// RadarState: -1 where the mapping has no signal for the field.
struct RadarStateFields {
  int output_type = -1;  // raw OutputTypeCfg (ARS408: 0 none, 1 objects, 2 clusters)
  int send_quality = -1, send_ext_info = -1;
  double max_distance = -1;  // m
  int sensor_id = -1;
  int motion_rx = -1;  // 0 input ok, 1 speed missing, 2 yaw rate missing, 3 both missing
  int sort_index = -1, radar_power = -1, rcs_threshold = -1, ctrl_relay = -1;
  int nvm_read = -1, nvm_write = -1;
  int persistent_error = -1, interference = -1, temperature_error = -1, temporary_error = -1, voltage_error = -1;
};

struct VersionFields {
  int major = -1, minor = -1, patch = -1, extended_range = -1, country_code = -1;
};

// A RadarConfiguration request: fields at -1 are left as they are (their
// _valid bit stays 0).
struct RadarConfigRequest {
  int sensor_id = -1;     // the new sensor id, 0..7
  int output_type = -1;   // raw (ARS408: 1 objects, 2 clusters)
  int send_quality = -1, send_ext_info = -1;
  double max_distance = -1;  // m
  int rcs_threshold = -1;    // 0 standard, 1 high sensitivity
  int radar_power = -1, sort_index = -1;
  int store_in_nvm = -1;     // 1: the unit keeps the settings over a power cycle
};

enum class DecodeStatus : uint8_t { kOk, kWrongDlc, kOutOfRange };

class RadarProtocol {
 public:
  // Throws ConfigError naming the file and field (a DBC without the mapped
  // signals, a malformed mapping) or DbcError naming the DBC line.
  static RadarProtocol load(const std::string& dbc_path, const std::string& mapping_path);
  RadarProtocol(const Database& db, const std::string& mapping_yaml, const std::string& mapping_source);

  Classified classify(const Frame& f) const {
    if (!f.extended && !f.fd && !f.rtr && !f.error) {
      const auto& e = sff_[f.id & kSffMask];
      return {e.kind, e.sensor_id};
    }
    if (f.rtr || f.error) return {};
    const auto it = eff_.find(f.id);
    return it == eff_.end() ? Classified{} : it->second;
  }

  // On failure `bad_signal` names the signal (or the message, for the DLC).
  DecodeStatus decodeStatus(const Frame& f, StatusFields& out, std::string* bad_signal = nullptr) const;
  DecodeStatus decodeDetection(const Frame& f, DetectionFields& out, std::string* bad_signal = nullptr) const;
  DecodeStatus decodeQuality(const Frame& f, QualityFields& out, std::string* bad_signal = nullptr) const;
  DecodeStatus decodeSpeed(const Frame& f, double& speed_mps, std::string* bad_signal = nullptr) const;
  DecodeStatus decodeYawRate(const Frame& f, double& yaw_rate_rps, std::string* bad_signal = nullptr) const;
  DecodeStatus decodeRadarState(const Frame& f, RadarStateFields& out, std::string* bad_signal = nullptr) const;
  DecodeStatus decodeVersion(const Frame& f, VersionFields& out, std::string* bad_signal = nullptr) const;

  // The DBC length of the message a frame of this kind carries (0: unmapped);
  // a frame longer than this is padded.
  unsigned dbcLength(FrameKind k) const;
  // The bytes its signals need: shorter frames are kWrongDlc.
  unsigned neededLength(FrameKind k) const;

  // Encoders for the simulator. Return false when a value does not fit.
  bool encodeStatus(int sensor_id, unsigned count, unsigned counter, Frame& out) const;
  bool encodeDetection(int sensor_id, const DetectionFields& d, Frame& out) const;
  // Fields < 0 are left 0. False without a quality message or when a value does not fit.
  bool encodeQuality(int sensor_id, const QualityFields& q, Frame& out) const;
  // sensor_id: the copy at base + (id << shift) when vehicle frames are per sensor.
  bool encodeSpeed(double speed_mps, Frame& out, int sensor_id = 0) const;
  bool encodeYawRate(double yaw_rate_rps, Frame& out, int sensor_id = 0) const;
  bool encodeRadarState(int sensor_id, const RadarStateFields& s, Frame& out) const;
  bool encodeVersion(int sensor_id, const VersionFields& v, Frame& out) const;
  // RadarConfiguration to the unit at `sensor_id` (its current id). Returns
  // false with `why` naming the field when a value does not fit or the
  // mapping has no configuration message.
  bool encodeConfiguration(int sensor_id, const RadarConfigRequest& r, Frame& out, std::string* why = nullptr) const;

  // Whether a cycle waits for one quality frame per detection: kAuto learns
  // it per unit from the bus (and RadarState's SendQuality when mapped).
  enum class QualityExpect : uint8_t { kAuto, kAlways, kNever };
  QualityExpect qualityExpect() const { return quality_expect_; }
  bool hasQuality() const { return quality_.present; }
  bool hasRadarState() const { return state_.present; }
  bool hasConfiguration() const { return config_msg_.present; }
  bool vehiclePerSensor() const { return vehicle_per_sensor_; }
  // The RadarState output type value that means "clusters" (the list we read).
  int clusterOutputType() const { return cluster_output_type_; }
  // message_kind: status, detection, quality, state, version, configuration.
  uint32_t radarId(const std::string& message_kind, int sensor_id) const;
  int sensorIdBits() const { return static_cast<int>(sensor_bits_); }

  // Quantisation step of the position signals (m), for the simulator.
  double positionStep() const;

 private:
  struct Msg {
    bool present = false;
    uint32_t base_id = 0;
    bool extended = false;
    unsigned dlc = 0;   // DBC length
    unsigned need = 0;  // bytes the DBC signals reach
    std::string name;
  };
  struct Sig {
    bool present = false;
    SignalCodec codec;
  };
  Sig bind(const Database& db, const Msg& m, const std::string& signal, const std::string& field,
           const std::string& source, bool required) const;
  Msg bindMessage(const Database& db, const std::string& name, const std::string& field,
                  const std::string& source) const;
  void addId(uint32_t id, bool extended, Classified c, const std::string& source);
  DecodeStatus check(const Msg& m, const Frame& f, std::string* bad) const;
  bool value(const Sig& s, const Frame& f, double& v, std::string* bad, bool& ok) const;

  unsigned sensor_shift_ = 4;
  unsigned sensor_bits_ = 3;
  std::array<Classified, kSffMask + 1> sff_{};
  std::unordered_map<uint32_t, Classified> eff_;

  Msg status_, detection_, quality_, speed_msg_, yaw_msg_, state_, version_, config_msg_;
  std::vector<Msg> object_msgs_;
  // Member pointers, not addresses: a copied or moved protocol (a node's
  // make_unique<RadarProtocol>(load(...))) reads its own messages, not those
  // of the object it came from.
  std::array<Msg RadarProtocol::*, static_cast<size_t>(FrameKind::kCount)> by_kind_{};
  const Msg* byKind(FrameKind k) const;
  std::vector<Sig> count_sigs_;
  Sig counter_sig_;
  bool polar_ = false;
  bool radial_ = false;
  Sig det_id_, det_x_, det_y_, det_range_, det_azimuth_, det_vx_, det_vy_, det_rr_, det_rcs_, det_dyn_;
  double azimuth_scale_ = 1.0;
  Sig q_id_, q_dlong_, q_dlat_, q_vlong_, q_vlat_, q_pdh0_, q_ambig_, q_invalid_;
  QualityExpect quality_expect_ = QualityExpect::kAuto;
  Sig speed_, speed_dir_, yaw_;
  bool vehicle_per_sensor_ = false;
  int cluster_output_type_ = 2;
  // RadarState, VersionID and RadarConfiguration signals by field name.
  std::vector<std::pair<std::string, Sig>> state_sigs_, version_sigs_, config_sigs_;
  const Sig* field(const std::vector<std::pair<std::string, Sig>>& v, const char* name) const;
  int backward_value_ = 2;
  double speed_scale_ = 1.0, yaw_scale_ = 1.0;
};

}  // namespace can
}  // namespace radar_slam
