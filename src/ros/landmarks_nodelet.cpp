// radar_slam/LandmarksNodelet: the corner-reflector landmarks as a nodelet.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "radar_slam/ros/landmarks_ros.h"

namespace radar_slam {
class LandmarksNodelet : public nodelet::Nodelet {
 private:
  void onInit() override { impl_ = std::make_unique<LandmarksRos>(getNodeHandle(), getPrivateNodeHandle()); }
  std::unique_ptr<LandmarksRos> impl_;
};
}  // namespace radar_slam

PLUGINLIB_EXPORT_CLASS(radar_slam::LandmarksNodelet, nodelet::Nodelet)
