// rostest: the can_aggregator node (or nodelet) replays a cantools-encoded
// candump log (test/data/aggregator_synthetic.candump) and we check what it
// publishes: radar/points rate, fields, per-point time, positions; twist;
// tf_static; /diagnostics (every unit's own cycle rate, a clean bus is OK).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/package.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <map>
#include <mutex>

#include "radar_slam/config.h"
#include "radar_slam/ros/conversions.h"

#include "wait_for.h"

using namespace radar_slam;

namespace {

// The synthetic log's targets (sensor frame) and phase offsets, as written by
// test/tools/make_synthetic_candump.py.
const double kTargets[3][3] = {{4.0, -1.1, 10.0}, {6.0, 0.1, 0.0}, {8.0, 1.1, -5.5}};

}  // namespace

TEST(AggregatorNode, PublishesRadarPointsPerTheContract) {
  ros::NodeHandle nh;
  std::mutex m;
  std::vector<sensor_msgs::PointCloud2> clouds;
  std::vector<ros::WallTime> arrivals;
  auto sub = nh.subscribe<sensor_msgs::PointCloud2>("radar/points", 100, [&](const sensor_msgs::PointCloud2::ConstPtr& c) {
    std::lock_guard<std::mutex> l(m);
    clouds.push_back(*c);
    arrivals.push_back(ros::WallTime::now());
  });
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> l(m); return clouds.size() >= 20; }, 20.0))
      << "fewer than 20 clouds on radar/points";
  std::lock_guard<std::mutex> l(m);
  const VehicleConfig cfg = loadVehicleConfig(ros::package::getPath("radar_slam") + "/config/tuktuk.yaml");

  // Rate: stamps exactly 50 ms apart; arrival rate near 20 Hz in real-time replay.
  for (size_t i = 1; i < clouds.size(); ++i)
    EXPECT_NEAR((clouds[i].header.stamp - clouds[i - 1].header.stamp).toSec(), 0.05, 1e-6);
  const double span = (arrivals.back() - arrivals.front()).toSec();
  EXPECT_NEAR((clouds.size() - 1) / span, 20.0, 3.0);

  for (const auto& msg : clouds) {
    ASSERT_EQ(msg.header.frame_id, "base_link");
    ASSERT_EQ(msg.fields.size(), 7u);
    const char* names[] = {"x", "y", "z", "rcs", "range_rate", "t", "unit"};
    for (size_t k = 0; k < 7; ++k) {
      EXPECT_EQ(msg.fields[k].name, names[k]);
      EXPECT_EQ(msg.fields[k].datatype,
                k < 6 ? sensor_msgs::PointField::FLOAT32 : sensor_msgs::PointField::UINT8);
    }
    Cloud c;
    ros_conv::CloudReadStats st;
    std::string err;
    ASSERT_TRUE(ros_conv::fromPointCloud2(msg, c, st, &err)) << err;
    ASSERT_EQ(c.points.size(), 12u);
    int per_unit[4] = {0, 0, 0, 0};
    for (const auto& p : c.points) {
      ASSERT_LT(p.unit, 4);
      const int k = per_unit[p.unit]++;
      // Unit u's cycle starts 12.5 ms after unit u-1's; the stamp is FL's time.
      EXPECT_NEAR(p.t, 0.0125 * p.unit, 2e-6);
      const Mount& mt = cfg.units[p.unit].mount;
      const double sx = kTargets[k][0], sy = kTargets[k][1];
      EXPECT_NEAR(p.x, mt.x + std::cos(mt.yaw) * sx - std::sin(mt.yaw) * sy, 1e-4);
      EXPECT_NEAR(p.y, mt.y + std::sin(mt.yaw) * sx + std::cos(mt.yaw) * sy, 1e-4);
      EXPECT_NEAR(p.z, 0.64, 1e-6);
      EXPECT_NEAR(p.rcs, kTargets[k][2], 1e-6);
      // VrelLong -2 m/s, VrelLat 0: the range rate is its projection on the line of sight.
      EXPECT_NEAR(p.range_rate, -2.0 * sx / std::hypot(sx, sy), 1e-5);
    }
    for (int u = 0; u < 4; ++u) EXPECT_EQ(per_unit[u], 3);
  }
}

TEST(AggregatorNode, PublishesTwistAndStaticTf) {
  ros::NodeHandle nh;
  std::mutex m;
  std::vector<geometry_msgs::TwistWithCovarianceStamped> twists;
  auto sub = nh.subscribe<geometry_msgs::TwistWithCovarianceStamped>(
      "vehicle/twist", 100, [&](const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& t) {
        std::lock_guard<std::mutex> l(m);
        twists.push_back(*t);
      });
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> l(m); return twists.size() >= 10; }, 20.0));
  {
    std::lock_guard<std::mutex> l(m);
    for (const auto& t : twists) {
      EXPECT_NEAR(t.twist.twist.linear.x, 2.0, 0.02);
      EXPECT_NEAR(t.twist.twist.angular.z, deg2rad(5.73), 1e-4);
      EXPECT_GT(t.twist.covariance[0], 0.0);
    }
  }
  tf2_ros::Buffer buf;
  tf2_ros::TransformListener listener(buf);
  const VehicleConfig cfg = loadVehicleConfig(ros::package::getPath("radar_slam") + "/config/tuktuk.yaml");
  for (const auto& u : cfg.units) {
    ASSERT_TRUE(waitFor([&] { return buf.canTransform("base_link", u.frame_id, ros::Time(0)); }, 10.0)) << u.frame_id;
    const auto tf = buf.lookupTransform("base_link", u.frame_id, ros::Time(0));
    const Pose2D p = ros_conv::fromTransform(tf.transform);
    EXPECT_NEAR(p.x, u.mount.x, 1e-9);
    EXPECT_NEAR(p.y, u.mount.y, 1e-9);
    EXPECT_NEAR(p.yaw, u.mount.yaw, 1e-9);
    EXPECT_NEAR(tf.transform.translation.z, u.mount.z, 1e-9);
  }
}

TEST(AggregatorNode, DiagnosticsGiveEveryUnitItsOwnCycleRate) {
  ros::NodeHandle nh;
  std::mutex m;
  std::vector<diagnostic_msgs::DiagnosticArray> diags;
  auto sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 50,
                                                            [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& d) {
                                                              std::lock_guard<std::mutex> l(m);
                                                              diags.push_back(*d);
                                                            });
  // Five updates (1 s apart): the first may predate the replay.
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> l(m); return diags.size() >= 5; }, 20.0));
  std::lock_guard<std::mutex> l(m);
  for (size_t k = 2; k < diags.size(); ++k) {
    int units = 0;
    for (const auto& st : diags[k].status) {
      std::map<std::string, std::string> kv;
      for (const auto& v : st.values) kv[v.key] = v.value;
      if (st.name.find("Radar ") != std::string::npos) {
        ++units;
        ASSERT_TRUE(kv.count("cycle rate (Hz)")) << st.name;
        const double hz = std::stod(kv["cycle rate (Hz)"]);
        EXPECT_NEAR(hz, 20.0, 3.0) << st.name << " in update " << k;  // the log's 20 Hz, not kHz
        EXPECT_EQ(kv["output type"], "unknown (no RadarState)") << st.name;
        EXPECT_EQ(kv["sends quality (learned from the bus)"], "no") << st.name;
        EXPECT_EQ(st.level, diagnostic_msgs::DiagnosticStatus::OK) << st.name << ": " << st.message;
      } else if (st.name.find("CAN aggregator") != std::string::npos) {
        EXPECT_EQ(st.level, diagnostic_msgs::DiagnosticStatus::OK) << st.message;
      }
    }
    EXPECT_EQ(units, 4);
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_aggregator_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  ros::shutdown();
  return r;
}
