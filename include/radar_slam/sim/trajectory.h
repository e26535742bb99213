// The true motion: the route's pieces (straights and turns with clothoid
// transitions, so the curvature and the yaw rate are continuous) sampled
// along the arc length, repeated for N laps, and a speed profile that starts
// and ends at rest and respects the cruise speed, the longitudinal
// acceleration limits and the lateral acceleration in turns. base_link moves
// along its heading (no side slip); its yaw rate is speed times curvature.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "radar_slam/geometry.h"
#include "radar_slam/sim/world.h"

namespace radar_slam {
namespace sim {

struct PathSample {
  double s = 0;  // m along the lap
  Pose2D pose;   // world frame
  double kappa = 0;  // 1/m, positive left
  int piece = 0;     // index into RouteSpec::pieces
};

// One lap of the route, every `ds` metres. Throws std::invalid_argument with
// the field ("route.pieces[3].radius: ...") on a malformed piece.
std::vector<PathSample> sampleLap(const RouteSpec& r, double ds = 0.01);

// Throws std::invalid_argument ("route.pieces: the loop does not close ...")
// unless the lap ends within 5 cm and 0.5 deg of its start.
void checkLoopCloses(const std::vector<PathSample>& lap);

struct MotionState {
  Pose2D pose;            // base_link in the world frame
  double speed = 0;       // m/s, forward
  double yaw_rate = 0;    // rad/s
  double distance = 0;    // m travelled
};

class Trajectory {
 public:
  // `laps` laps at cruise speed `speed`, leaving the start at rest at
  // t0 + standstill_before. Throws std::invalid_argument naming the field.
  Trajectory(const RouteSpec& r, int laps, double speed, double t0);

  MotionState at(double t) const;
  double startTime() const { return t0_; }
  double endTime() const { return t_end_; }
  double departure() const { return t_dep_; }
  double lapLength() const { return lap_length_; }
  double distance() const { return lap_length_ * laps_; }
  double maxYawRate() const { return max_yaw_rate_; }
  // Time of each lap (crossing the start line again).
  std::vector<double> lapTimes() const;
  const Pose2D& startPose() const { return lap_.front().pose; }

 private:
  std::vector<PathSample> lap_;
  int laps_ = 1;
  double ds_ = 0.01, lap_length_ = 0;
  std::vector<double> v_, t_;  // per sample of the whole run (laps * lap samples + 1)
  double t0_ = 0, t_dep_ = 0, t_arr_ = 0, t_end_ = 0, max_yaw_rate_ = 0;
  const PathSample& sample(size_t i) const { return lap_[i % (lap_.size() - 1)]; }
};

}  // namespace sim
}  // namespace radar_slam
