// radar_slam/CanAggregatorNodelet: the CAN aggregator as a nodelet.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "radar_slam/ros/aggregator_ros.h"

namespace radar_slam {

class CanAggregatorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      impl_ = std::make_unique<AggregatorRos>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("can_aggregator: %s", e.what());
      throw;
    }
  }
  std::unique_ptr<AggregatorRos> impl_;
};

}  // namespace radar_slam

PLUGINLIB_EXPORT_CLASS(radar_slam::CanAggregatorNodelet, nodelet::Nodelet)
