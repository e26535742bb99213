// radar_slam/EkfNodelet: the dead-reckoning EKF as a nodelet.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "radar_slam/ros/ekf_ros.h"

namespace radar_slam {
class EkfNodelet : public nodelet::Nodelet {
 private:
  void onInit() override { impl_ = std::make_unique<EkfRos>(getNodeHandle(), getPrivateNodeHandle()); }
  std::unique_ptr<EkfRos> impl_;
};
}  // namespace radar_slam

PLUGINLIB_EXPORT_CLASS(radar_slam::EkfNodelet, nodelet::Nodelet)
