#include "radar_slam/offline/bag_odometry.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "radar_slam/ros/conversions.h"
#include "radar_slam/tum.h"

namespace radar_slam {

namespace {

const char* kOdometry = "nav_msgs/Odometry";

std::string fmt(const char* f, double v) {
  char b[48];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

// What is wrong with one pose ("" when nothing), and the reason's key.
// `what` names the pose's field, `rotation` its quaternion's.
std::string check(const ros::Time& stamp, const geometry_msgs::Point& p, const geometry_msgs::Quaternion& q,
                  const char* what, const char* rotation, std::string* reason) {
  const bool finite = std::isfinite(stamp.toSec()) && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
                      std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
  if (!finite) {
    *reason = "nan_or_inf";
    return std::string(what) + " is not finite (NaN/Inf refused)";
  }
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (std::fabs(n - 1.0) > 0.01) {
    *reason = "not_unit";
    return std::string(rotation) + " is not a unit quaternion (norm " + fmt("%.4g", n) + ")";
  }
  return "";
}

class Reader {
 public:
  Reader(BagOdometry& out, const std::string& bag_name, BadOdometry policy, std::ostream& tum)
      : out_(out), bag_(bag_name), policy_(policy), tum_(tum) {}

  // Refuses one pose: throws (kRefuseBag) or counts it under `reason` and
  // names the first (kSkip). `at`: "TOPIC message K" or "/tf message K
  // transform J (...)"; `problem`: what is wrong, naming the field.
  void refuse(const std::string& at, const std::string& reason, const std::string& problem) {
    const std::string line = bag_ + ": " + at + ": " + problem;
    if (policy_ == BadOdometry::kRefuseBag) throw std::runtime_error(line);
    if (out_.refusedTotal() == 0) out_.warnings.push_back(line);
    ++out_.refused[reason];
  }

  // Adds one pose after the time check; false when refused or a duplicate.
  bool add(const std::string& at, const ros::Time& stamp, const Pose2D& q) {
    const Time t = ros_conv::fromRos(stamp);
    if (!out_.poses.empty() && t < out_.poses.latest()) {
      refuse(at, "time_back", "header.stamp " + fmt("%.6f", t) + " is before the previous one (" +
                                  fmt("%.6f", out_.poses.latest()) + ")");
      return false;
    }
    if (!out_.poses.add(t, q)) {
      ++out_.duplicates;
      return false;
    }
    writeTumLine(tum_, t, q);
    return true;
  }

 private:
  BagOdometry& out_;
  const std::string& bag_;
  BadOdometry policy_;
  std::ostream& tum_;
};

}  // namespace

BagOdometry readBagOdometry(const rosbag::Bag& bag, const std::string& bag_name, const std::string& topic,
                            const std::string& odom_frame, const std::string& base_frame, BadOdometry policy,
                            std::ostream& tum) {
  BagOdometry out;
  Reader r(out, bag_name, policy, tum);
  {
    rosbag::View v(bag, rosbag::TopicQuery(topic));
    for (const rosbag::ConnectionInfo* c : v.getConnections())
      if (c->datatype != kOdometry)
        throw std::runtime_error(bag_name + ": topic '" + topic + "' is " + c->datatype + ", not " + kOdometry);
    size_t k = 0;
    for (const auto& m : v) {
      ++k;
      const auto od = m.instantiate<nav_msgs::Odometry>();
      if (!od) continue;
      const std::string at = topic + " message " + std::to_string(k);
      std::string reason;
      const std::string bad = check(od->header.stamp, od->pose.pose.position, od->pose.pose.orientation, "pose.pose",
                                     "pose.pose.orientation", &reason);
      if (!bad.empty()) {
        r.refuse(at, reason, bad);
        continue;
      }
      if (!od->child_frame_id.empty() && od->child_frame_id != base_frame) {
        r.refuse(at, "child_frame", "child_frame_id '" + od->child_frame_id + "' is not '" + base_frame + "'");
        continue;
      }
      if (r.add(at, od->header.stamp, ros_conv::fromPose(od->pose.pose))) {
        const double var = od->pose.covariance[35];
        if (std::isfinite(var) && var > 0.0) out.yaw_variance.push_back({ros_conv::fromRos(od->header.stamp), var});
      }
    }
  }
  out.source = topic;
  if (out.poses.empty() && out.refusedTotal() == 0) {
    out.source = "/tf";
    rosbag::View v(bag, rosbag::TopicQuery("/tf"));
    size_t k = 0;
    for (const auto& m : v) {
      ++k;
      const auto tf = m.instantiate<tf2_msgs::TFMessage>();
      if (!tf) continue;
      for (size_t j = 0; j < tf->transforms.size(); ++j) {
        const auto& t = tf->transforms[j];
        if (t.header.frame_id != odom_frame || t.child_frame_id != base_frame) continue;
        const std::string at = "/tf message " + std::to_string(k) + " transform " + std::to_string(j + 1) + " (" +
                               odom_frame + " -> " + base_frame + ")";
        geometry_msgs::Point p;
        p.x = t.transform.translation.x;
        p.y = t.transform.translation.y;
        p.z = t.transform.translation.z;
        std::string reason;
        const std::string bad = check(t.header.stamp, p, t.transform.rotation, "transform", "transform.rotation", &reason);
        if (!bad.empty()) {
          r.refuse(at, reason, bad);
          continue;
        }
        r.add(at, t.header.stamp, ros_conv::fromTransform(t.transform));
      }
    }
  }
  if (out.poses.empty())
    throw std::runtime_error(bag_name + ": no odometry (topic '" + topic + "' (" + kOdometry + ") or /tf " + odom_frame +
                             " -> " + base_frame + ")" +
                             (out.refusedTotal() ? ": all " + std::to_string(out.refusedTotal()) + " refused" : ""));
  return out;
}

}  // namespace radar_slam
