// copyWithOdometry (offline/bag_merge.h): simulate_garage's ground truth
// interleaved into candump_to_bag's bag in time order, every message once,
// connection headers kept, ties after the bag's own messages.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/String.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "radar_slam/offline/bag_merge.h"

using namespace radar_slam;

namespace {
struct TempBag {
  std::string path;
  explicit TempBag(const std::string& tag) : path("/tmp/radar_slam_merge_" + tag + "_" + std::to_string(::getpid()) + ".bag") {}
  ~TempBag() { std::remove(path.c_str()); }
};

nav_msgs::Odometry odom(double t) {
  nav_msgs::Odometry m;
  m.header.stamp = ros::Time(t);
  m.header.frame_id = "map";
  m.pose.pose.position.x = t;  // tells the messages apart
  return m;
}

void writeInput(const std::string& path) {
  rosbag::Bag b;
  b.open(path, rosbag::bagmode::Write);
  for (double t : {1.0, 2.0, 3.0}) {
    std_msgs::String s;
    s.data = "a" + std::to_string(static_cast<int>(t));
    b.write("a", ros::Time(t), s);
  }
  b.close();
}
}  // namespace

TEST(BagMerge, InterleavesInTimeOrderWithTiesAfterTheBagsOwn) {
  TempBag in_path("in"), out_path("out");
  writeInput(in_path.path);
  rosbag::Bag in, out;
  in.open(in_path.path, rosbag::bagmode::Read);
  out.open(out_path.path, rosbag::bagmode::Write);
  EXPECT_EQ(copyWithOdometry(in, out, "/ground_truth/odom", {odom(0.5), odom(2.0), odom(2.5), odom(4.0)}), 7u);
  out.close();
  in.close();
  rosbag::Bag r;
  r.open(out_path.path, rosbag::bagmode::Read);
  std::vector<std::string> order;
  for (const rosbag::MessageInstance& m : rosbag::View(r)) {
    if (auto s = m.instantiate<std_msgs::String>()) {
      order.push_back(s->data);
      EXPECT_EQ(m.getTopic(), "a");
    } else if (auto o = m.instantiate<nav_msgs::Odometry>()) {
      EXPECT_EQ(m.getTopic(), "/ground_truth/odom");
      EXPECT_EQ(m.getTime(), o->header.stamp);
      order.push_back("gt" + std::to_string(o->pose.pose.position.x));
    } else {
      ADD_FAILURE() << "unexpected " << m.getDataType();
    }
  }
  const std::vector<std::string> want = {"gt0.500000", "a1", "a2", "gt2.000000", "gt2.500000", "a3", "gt4.000000"};
  EXPECT_EQ(order, want);
}

TEST(BagMerge, NothingToAddCopiesTheBag) {
  TempBag in_path("in2"), out_path("out2");
  writeInput(in_path.path);
  rosbag::Bag in, out;
  in.open(in_path.path, rosbag::bagmode::Read);
  out.open(out_path.path, rosbag::bagmode::Write);
  EXPECT_EQ(copyWithOdometry(in, out, "/ground_truth/odom", {}), 3u);
  out.close();
  rosbag::Bag r;
  r.open(out_path.path, rosbag::bagmode::Read);
  EXPECT_EQ(rosbag::View(r).size(), 3u);
}

TEST(BagMerge, RefusesGroundTruthOutOfOrder) {
  TempBag in_path("in3"), out_path("out3");
  writeInput(in_path.path);
  rosbag::Bag in, out;
  in.open(in_path.path, rosbag::bagmode::Read);
  out.open(out_path.path, rosbag::bagmode::Write);
  EXPECT_THROW(copyWithOdometry(in, out, "/ground_truth/odom", {odom(2.0), odom(1.0)}), std::invalid_argument);
}
