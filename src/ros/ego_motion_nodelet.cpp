// radar_slam/EgoMotionNodelet: the Doppler ego-motion as a nodelet.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "radar_slam/ros/ego_motion_ros.h"

namespace radar_slam {
class EgoMotionNodelet : public nodelet::Nodelet {
 private:
  void onInit() override { impl_ = std::make_unique<EgoMotionRos>(getNodeHandle(), getPrivateNodeHandle()); }
  std::unique_ptr<EgoMotionRos> impl_;
};
}  // namespace radar_slam

PLUGINLIB_EXPORT_CLASS(radar_slam::EgoMotionNodelet, nodelet::Nodelet)
