// radar_configure's logic, free of ROS and of the bus: the RadarConfiguration
// request from the command line, the "is the vehicle moving" check on the
// speed frames heard, and the confirmation from the unit's next RadarState.
#pragma once

#include <string>
#include <vector>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/can/radar_protocol.h"

namespace radar_slam {
namespace can {

// What the user asked for, with the unit it goes to.
struct ConfigureRequest {
  int unit_sensor_id = -1;  // the unit's current sensor id (the frame's id offset)
  RadarConfigRequest fields;
};

// Listens to a bus (live or a log) for the vehicle's speed and the unit's RadarState.
class ConfigureListener {
 public:
  ConfigureListener(const RadarProtocol& protocol, int sensor_id) : protocol_(protocol), sensor_id_(sensor_id) {}
  void push(const Received& r);
  void setSensorId(int id) { sensor_id_ = id; }

  bool heardSpeed() const { return speed_frames_ > 0; }
  double lastSpeed() const { return last_speed_; }     // m/s
  uint32_t lastSpeedId() const { return last_speed_id_; }
  bool heardState() const { return state_frames_ > 0; }
  const RadarStateFields& state() const { return state_; }
  uint64_t stateFrames() const { return state_frames_; }

 private:
  const RadarProtocol& protocol_;
  int sensor_id_;
  uint64_t speed_frames_ = 0, state_frames_ = 0;
  double last_speed_ = 0.0;
  uint32_t last_speed_id_ = 0;
  RadarStateFields state_;
};

// The fields of `state` that differ from what `r` asked for, one
// "name: asked X, unit reports Y" each (empty: confirmed).
std::vector<std::string> configurationMismatches(const RadarConfigRequest& r, const RadarStateFields& state,
                                                 int cluster_output_type);

}  // namespace can
}  // namespace radar_slam
