// The landmark messages: radar/landmark_array carries each landmark's
// position and covariance, radar/landmarks draws them (DELETEALL first).
#include <gtest/gtest.h>

#include <cmath>

#include "radar_slam/ros/landmarks_ros.h"

using namespace radar_slam;

namespace {
std::vector<Landmark> two() {
  Landmark a;
  a.id = 3;
  a.x = 1.5;
  a.y = -2.0;
  a.cov = {{0.04, 0.01, 0.09}};
  a.rcs = 14.5;
  a.observations = 12;
  a.points = 480;
  a.first_seen = 1700000001.25;
  a.last_seen = 1700000009.5;
  Landmark b = a;
  b.id = 7;
  b.x = 10.0;
  b.cov = {{0.01, 0.0, 0.0004}};
  return {a, b};
}
}  // namespace

TEST(LandmarksRos, ArrayCarriesPositionsAndSymmetricCovariance) {
  std_msgs::Header h;
  h.frame_id = "odom";
  h.stamp = ros::Time(1700000010.0);
  const auto m = ros_conv::toLandmarkArray(two(), h);
  EXPECT_EQ(m.header.frame_id, "odom");
  ASSERT_EQ(m.landmarks.size(), 2u);
  const auto& a = m.landmarks[0];
  EXPECT_EQ(a.id, 3u);
  EXPECT_DOUBLE_EQ(a.position.x, 1.5);
  EXPECT_DOUBLE_EQ(a.position.y, -2.0);
  EXPECT_DOUBLE_EQ(a.covariance[0], 0.04);
  EXPECT_DOUBLE_EQ(a.covariance[1], 0.01);
  EXPECT_DOUBLE_EQ(a.covariance[2], 0.01);
  EXPECT_DOUBLE_EQ(a.covariance[3], 0.09);
  EXPECT_FLOAT_EQ(a.rcs, 14.5f);
  EXPECT_EQ(a.observations, 12u);
  EXPECT_EQ(a.points, 480u);
  EXPECT_NEAR(a.first_seen.toSec(), 1700000001.25, 1e-6);
  EXPECT_NEAR(a.last_seen.toSec(), 1700000009.5, 1e-6);
  EXPECT_EQ(m.landmarks[1].id, 7u);
}

TEST(LandmarksRos, MarkersClearFirstThenSphereEllipseLabelPerLandmark) {
  std_msgs::Header h;
  h.frame_id = "map";
  const auto m = ros_conv::toLandmarkMarkers(two(), h, 0.4);
  ASSERT_EQ(m.markers.size(), 1u + 3u * 2u);
  EXPECT_EQ(m.markers[0].action, visualization_msgs::Marker::DELETEALL);
  const auto& s = m.markers[1];
  EXPECT_EQ(s.type, visualization_msgs::Marker::SPHERE);
  EXPECT_EQ(s.id, 3);
  EXPECT_DOUBLE_EQ(s.pose.position.x, 1.5);
  EXPECT_DOUBLE_EQ(s.scale.x, 0.4);
  EXPECT_EQ(s.header.frame_id, "map");
  // Second landmark: axis-aligned covariance 0.01 / 0.0004 -> 2-sigma ellipse 0.4 m by 0.08 m, yaw 0.
  const auto& e = m.markers[5];
  EXPECT_EQ(e.type, visualization_msgs::Marker::CYLINDER);
  EXPECT_EQ(e.ns, "landmark_covariance");
  EXPECT_NEAR(e.scale.x, 4.0 * 0.1, 1e-9);
  EXPECT_NEAR(e.scale.y, 4.0 * 0.02, 1e-9);
  EXPECT_NEAR(e.pose.orientation.z, 0.0, 1e-12);
  // First landmark: correlated, so its ellipse is turned (0 < yaw < 90 deg for cov_xy > 0, var_y > var_x).
  const auto& e1 = m.markers[2];
  const double yaw = 2.0 * std::atan2(e1.pose.orientation.z, e1.pose.orientation.w);
  EXPECT_GT(std::fabs(yaw), 0.1);
  EXPECT_NE(m.markers[3].text.find("L3"), std::string::npos);
}

TEST(LandmarksRos, PointsMoveIntoTheFixedFrameByTheFullTransform) {
  // map <- odom: 90 degrees about z and (2, -1, 0.5). A point's z takes no part in x and y under a yaw, but
  // a tilted transform mixes it in: the full 3-D transform is used.
  geometry_msgs::Transform t;
  t.translation.x = 2.0;
  t.translation.y = -1.0;
  t.translation.z = 0.5;
  t.rotation.z = std::sin(M_PI / 4);
  t.rotation.w = std::cos(M_PI / 4);
  const std::vector<LandmarkInput> in{{1.0f, 0.0f, 15.0f}, {0.0f, 3.0f, -2.5f}};
  const auto out = ros_conv::transformInputs(in, {0.0f, 0.64f}, t);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].x, 2.0, 1e-6);
  EXPECT_NEAR(out[0].y, 0.0, 1e-6);
  EXPECT_FLOAT_EQ(out[0].rcs, 15.0f);
  EXPECT_NEAR(out[1].x, -1.0, 1e-6);
  EXPECT_NEAR(out[1].y, -1.0, 1e-6);
  EXPECT_FLOAT_EQ(out[1].rcs, -2.5f);
  geometry_msgs::Transform tilt;
  tilt.rotation.x = 0.5;
  tilt.rotation.y = 0.5;
  tilt.rotation.z = 0.5;
  tilt.rotation.w = 0.5;  // the rotation taking x to y, y to z and z to x
  const auto o2 = ros_conv::transformInputs({{1.0f, 2.0f, 0.0f}}, {3.0f}, tilt);
  EXPECT_NEAR(o2[0].x, 3.0, 1e-6);  // z -> x
  EXPECT_NEAR(o2[0].y, 1.0, 1e-6);  // x -> y
  // A missing z is taken as 0, and an identity leaves the points as they are.
  geometry_msgs::Transform id;
  id.rotation.w = 1.0;
  const auto o3 = ros_conv::transformInputs(in, {}, id);
  EXPECT_FLOAT_EQ(o3[1].x, 0.0f);
  EXPECT_FLOAT_EQ(o3[1].y, 3.0f);
}
