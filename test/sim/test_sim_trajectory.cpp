// The true motion: clothoid turns give a continuous yaw rate, poses follow
// the speed and yaw rate, the speed profile starts and ends at rest.
#include <gtest/gtest.h>

#include <cmath>

#include "radar_slam/sim/scenario.h"
#include "radar_slam/sim/trajectory.h"

using namespace radar_slam;
using namespace radar_slam::sim;

namespace {
RouteSpec square(double transition) {
  RouteSpec r;
  r.start = {0, 0, 0};
  for (int i = 0; i < 4; ++i) {
    r.pieces.push_back({10.0, 0, 0, 0});
    r.pieces.push_back({0, kPi / 2, 3.0, transition});
  }
  return r;
}
}  // namespace

TEST(SimTrajectory, ClothoidTurnsKeepTheYawRateContinuous) {
  for (double transition : {0.0, 1.5}) {
    const Trajectory t(square(transition), 2, 2.5, 0.0);
    double max_jump = 0, prev = 0;
    for (double s = 0; s < t.endTime(); s += 0.01) {
      const double w = t.at(s).yaw_rate;
      max_jump = std::max(max_jump, std::fabs(w - prev));
      prev = w;
    }
    // Without transitions the yaw rate steps by v / R = 0.83 rad/s at each turn.
    if (transition == 0.0) {
      EXPECT_GT(max_jump, 0.5);
    } else {
      EXPECT_LT(max_jump, 0.05);
    }
  }
}

TEST(SimTrajectory, PosesIntegrateSpeedAndYawRate) {
  const Trajectory t(square(1.5), 1, 2.5, 0.0);
  const double dt = 0.005;
  Pose2D p = t.at(0).pose;
  double err = 0;
  for (double s = 0; s + dt < t.endTime(); s += dt) {
    const MotionState a = t.at(s), b = t.at(s + dt);
    const double v = 0.5 * (a.speed + b.speed), w = 0.5 * (a.yaw_rate + b.yaw_rate);
    const double th = p.yaw + 0.5 * w * dt;
    p = {p.x + v * std::cos(th) * dt, p.y + v * std::sin(th) * dt, wrapAngle(p.yaw + w * dt)};
    err = std::max(err, std::hypot(p.x - b.pose.x, p.y - b.pose.y));
  }
  EXPECT_LT(err, 0.05);  // over a 52 m lap
  const Pose2D end = t.at(t.endTime()).pose;
  EXPECT_LT(std::hypot(end.x, end.y), 0.05);  // the loop closes
  EXPECT_EQ(t.at(0.5).speed, 0.0);             // standstill before leaving
  EXPECT_EQ(t.at(t.endTime() - 0.5).speed, 0.0);
  EXPECT_NEAR(t.lapLength(), 4 * 10.0 + 4 * (1.5 + 3.0 * kPi / 2), 0.02);
}

TEST(SimTrajectory, BadPiecesAreNamed) {
  RouteSpec r = square(1.5);
  r.pieces[3].transition = 10.0;  // longer than the turn
  try {
    sampleLap(r);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("route.pieces[3].transition"), std::string::npos) << e.what();
  }
  r = square(1.5);
  r.pieces[0].straight = 11.0;
  EXPECT_THROW(Trajectory(r, 1, 2.5, 0.0), std::invalid_argument);  // does not close
}
