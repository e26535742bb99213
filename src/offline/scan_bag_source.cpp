#include "radar_slam/offline/scan_bag_source.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "radar_slam/offline/bag_odometry.h"
#include "radar_slam/ros/conversions.h"
#include "radar_slam/tum.h"

namespace radar_slam {

namespace {

const char* kLaserScan = "sensor_msgs/LaserScan";

// The data type of a topic's connections ("" when none, the first
// other type when they disagree with `want`).
std::string topicType(const rosbag::Bag& bag, const std::string& topic, const std::string& want) {
  rosbag::View v(bag, rosbag::TopicQuery(topic));
  std::string type;
  for (const rosbag::ConnectionInfo* c : v.getConnections()) {
    if (c->datatype != want) return c->datatype;
    type = c->datatype;
  }
  return type;
}

bool finite(double v) { return std::isfinite(v); }

std::string num(double v) {
  char b[48];
  std::snprintf(b, sizeof(b), "%g", v);
  return b;
}

}  // namespace

std::string checkLaserScan(const Scan& s, size_t intensities) {
  const size_t n = s.ranges.size();
  if (n < 2) return "ranges has " + std::to_string(n) + " beams (need at least 2)";
  if (!finite(s.angle_min)) return "angle_min is not finite";
  if (!finite(s.angle_max)) return "angle_max is not finite";
  if (!finite(s.angle_increment) || s.angle_increment == 0.0) return "angle_increment is " + num(s.angle_increment);
  const double span = double(n - 1) * std::fabs(s.angle_increment);
  if (span > 2.0 * M_PI + 1e-3) return "angle_increment " + num(s.angle_increment) + " x " + std::to_string(n) + " beams spans more than 360 deg";
  // angle_max = angle_min + (n-1)·increment by the message definition; some
  // drivers write angle_min + n·increment: one increment of slack.
  const double expect = s.angle_min + double(n - 1) * s.angle_increment;
  if (std::fabs(s.angle_max - expect) > std::fabs(s.angle_increment) * 1.01 + 1e-6)
    return "angle_max " + num(s.angle_max) + " does not match angle_min + (ranges-1) x angle_increment = " + num(expect);
  if (!finite(s.time_increment)) return "time_increment is not finite";
  if (!finite(s.scan_time) || s.scan_time < 0) return "scan_time is " + num(s.scan_time);
  if (!finite(s.range_min) || s.range_min < 0) return "range_min is " + num(s.range_min);
  if (!finite(s.range_max) || !(s.range_max > s.range_min))
    return "range_max " + num(s.range_max) + " is not above range_min " + num(s.range_min);
  if (intensities != 0 && intensities != n)
    return "intensities has " + std::to_string(intensities) + " values for " + std::to_string(n) + " ranges";
  return "";
}

bool isScanBag(const rosbag::Bag& bag, const OfflineOptions& o) {
  rosbag::View clouds(bag, rosbag::TopicQuery(o.points_topic));
  if (clouds.size() > 0) return false;
  rosbag::View scans(bag, rosbag::TopicQuery(o.scan_topic));
  return scans.size() > 0;
}

OfflineReport runScanBag(const OfflineOptions& o, const VehicleConfig& vc, const rosbag::Bag& bag, ScanSink* sink) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::string& B = o.bag;
  if (!o.labels.empty()) throw std::runtime_error("--labels: " + B + " is a LaserScan bag (no detections to label)");
  if (!o.scans_bag.empty()) throw std::runtime_error("--scans-bag: " + B + " is a LaserScan bag (its scans are the input)");
  {
    const std::string t = topicType(bag, o.scan_topic, kLaserScan);
    if (t != kLaserScan) throw std::runtime_error(B + ": topic '" + o.scan_topic + "' is " + t + ", not " + kLaserScan);
  }
  OfflineReport rep;
  rep.input = "laser_scan";

  // Odometry (bag_odometry.h): a LaserScan bag is refused whole on its
  // first bad pose, as on its first bad scan.
  std::ofstream tum(o.out_dir + "/odometry.tum");
  if (!tum) throw std::runtime_error(o.out_dir + "/odometry.tum: cannot write");
  BagOdometry od = readBagOdometry(bag, B, o.odom_topic, vc.odom_frame, vc.base_frame, BadOdometry::kRefuseBag, tum);
  tum.close();
  rep.odometry_duplicates = od.duplicates;
  rep.odometry_source = od.source;
  if (sink && !od.yaw_variance.empty()) sink->setOdometryYawVariance(od.yaw_variance);
  const PoseHistory odom = std::move(od.poses);

  // Static transforms base_link -> scan frame.
  std::map<std::string, Pose2D> frames{{vc.base_frame, Pose2D{}}};
  {
    rosbag::View v(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf_static"}));
    for (const auto& m : v) {
      const auto tf = m.instantiate<tf2_msgs::TFMessage>();
      if (!tf) continue;
      for (const auto& t : tf->transforms)
        if (t.header.frame_id == vc.base_frame) frames[t.child_frame_id] = ros_conv::fromTransform(t.transform);
    }
  }

  rosbag::View scans(bag, rosbag::TopicQuery(o.scan_topic));
  const double t_begin = scans.getBeginTime().toSec(), t_end = scans.getEndTime().toSec();
  std::string frame;
  Time last_stamp = -1e300;
  size_t k = 0;
  for (const auto& m : scans) {
    ++k;
    const auto msg = m.instantiate<sensor_msgs::LaserScan>();
    if (!msg) continue;
    const std::string at = B + ": " + o.scan_topic + " message " + std::to_string(k) + ": ";
    const Scan s = ros_conv::fromLaserScan(*msg);
    const std::string bad = checkLaserScan(s, msg->intensities.size());
    if (!bad.empty()) throw std::runtime_error(at + bad);
    if (msg->header.frame_id.empty()) throw std::runtime_error(at + "header.frame_id is empty");
    if (frame.empty()) {
      frame = msg->header.frame_id;
      auto it = frames.find(frame);
      if (it == frames.end())
        throw std::runtime_error(at + "header.frame_id '" + frame + "' has no /tf_static from '" + vc.base_frame + "'");
      if (sink) sink->setScanInBase(it->second);
    } else if (msg->header.frame_id != frame) {
      throw std::runtime_error(at + "header.frame_id '" + msg->header.frame_id + "' differs from the first scan's '" + frame + "'");
    }
    if (s.stamp <= last_stamp)
      throw std::runtime_error(at + "header.stamp " + num(s.stamp) + " is not after the previous scan's (" + num(last_stamp) + ")");
    last_stamp = s.stamp;
    ++rep.scans;
    for (float r : s.ranges)
      if (std::isfinite(r) && r >= s.range_min && r <= s.range_max) ++rep.beams_valid;
    if (sink) sink->onScan(s, odom);
    if (o.progress && (k % 50) == 0 && t_end > t_begin) o.progress((m.getTime().toSec() - t_begin) / (t_end - t_begin));
  }
  if (o.progress) o.progress(1.0);
  if (rep.scans == 0) throw std::runtime_error(B + ": no readable " + kLaserScan + " on '" + o.scan_topic + "'");
  rep.data_time = t_end - t_begin;
  rep.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return rep;
}

}  // namespace radar_slam
