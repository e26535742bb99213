// rosparam through an option key table (OptionTable::read): each key read as
// its own type from the node's private namespace, the value left as it is
// when the parameter is not set.
#pragma once

#include <ros/node_handle.h>

#include <string>

namespace radar_slam {

struct RosParamReader {
  const ros::NodeHandle& pnh;
  template <class V>
  void operator()(const std::string& name, V& v) const {
    pnh.param(name, v, v);
  }
};

}  // namespace radar_slam
