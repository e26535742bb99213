// Planar geometry shared by every component: SE(2) poses, their composition
// and interpolation (translation lerped, rotation slerped: for a rotation
// about z, slerp is a linear step along the shortest arc of the yaw), and a
// time-indexed pose history that interpolates and never extrapolates.
#pragma once

#include <cmath>
#include <deque>

#include "radar_slam/conventions.h"

namespace radar_slam {

struct Pose2D {
  double x = 0.0, y = 0.0, yaw = 0.0;  // m, m, rad
};

struct Point2D {
  double x = 0.0, y = 0.0;
};

// a ⊕ b: b expressed in a's frame, returned in a's parent frame.
inline Pose2D compose(const Pose2D& a, const Pose2D& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrapAngle(a.yaw + b.yaw)};
}

inline Pose2D inverse(const Pose2D& p) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  return {-c * p.x - s * p.y, s * p.x - c * p.y, wrapAngle(-p.yaw)};
}

// The pose of b in a's frame (a⁻¹ ⊕ b).
inline Pose2D between(const Pose2D& a, const Pose2D& b) { return compose(inverse(a), b); }

inline Point2D transform(const Pose2D& p, double x, double y) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  return {p.x + c * x - s * y, p.y + s * x + c * y};
}

// s in [0, 1]: translation lerped, yaw slerped along the shortest arc.
inline Pose2D interpolate(const Pose2D& a, const Pose2D& b, double s) {
  return {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), wrapAngle(a.yaw + s * wrapAngle(b.yaw - a.yaw))};
}

struct StampedPose {
  Time t = 0.0;
  Pose2D pose;
};

// Where base_link was in odom at a given time: odometry history, or tf.
// Lookups fail (return false) outside what is known: no pose is ever guessed.
class PoseLookup {
 public:
  virtual ~PoseLookup() = default;
  virtual bool at(Time t, Pose2D& out) const = 0;
  // n poses at t0, t0 + dt, ...; false if any is unknown. Override when a
  // single walk is cheaper than n lookups.
  virtual bool atTimes(Time t0, double dt, size_t n, Pose2D* out) const;
  virtual bool empty() const = 0;
  virtual Time earliest() const = 0;
  virtual Time latest() const = 0;
};

// Poses in increasing time order; lookups interpolate between neighbours.
class PoseHistory : public PoseLookup {
 public:
  explicit PoseHistory(double keep_seconds = 10.0) : keep_(keep_seconds) {}

  // Returns false (and ignores the pose) unless t is later than the last one.
  bool add(Time t, const Pose2D& p);
  bool at(Time t, Pose2D& out) const override;
  bool atTimes(Time t0, double dt, size_t n, Pose2D* out) const override;
  bool empty() const override { return poses_.empty(); }
  Time earliest() const override { return poses_.empty() ? 0.0 : poses_.front().t; }
  Time latest() const override { return poses_.empty() ? 0.0 : poses_.back().t; }
  size_t size() const { return poses_.size(); }
  void clear() { poses_.clear(); }
  const std::deque<StampedPose>& poses() const { return poses_; }

 private:
  double keep_;
  std::deque<StampedPose> poses_;
};

}  // namespace radar_slam
