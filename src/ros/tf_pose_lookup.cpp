#include "radar_slam/ros/tf_pose_lookup.h"

#include <tf2/exceptions.h>

#include "radar_slam/ros/conversions.h"

namespace radar_slam {

bool TfPoseLookup::at(Time t, Pose2D& out) const {
  try {
    const auto tf = tf_.lookupTransform(parent_, child_, ros_conv::toRos(t));
    out = ros_conv::fromTransform(tf.transform);
    return true;
  } catch (const tf2::TransformException& e) {
    error_ = e.what();
    return false;
  }
}

bool TfPoseLookup::empty() const { return !tf_.canTransform(parent_, child_, ros::Time(0)); }

Time TfPoseLookup::latest() const {
  try {
    return ros_conv::fromRos(tf_.lookupTransform(parent_, child_, ros::Time(0)).header.stamp);
  } catch (const tf2::TransformException& e) {
    error_ = e.what();
    return 0.0;
  }
}

Time TfPoseLookup::earliest() const {
  // tf2 keeps cache_time of history; what is older has been dropped.
  return latest() - const_cast<tf2::BufferCore&>(tf_).getCacheLength().toSec();  // a getter, not const in tf2
}

}  // namespace radar_slam
