// End to end on the bundled recording: replay.launch plays the lap (rosbag
// play --clock) through DDAF and mrpt_graphslam; map and robot_trajectory must
// appear and the SLAM trajectory must stay within a bound of the ground truth
// (/ground_truth/odom in the same bag). The scans the DDAF published and
// the SLAM received must tally ("the books", on /diagnostics): none lost.
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>

#include "diagnostics.h"
#include "wait_for.h"


TEST(ReplayEndToEnd, MapAndTrajectoryAppearAndFollowTheGroundTruth) {
  ros::NodeHandle nh, pnh("~");
  double bound = 0.5, min_span = 30.0, settle = 0.0;
  pnh.param("bound", bound, bound);
  pnh.param("min_span", min_span, min_span);
  pnh.param("settle", settle, settle);  // > 0: judge the trajectory once it has not grown for this long (s)
  std::mutex m;
  nav_msgs::Path path;
  nav_msgs::OccupancyGrid map;
  std::vector<nav_msgs::Odometry> gt;
  auto s1 = nh.subscribe<nav_msgs::Path>("robot_trajectory", 5, [&](const nav_msgs::Path::ConstPtr& p) {
    std::lock_guard<std::mutex> l(m);
    path = *p;
  });
  auto s2 = nh.subscribe<nav_msgs::OccupancyGrid>("map", 2, [&](const nav_msgs::OccupancyGrid::ConstPtr& g) {
    std::lock_guard<std::mutex> l(m);
    map = *g;
  });
  Diagnostics diag(nh);
  auto s3 = nh.subscribe<nav_msgs::Odometry>("ground_truth/odom", 2000, [&](const nav_msgs::Odometry::ConstPtr& o) {
    std::lock_guard<std::mutex> l(m);
    gt.push_back(*o);
  });
  const bool enough = waitFor(
      [&] {
        std::lock_guard<std::mutex> l(m);
        return path.poses.size() > 2 &&
               (path.poses.back().header.stamp - path.poses.front().header.stamp).toSec() >= min_span;
      },
      150.0, 0.05);
  if (enough && settle > 0.0) {
    size_t last = 0;
    ros::WallTime since = ros::WallTime::now();
    const ros::WallTime end = since + ros::WallDuration(150.0);
    while (ros::ok() && ros::WallTime::now() < end && (ros::WallTime::now() - since).toSec() < settle) {
      {
        std::lock_guard<std::mutex> l(m);
        if (path.poses.size() != last) {
          last = path.poses.size();
          since = ros::WallTime::now();
        }
      }
      ros::WallDuration(0.05).sleep();
    }
  }
  // The books once both nodes have reported after the trajectory settled
  // (each publishes its diagnostics every second).
  const ros::WallTime settled = ros::WallTime::now();
  const std::string kDdaf = "Radar to LaserScan (ddaf)", kSlam = "SLAM";
  const bool reported = waitFor(
      [&] { return (diag.arrived(kDdaf) - settled).toSec() > 1.5 && (diag.arrived(kSlam) - settled).toSec() > 1.5; },
      20.0, 0.05);
  std::lock_guard<std::mutex> l(m);
  ASSERT_TRUE(enough) << "robot_trajectory covered less than " << min_span << " s (" << path.poses.size() << " poses)";
  EXPECT_EQ(path.header.frame_id, "map");
  // The map: a latched grid with occupied cells.
  ASSERT_GT(map.info.width, 0u);
  const size_t occupied = std::count_if(map.data.begin(), map.data.end(), [](int8_t v) { return v > 65; });
  EXPECT_GT(occupied, 1000u) << "the map has few occupied cells";
  // Every trajectory pose against the ground truth nearest in time.
  ASSERT_GT(gt.size(), 100u);
  double worst = 0.0;
  size_t checked = 0;
  for (const auto& ps : path.poses) {
    const ros::Time t = ps.header.stamp;
    auto it = std::lower_bound(gt.begin(), gt.end(), t,
                               [](const nav_msgs::Odometry& o, const ros::Time& v) { return o.header.stamp < v; });
    if (it == gt.end() || std::fabs((it->header.stamp - t).toSec()) > 0.02) continue;
    const double e = std::hypot(ps.pose.position.x - it->pose.pose.position.x, ps.pose.position.y - it->pose.pose.position.y);
    worst = std::max(worst, e);
    ++checked;
  }
  EXPECT_GT(checked, path.poses.size() / 2);
  EXPECT_LT(worst, bound) << "worst distance to ground truth over " << checked << " poses";
  RecordProperty("worst_error_m", std::to_string(worst));

  ASSERT_TRUE(reported) << "no diagnostics from the DDAF and the SLAM after the trajectory settled";
  const auto ddaf = diag.get(kDdaf), slam = diag.get(kSlam);
  // The SLAM lists a drop reason only once it has dropped for it.
  const std::string kLost = "scans dropped: lost_in_subscriber_queue";
  const uint64_t slam_lost = Diagnostics::hasKey(slam, kLost) ? Diagnostics::count(slam, kLost) : 0;
  EXPECT_EQ(Diagnostics::count(ddaf, "clouds lost in subscriber queue"), 0u);
  EXPECT_EQ(slam_lost, 0u);
  ASSERT_TRUE(Diagnostics::hasKey(ddaf, "scans published")) << "the DDAF's diagnostics have no 'scans published'";
  ASSERT_TRUE(Diagnostics::hasKey(slam, "scans in")) << "the SLAM's diagnostics have no 'scans in'";
  EXPECT_GT(Diagnostics::count(ddaf, "scans published"), 100u);
  // Every scan the DDAF published while the SLAM listened reached it.
  EXPECT_EQ(Diagnostics::count(ddaf, "scans published") - Diagnostics::count(ddaf, "scans published with no subscriber"),
            Diagnostics::count(slam, "scans in") + slam_lost);
  RecordProperty("ddaf_scans_published", std::to_string(Diagnostics::count(ddaf, "scans published")));
  RecordProperty("slam_scans_in", std::to_string(Diagnostics::count(slam, "scans in")));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_replay_e2e");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  ros::shutdown();
  return r;
}
