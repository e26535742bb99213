// The rostests' one wait: true as soon as `p()` holds, polled every `step`
// seconds of wall time for at most `seconds` (or until ROS shuts down); then
// whatever `p()` says last.
#pragma once

#include <ros/ros.h>

template <typename Pred>
bool waitFor(Pred p, double seconds, double step = 0.01) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::WallTime::now() < end && ros::ok()) {
    if (p()) return true;
    ros::WallDuration(step).sleep();
  }
  return p();
}
