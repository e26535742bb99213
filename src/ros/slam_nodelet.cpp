// radar_slam/MrptGraphslamNodelet: the SLAM as a nodelet.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "radar_slam/ros/slam_ros.h"

namespace radar_slam {
class MrptGraphslamNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      impl_ = std::make_unique<SlamRos>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("mrpt_graphslam: %s", e.what());
      throw;
    }
  }
  std::unique_ptr<SlamRos> impl_;
};
}  // namespace radar_slam

PLUGINLIB_EXPORT_CLASS(radar_slam::MrptGraphslamNodelet, nodelet::Nodelet)
