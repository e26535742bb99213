// The timing oracle (README, Conventions, "The timing contract"): laser_geometry's
// high-fidelity projection of our scans into odom, an independent library,
// lands on ddaf/points while the vehicle drives at 6 m/s and turns at 1 rad/s,
// in both timing modes; and a projection that ignores the timing misses by the
// expected amount.
#include <gtest/gtest.h>
#include <laser_geometry/laser_geometry.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/buffer_core.h>

#include <cmath>

#include "radar_slam/ddaf/scan_converter.h"
#include "radar_slam/ros/conversions.h"

using namespace radar_slam;

namespace {

const double kV = 6.0, kW = 1.0, kT0 = 1000.0;

Pose2D truePose(double t) {
  const double s = t - kT0;
  return {kV / kW * std::sin(kW * s), kV / kW * (1.0 - std::cos(kW * s)), wrapAngle(kW * s)};
}

struct Beam {
  int index;
  double x, y;
};

std::vector<Beam> projected(const sensor_msgs::PointCloud2& c) {
  std::vector<Beam> out;
  sensor_msgs::PointCloud2ConstIterator<float> x(c, "x"), y(c, "y");
  sensor_msgs::PointCloud2ConstIterator<int> idx(c, "index");
  for (; x != x.end(); ++x, ++y, ++idx) out.push_back({*idx, *x, *y});
  return out;
}

class TimingOracle : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(TimingOracle, LaserGeometryLandsOnDdafPoints) {
  // Odometry at 50 Hz into both our PoseHistory and a tf2 buffer.
  PoseHistory odom(1e9);
  tf2::BufferCore tf(ros::Duration(100.0));
  for (int k = 0; k <= 400; ++k) {
    const double t = kT0 - 1.0 + 0.02 * k;
    const Pose2D p = truePose(t);
    odom.add(t, p);
    tf.setTransform(ros_conv::toTransform(p, t, "odom", "base_link"), "test");
  }
  // World: posts on a ring, seen by all four units (phases 0, 12.5, 25, 37.5 ms).
  std::vector<Point2D> posts;
  for (int i = 0; i < 40; ++i) posts.push_back({3.0 + 7.0 * std::cos(i * 0.157), 4.0 + 7.0 * std::sin(i * 0.157)});
  ConverterOptions o;
  ConverterOptions::table().set(o, "scan_timing", GetParam());
  o.lnib = 1;
  o.buffer_size = 5;
  ScanConverter conv(o);
  ScanOutput out;
  laser_geometry::LaserProjection projector;
  int beams_checked = 0, blind_checked = 0;
  double worst = 0.0, worst_blind_error = 0.0, largest_blind_miss = 0.0;
  for (int k = 0; k < 60; ++k) {
    Cloud c;
    c.stamp = kT0 + 0.05 * k;
    for (size_t i = 0; i < posts.size(); ++i) {
      const uint8_t unit = static_cast<uint8_t>(i % 4);
      const double t = c.stamp + 0.0125 * unit;
      const Point2D b = transform(inverse(truePose(t)), posts[i].x, posts[i].y);
      RadarPoint q;
      q.x = static_cast<float>(b.x);
      q.y = static_cast<float>(b.y);
      q.t = static_cast<float>(0.0125 * unit);
      q.unit = unit;
      c.points.push_back(q);
    }
    if (conv.addCloud(c, odom, out) != ScanConverter::Status::kScan) continue;
    const sensor_msgs::LaserScan msg = ros_conv::toLaserScan(out.scan, "base_link");
    sensor_msgs::PointCloud2 cloud;
    projector.transformLaserScanToPointCloud("odom", msg, cloud, tf, -1.0, laser_geometry::channel_option::Index);
    const auto beams = projected(cloud);
    ASSERT_EQ(beams.size(), out.points.size());
    for (size_t i = 0; i < beams.size(); ++i) {
      const auto& bp = out.points[i];
      const double err = std::hypot(beams[i].x - bp.x, beams[i].y - bp.y);
      worst = std::max(worst, err);
      EXPECT_LT(err, 0.01) << "beam " << beams[i].index;
      ++beams_checked;
    }
    if (GetParam() == "sweep") {
      // Timing-blind projection: every beam with the pose at the stamp.
      sensor_msgs::LaserScan blind = msg;
      blind.time_increment = 0.0f;
      sensor_msgs::PointCloud2 bc;
      projector.transformLaserScanToPointCloud("odom", blind, bc, tf, -1.0, laser_geometry::channel_option::Index);
      const auto bb = projected(bc);
      ASSERT_EQ(bb.size(), beams.size());
      const Pose2D at_stamp = truePose(out.scan.stamp);
      for (size_t i = 0; i < bb.size(); ++i) {
        const int idx = bb[i].index;
        const double th = out.scan.angle(static_cast<size_t>(idx)), r = msg.ranges[static_cast<size_t>(idx)];
        // Expected miss: where the beam really is (pose at its time) against where the pose at the stamp puts it.
        const Point2D truth = transform(truePose(out.scan.beamTime(static_cast<size_t>(idx))), r * std::cos(th), r * std::sin(th));
        const Point2D blind_pt = transform(at_stamp, r * std::cos(th), r * std::sin(th));
        const double expected_miss = std::hypot(truth.x - blind_pt.x, truth.y - blind_pt.y);
        const double miss = std::hypot(bb[i].x - out.points[i].x, bb[i].y - out.points[i].y);
        EXPECT_NEAR(miss, expected_miss, 0.01) << "beam " << idx;
        worst_blind_error = std::max(worst_blind_error, std::fabs(miss - expected_miss));
        largest_blind_miss = std::max(largest_blind_miss, miss);
        ++blind_checked;
      }
    }
  }
  EXPECT_GT(beams_checked, 500);
  RecordProperty("worst_error_m", std::to_string(worst));
  if (GetParam() == "sweep") {
    EXPECT_GT(blind_checked, 500);
    // Over a 50 ms sweep at 6 m/s and 1 rad/s the blind projection is off by decimetres.
    EXPECT_GT(largest_blind_miss, 0.25);
    RecordProperty("largest_blind_miss_m", std::to_string(largest_blind_miss));
  }
}

INSTANTIATE_TEST_SUITE_P(BothTimingModes, TimingOracle, ::testing::Values("sweep", "instant"));
