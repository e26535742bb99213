// The registered PCL point types read our clouds: radar/points and
// ddaf/points through pcl::fromROSMsg give every field of every point, and a
// PCL cloud written with pcl::toROSMsg reads back through our own reader.
#include <gtest/gtest.h>
#include <pcl_conversions/pcl_conversions.h>

#include <random>

#include "radar_slam/ros/conversions.h"
#include "radar_slam/ros/pcl_point_types.h"

using namespace radar_slam;

namespace {
Cloud someCloud(int n) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  Cloud c;
  c.stamp = 1700000000.25;
  for (int i = 0; i < n; ++i) {
    RadarPoint p;
    p.x = u(rng);
    p.y = u(rng);
    p.z = 0.64f + 0.01f * i;
    p.rcs = u(rng);
    p.range_rate = 0.1f * u(rng);
    p.t = 0.001f * static_cast<float>(i);
    p.unit = static_cast<uint8_t>(i % 4);
    c.points.push_back(p);
  }
  return c;
}
}  // namespace

TEST(PclPoints, FromRosMsgReadsRadarPoints) {
  const Cloud c = someCloud(57);
  const sensor_msgs::PointCloud2 msg = ros_conv::toPointCloud2(c, "base_link");
  pcl::PointCloud<PclRadarPoint> pc;
  pcl::fromROSMsg(msg, pc);
  ASSERT_EQ(pc.size(), c.points.size());
  EXPECT_EQ(pc.header.frame_id, "base_link");
  EXPECT_EQ(pcl_conversions::fromPCL(pc.header.stamp), msg.header.stamp);
  for (size_t i = 0; i < c.points.size(); ++i) {
    const RadarPoint& a = c.points[i];
    const PclRadarPoint& b = pc[i];
    EXPECT_EQ(b.x, a.x);
    EXPECT_EQ(b.y, a.y);
    EXPECT_EQ(b.z, a.z);
    EXPECT_EQ(b.rcs, a.rcs);
    EXPECT_EQ(b.range_rate, a.range_rate);
    EXPECT_EQ(b.t, a.t);
    EXPECT_EQ(b.unit, a.unit) << i;
  }
}

TEST(PclPoints, ToRosMsgReadsBackThroughOurReader) {
  const Cloud c = someCloud(33);
  pcl::PointCloud<PclRadarPoint> pc;
  for (const auto& a : c.points) {
    PclRadarPoint b;
    b.x = a.x;
    b.y = a.y;
    b.z = a.z;
    b.rcs = a.rcs;
    b.range_rate = a.range_rate;
    b.t = a.t;
    b.unit = a.unit;
    pc.push_back(b);
  }
  sensor_msgs::PointCloud2 msg;
  pcl::toROSMsg(pc, msg);
  EXPECT_NE(msg.point_step, 25u);  // PCL's padded layout, not ours: the reader goes by field name
  Cloud back;
  ros_conv::CloudReadStats st;
  std::string err;
  ASSERT_TRUE(ros_conv::fromPointCloud2(msg, back, st, &err)) << err;
  EXPECT_TRUE(st.has_t && st.has_rcs && st.has_unit);
  ASSERT_EQ(back.points.size(), c.points.size());
  for (size_t i = 0; i < c.points.size(); ++i) {
    EXPECT_EQ(back.points[i].x, c.points[i].x);
    EXPECT_EQ(back.points[i].y, c.points[i].y);
    EXPECT_EQ(back.points[i].z, c.points[i].z);
    EXPECT_EQ(back.points[i].rcs, c.points[i].rcs);
    EXPECT_EQ(back.points[i].range_rate, c.points[i].range_rate);
    EXPECT_EQ(back.points[i].t, c.points[i].t);
    EXPECT_EQ(back.points[i].unit, c.points[i].unit);
  }
}

TEST(PclPoints, FromRosMsgReadsDdafPoints) {
  std::vector<BeamPoint> beams;
  for (int i = 0; i < 40; ++i) beams.push_back({1.0f * i, -0.5f * i, 0.0f, 3.0f - i, 0.05f * i / 40.0f});
  const sensor_msgs::PointCloud2 msg = ros_conv::beamPointsToPointCloud2(beams, 1700000000.5, "odom");
  pcl::PointCloud<PclBeamPoint> pc;
  pcl::fromROSMsg(msg, pc);
  ASSERT_EQ(pc.size(), beams.size());
  EXPECT_EQ(pc.header.frame_id, "odom");
  for (size_t i = 0; i < beams.size(); ++i) {
    EXPECT_EQ(pc[i].x, beams[i].x);
    EXPECT_EQ(pc[i].y, beams[i].y);
    EXPECT_EQ(pc[i].z, beams[i].z);
    EXPECT_EQ(pc[i].rcs, beams[i].rcs);
    EXPECT_EQ(pc[i].t, beams[i].t);
  }
}
