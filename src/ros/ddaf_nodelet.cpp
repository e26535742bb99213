// radar_slam/DdafNodelet: radar/points -> scan (DDAF or closest) as a nodelet.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "radar_slam/ros/ddaf_ros.h"

namespace radar_slam {
class DdafNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      impl_ = std::make_unique<DdafRos>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("ddaf: %s", e.what());
      throw;
    }
  }
  std::unique_ptr<DdafRos> impl_;
};
}  // namespace radar_slam

PLUGINLIB_EXPORT_CLASS(radar_slam::DdafNodelet, nodelet::Nodelet)
