// The radar protocol: a DBC plus a small mapping file (config/ars408_mapping.yaml)
// that says which messages open a cycle and carry detections, which signals
// are position, range rate and RCS, and where the vehicle's speed and yaw rate
// are. Another radar needs another DBC and mapping, not code.
//
// Decoding and encoding both go through the compiled DBC signal codecs, so the
// simulator writes exactly the frames the aggregator reads.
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

enum class FrameKind : uint8_t { kUnknown, kCycleStart, kDetection, kQuality, kSpeed, kYawRate };

struct Classified {
  FrameKind kind = FrameKind::kUnknown;
  int sensor_id = -1;  // for radar messages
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

  // Encoders for the simulator. Return false when a value does not fit.
  bool encodeStatus(int sensor_id, unsigned count, unsigned counter, Frame& out) const;
  bool encodeDetection(int sensor_id, const DetectionFields& d, Frame& out) const;
  bool encodeSpeed(double speed_mps, Frame& out) const;
  bool encodeYawRate(double yaw_rate_rps, Frame& out) const;

  bool qualityPerCycle() const { return quality_per_cycle_; }
  bool hasQuality() const { return quality_.present; }
  uint32_t radarId(const std::string& message_kind, int sensor_id) const;

  // Quantisation step of the position signals (m), for the simulator.
  double positionStep() const;

 private:
  struct Msg {
    bool present = false;
    uint32_t base_id = 0;
    bool extended = false;
    unsigned dlc = 0;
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

  Msg status_, detection_, quality_, speed_msg_, yaw_msg_;
  std::vector<Sig> count_sigs_;
  Sig counter_sig_;
  bool polar_ = false;
  bool radial_ = false;
  Sig det_id_, det_x_, det_y_, det_range_, det_azimuth_, det_vx_, det_vy_, det_rr_, det_rcs_, det_dyn_;
  double azimuth_scale_ = 1.0;
  Sig q_id_, q_dlong_, q_dlat_, q_vlong_, q_vlat_, q_pdh0_, q_ambig_, q_invalid_;
  bool quality_per_cycle_ = false;
  Sig speed_, speed_dir_, yaw_;
  int backward_value_ = 2;
  double speed_scale_ = 1.0, yaw_scale_ = 1.0;
};

}  // namespace can
}  // namespace radar_slam
