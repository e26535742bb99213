// Doppler of the true ego motion with each unit's lever arm, against values
// computed by hand, and through the CAN encoding and decoding.
#include <gtest/gtest.h>

#include <cmath>

#include "radar_slam/can/radar_protocol.h"
#include "radar_slam/config.h"
#include "sim_test_util.h"

using namespace radar_slam;
using namespace radar_slam::sim;
using namespace radar_slam::sim::testutil;

namespace {
const VehicleConfig& vehicle() {
  static const VehicleConfig v = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  return v;
}

// Turning left at v = 2 m/s, w = 0.5 rad/s. A unit at (x, y) in base_link moves
// with v_unit = (v - w y, w x); a static target along its boresight b has
// range rate -(v_unit . (cos b, sin b)). Hand-computed with Table 4.1:
//   FL (-0.24,  0.45), b =   51.0 deg: v_unit = (1.775, -0.120), rr = -1.023786
//   FR (-0.24, -0.45), b =  -50.5 deg: v_unit = (2.225, -0.120), rr = -1.507869
//   RL (-2.11,  0.37), b =  161.5 deg: v_unit = (1.815, -1.055), rr = +2.055964
//   RR (-2.11, -0.37), b = -164.0 deg: v_unit = (2.185, -1.055), rr = +1.809559
// and 30 deg left of the boresight: FL -0.159149, FR -2.126121, RL +1.568230, RR +0.758925.
const double kBoresight[4] = {-1.023786, -1.507869, 2.055964, 1.809559};
const double kLeft30[4] = {-0.159149, -2.126121, 1.568230, 0.758925};
const double kSpeed = 2.0, kYawRate = 0.5;
}  // namespace

TEST(SimDoppler, LeverArmVelocityPerUnitWhileTurning) {
  const double expected_v[4][2] = {{1.775, -0.120}, {2.225, -0.120}, {1.815, -1.055}, {2.185, -1.055}};
  for (size_t i = 0; i < 4; ++i) {
    const UnitConfig& u = vehicle().units[i];
    const SensorState s = sensorState({0, 0, 0}, kSpeed, kYawRate, u.mount.x, u.mount.y, u.mount.yaw);
    EXPECT_NEAR(s.velocity.x, expected_v[i][0], 1e-9) << u.name;
    EXPECT_NEAR(s.velocity.y, expected_v[i][1], 1e-9) << u.name;
    EXPECT_NEAR(s.pose.x, u.mount.x, 1e-12);
    EXPECT_NEAR(s.pose.yaw, u.mount.yaw, 1e-12);
  }
}

// The same in any vehicle pose: range rates do not depend on where the vehicle is.
TEST(SimDoppler, RangeRateSignAndValueForEachUnitWhileTurning) {
  for (const Pose2D base : {Pose2D{0, 0, 0}, Pose2D{12.0, -4.0, deg2rad(123.0)}}) {
    for (size_t i = 0; i < 4; ++i) {
      const UnitConfig& u = vehicle().units[i];
      const SensorState s = sensorState(base, kSpeed, kYawRate, u.mount.x, u.mount.y, u.mount.yaw);
      for (double r : {3.0, 25.0}) {
        const Point2D ahead{s.pose.x + r * std::cos(s.pose.yaw), s.pose.y + r * std::sin(s.pose.yaw)};
        EXPECT_NEAR(staticRangeRate(s, ahead), kBoresight[i], 1e-6) << u.name;
        const double a = s.pose.yaw + deg2rad(30.0);
        const Point2D left{s.pose.x + r * std::cos(a), s.pose.y + r * std::sin(a)};
        EXPECT_NEAR(staticRangeRate(s, left), kLeft30[i], 1e-6) << u.name;
      }
    }
    // Front units approach what is ahead of them (negative), rear units recede.
    EXPECT_LT(kBoresight[0], 0.0);
    EXPECT_GT(kBoresight[2], 0.0);
  }
}

// A corner reflector on each unit's boresight: the radar model reports the
// hand-computed range rate, and after the CAN round trip (VrelLong/VrelLat at
// 0.25 m/s, positions at 0.2 m) the decoded range rate is within quantisation.
TEST(SimDoppler, RadarModelAndCanRoundTripKeepTheRangeRate) {
  const can::RadarProtocol protocol = can::RadarProtocol::load(vehicle().dbc_file, vehicle().mapping_file);
  for (size_t i = 0; i < 4; ++i) {
    const UnitConfig& u = vehicle().units[i];
    const SensorState s = sensorState({0, 0, 0}, kSpeed, kYawRate, u.mount.x, u.mount.y, u.mount.yaw);
    World w = emptyWorld();
    const Point2D p{s.pose.x + 10 * std::cos(s.pose.yaw), s.pose.y + 10 * std::sin(s.pose.yaw)};
    const int refl = addReflector(w, "r", p, s.pose.yaw + kPi);
    RadarModel radar(w, RadarModelOptions());
    Rng rng(1);
    std::vector<SimDetection> d;
    radar.cycle(s, rng, d, true);
    ASSERT_EQ(d.size(), 1u) << u.name;
    EXPECT_EQ(d[0].object, refl);
    EXPECT_NEAR(d[0].range, 10.0, 1e-9);
    EXPECT_NEAR(d[0].azimuth, 0.0, 1e-9);
    EXPECT_NEAR(d[0].range_rate, kBoresight[i], 1e-6) << u.name;

    // Encode as the simulator does (radial velocity vector) and decode.
    can::DetectionFields f;
    f.x = d[0].range * std::cos(d[0].azimuth);
    f.y = d[0].range * std::sin(d[0].azimuth);
    f.vx = d[0].range_rate * std::cos(d[0].azimuth);
    f.vy = d[0].range_rate * std::sin(d[0].azimuth);
    f.rcs = d[0].rcs;
    can::Frame frame;
    ASSERT_TRUE(protocol.encodeDetection(u.sensor_id, f, frame));
    can::DetectionFields back;
    ASSERT_EQ(protocol.decodeDetection(frame, back), can::DecodeStatus::kOk);
    EXPECT_NEAR(back.range_rate, kBoresight[i], 0.125 + 1e-9) << u.name;  // half a 0.25 m/s step
    EXPECT_NEAR(back.x, 10.0, 0.1 + 1e-9);
  }
}
