#include "radar_slam/can/radar_configure.h"

#include <cmath>

namespace radar_slam {
namespace can {

void ConfigureListener::push(const Received& r) {
  const Classified c = protocol_.classify(r.frame);
  if (c.kind == FrameKind::kSpeed) {
    double v = 0.0;
    if (protocol_.decodeSpeed(r.frame, v) == DecodeStatus::kOk) {
      ++speed_frames_;
      last_speed_ = v;
      last_speed_id_ = r.frame.id;
    }
  } else if (c.kind == FrameKind::kRadarState && c.sensor_id == sensor_id_) {
    RadarStateFields s;
    if (protocol_.decodeRadarState(r.frame, s) == DecodeStatus::kOk) {
      ++state_frames_;
      state_ = s;
    }
  }
}

std::vector<std::string> configurationMismatches(const RadarConfigRequest& r, const RadarStateFields& s,
                                                 int cluster_output_type) {
  (void)cluster_output_type;
  std::vector<std::string> out;
  auto cmp = [&](const char* name, double asked, double got) {
    if (asked < 0.0) return;
    if (got < 0.0) {
      out.push_back(std::string(name) + ": asked " + std::to_string(asked) + ", the RadarState mapping has no such field");
    } else if (std::fabs(asked - got) > 1e-6) {
      char b[160];
      std::snprintf(b, sizeof(b), "%s: asked %g, unit reports %g", name, asked, got);
      out.push_back(b);
    }
  };
  cmp("sensor id", r.sensor_id, s.sensor_id);
  cmp("output type", r.output_type, s.output_type);
  cmp("send quality", r.send_quality, s.send_quality);
  cmp("send extended info", r.send_ext_info, s.send_ext_info);
  cmp("max distance", r.max_distance, s.max_distance);
  cmp("RCS threshold", r.rcs_threshold, s.rcs_threshold);
  cmp("radar power", r.radar_power, s.radar_power);
  cmp("sort index", r.sort_index, s.sort_index);
  return out;
}

}  // namespace can
}  // namespace radar_slam
