// The conversion against two independent libraries: mrpt::ros1bridge (the
// timing-blind conversion we reproduce with deskew: false) and
// laser_geometry's high-fidelity projection (what deskew must agree with).
#include <gtest/gtest.h>
#include <laser_geometry/laser_geometry.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/ros1bridge/laser_scan.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/buffer_core.h>

#include <cmath>
#include <limits>

#include "radar_slam/options_table.h"
#include "radar_slam/ros/conversions.h"
#include "radar_slam/ros/slam_ros.h"
#include "radar_slam/slam/deskew.h"

using namespace radar_slam;
using namespace radar_slam::slam;

namespace {

sensor_msgs::LaserScan makeScan(double angle_min, double inc, int n, uint32_t seed) {
  sensor_msgs::LaserScan m;
  m.header.frame_id = "base_link";
  m.header.stamp.fromSec(100.0);
  m.angle_min = float(angle_min);
  m.angle_increment = float(inc);
  m.angle_max = float(angle_min + inc * (n - 1));
  m.time_increment = 0.05f / n;
  m.scan_time = 0.05f;
  m.range_min = 0.2f;
  m.range_max = 12.0f;
  for (int i = 0; i < n; ++i) {
    seed = seed * 1103515245u + 12345u;
    const int k = int((seed >> 16) % 10);
    m.ranges.push_back(k == 0   ? std::numeric_limits<float>::infinity()
                       : k == 1 ? std::numeric_limits<float>::quiet_NaN()
                       : k == 2 ? 11.9f  // valid for us, beyond 0.95 range_max for the bridge
                                : 1.0f + 0.01f * float(i));
  }
  return m;
}

Pose2D arcPose(double v, double w, double t) {
  return {v / w * std::sin(w * t), v / w * (1.0 - std::cos(w * t)), w * t};
}

}  // namespace

TEST(SlamRos, TimingBlindConversionIsMrptRos1bridge) {
  struct Case {
    double angle_min, inc;
    int n;
  };
  for (const Case c : {Case{-M_PI, 2 * M_PI / 180, 180}, Case{0.0, 2 * M_PI / 180, 180}, Case{-1.3, 0.01, 261},
                       Case{-0.5, 0.02, 40}}) {
    SCOPED_TRACE(c.angle_min);
    const sensor_msgs::LaserScan m = makeScan(c.angle_min, c.inc, c.n, 7);
    const Pose2D mount{0.3, -0.2, 0.4};
    mrpt::obs::CObservation2DRangeScan ref;
    ASSERT_TRUE(mrpt::ros1bridge::fromROS(m, mrpt::poses::CPose3D(mount.x, mount.y, 0, mount.yaw, 0, 0), ref));
    DeskewOptions off;
    off.deskew = false;
    UniformScan u;
    ASSERT_EQ(convertScan(ros_conv::fromLaserScan(m), PoseHistory{}, mount, off, &u), DeskewResult::kOk);
    ASSERT_EQ(u.size(), ref.getScanSize());
    EXPECT_NEAR(u.aperture, ref.aperture, 1e-6);
    EXPECT_NEAR(u.sensor_pose.yaw, ref.sensorPose.yaw(), 1e-9);
    size_t valid = 0;
    for (size_t k = 0; k < u.size(); ++k) {
      ASSERT_EQ(bool(u.valid[k]), ref.getScanRangeValidity(k)) << k;
      if (u.valid[k]) {
        EXPECT_FLOAT_EQ(u.ranges[k], ref.getScanRange(k)) << k;
        ++valid;
      }
    }
    EXPECT_GT(valid, size_t(c.n / 2));
  }
}

// 6 m/s and 1 rad/s: every deskewed point lies on laser_geometry's
// high-fidelity projection of the raw scan into odom (within 1 cm).
TEST(SlamRos, DeskewAgreesWithLaserGeometryHighFidelity) {
  const double v = 6.0, w = 1.0;
  tf2::BufferCore tf(ros::Duration(100));
  PoseHistory odom(100);
  for (double t = 99.9; t <= 100.2; t += 0.005) {
    const Pose2D p = arcPose(v, w, t - 100.0);
    odom.add(t, p);
    tf.setTransform(ros_conv::toTransform(p, t, "odom", "base_link"), "test");
  }
  // a room 8 x 6 m around the start, swept while moving
  sensor_msgs::LaserScan m = makeScan(-M_PI, 2 * M_PI / 180, 180, 1);
  const Scan s0 = ros_conv::fromLaserScan(m);
  for (size_t i = 0; i < m.ranges.size(); ++i) {
    const Pose2D p = arcPose(v, w, s0.beamTime(i) - 100.0);
    const double d = p.yaw + s0.angle(i), ux = std::cos(d), uy = std::sin(d);
    double r = std::numeric_limits<double>::infinity();
    if (ux > 1e-9) r = std::min(r, (4.0 - p.x) / ux);
    if (ux < -1e-9) r = std::min(r, (-4.0 - p.x) / ux);
    if (uy > 1e-9) r = std::min(r, (3.0 - p.y) / uy);
    if (uy < -1e-9) r = std::min(r, (-3.0 - p.y) / uy);
    m.ranges[i] = float(r);
  }
  laser_geometry::LaserProjection proj;
  sensor_msgs::PointCloud2 cloud;
  proj.transformLaserScanToPointCloud("odom", m, cloud, tf, -1.0, laser_geometry::channel_option::Index);
  std::vector<Point2D> oracle;
  for (sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), y(cloud, "y"); x != x.end(); ++x, ++y)
    oracle.push_back({*x, *y});
  ASSERT_GT(oracle.size(), 150u);

  UniformScan u;
  ASSERT_EQ(convertScan(ros_conv::fromLaserScan(m), odom, Pose2D{}, DeskewOptions{}, &u), DeskewResult::kOk);
  Pose2D at;
  ASSERT_TRUE(odom.at(100.0, at));
  auto toPolyline = [&](double px, double py) {
    double best = 1e9;
    for (size_t i = 0; i + 1 < oracle.size(); ++i) {
      const Point2D& a = oracle[i];
      const Point2D& b = oracle[i + 1];
      const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
      if (l2 > 1.0) continue;  // not neighbours on a surface
      const double t = l2 > 0 ? std::max(0.0, std::min(1.0, ((px - a.x) * dx + (py - a.y) * dy) / l2)) : 0.0;
      best = std::min(best, std::hypot(px - a.x - t * dx, py - a.y - t * dy));
    }
    return best;
  };
  size_t n = 0;
  double worst = 0;
  for (const Point2D& q : pointsInBase(u)) {
    const Point2D o = transform(at, q.x, q.y);
    worst = std::max(worst, toPolyline(o.x, o.y));
    ++n;
  }
  EXPECT_GT(n, 150u);
  EXPECT_LT(worst, 0.01);
  // and a projection that ignores the timing (every beam at the stamp) misses
  double blind = 0;
  for (size_t i = 0; i < m.ranges.size(); ++i) {
    const double r = m.ranges[i], a = s0.angle(i);
    const Point2D o = transform(at, r * std::cos(a), r * std::sin(a));
    blind = std::max(blind, toPolyline(o.x, o.y));
  }
  EXPECT_GT(blind, 0.1);
}

// ~scan_queue_size and ~odometry_queue_size: whole numbers in [1, 1e6]; a
// zero (an unbounded roscpp queue), a negative, a fraction, a huge or a
// non-numeric value is refused naming the parameter, the default kept.
TEST(SlamRos, QueueSizesAreBoundedAndRefusedByName) {
  for (const std::string key : {"scan_queue_size", "odometry_queue_size"}) {
    for (const char* bad : {"0", "-1", "12.5", "1e12", "4294967297", "1000001", "many", "", "nan"}) {
      SlamRosOptions o;
      try {
        SlamRosOptions::table().set(o, key, bad);
        SlamRosOptions::table().checkBounds(o);
        ADD_FAILURE() << key << "=" << bad << " accepted";
      } catch (const OptionError& e) {
        EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      }
      EXPECT_EQ(o.scan_queue_size, 1000);
      EXPECT_EQ(o.odometry_queue_size, 5000);
    }
    SlamRosOptions o;
    SlamRosOptions::table().set(o, key, "1");
    EXPECT_EQ(key == "scan_queue_size" ? o.scan_queue_size : o.odometry_queue_size, 1);
    SlamRosOptions::table().set(o, key, "1000000");
    EXPECT_EQ(key == "scan_queue_size" ? o.scan_queue_size : o.odometry_queue_size, 1000000);
    EXPECT_NO_THROW(SlamRosOptions::table().checkBounds(o));
  }
}
