// Doppler ego-motion from one aggregated cycle of all radar units, free of ROS.
//
// A stationary target seen by a unit mounted at r (base_link) moves, relative
// to that unit, with -(v + w x r). Its range rate (positive receding, see
// conventions.h) is therefore
//
//     range_rate_i = -u_i . (v + w x r_unit)
//                  = -u_x vx - u_y vy - w (r_x u_y - r_y u_x),
//
// with u_i the unit vector from the unit to the detection in base_link and
// (vx, vy, w) the base_link velocity and yaw rate. Each detection is one row
// of a linear system in (vx, vy, w). Moving targets, multi-bounce returns
// (n times the range rate) and clutter are outliers: the system is solved by
// least squares inside RANSAC (three-detection hypotheses), refined on the
// consensus set. The velocity is taken as constant over the cycle; the
// estimate is stamped at the mean measurement time (stamp + t) of its inliers.
//
// A cycle is refused, and the refusal counted by reason, when it has too few
// usable detections, too few inliers (or too small an inlier share), or when
// the inliers' geometry leaves (vx, vy, w) undetermined: all in one direction,
// or all from one unit (its lever arm makes w a combination of vx and vy).
// The optional non-holonomic constraint (no lateral velocity at one point of
// the body axis) enters the final fit as one more, weighted, row.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "radar_slam/cloud.h"
#include "radar_slam/config.h"
#include "radar_slam/conventions.h"
#include "radar_slam/options_table.h"

namespace radar_slam {

// The time an estimate is stamped at: the units of a cycle measure at
// different times (the ARS408s are not synchronised: 0 / 18 / 36 / 54 ms), so
// in a turn's transition each unit sees another yaw rate.
//   kYawRate: the time the yaw-rate estimate refers to: the estimate is a
//     weighted sum of the range rates, w^ = sum g_i z_i, so a yaw rate that
//     changes linearly over the cycle is sampled at sum g_i a_i,w t_i /
//     sum g_i a_i,w (a_i,w: the detection's yaw-rate coefficient, its lever
//     arm term); with the tuk-tuk's units about 20 ms after the mean time,
//     because the rear units' long lever arms carry most of the yaw rate.
//   kInlierMean: the mean measurement time of the inliers.
enum class EgoStamp { kYawRate = 0, kInlierMean = 1 };

struct EgoMotionOptions {
  int min_detections = 10;          // usable detections a cycle needs
  int min_inliers = 8;              // inliers a cycle needs
  double min_inlier_ratio = 0.3;    // inliers / usable detections
  double inlier_threshold = 0.25;   // m/s, |measured - predicted range rate| of an inlier
  int ransac_iterations = 80;       // hypotheses at most (stops early once the consensus is certain)
  double min_range = 0.3;           // m, nearer detections (from their unit) are not used
  double max_abs_range_rate = 40.0; // m/s, larger |range rate| is not a plausible return
  double min_geometry = 0.005;      // smallest eigenvalue of the inliers' normalised information matrix
  double min_sigma = 0.02;          // m/s, floor of the residual standard deviation in the covariance
  uint64_t seed = 1;                // RANSAC sampling (deterministic)
  // Optional non-holonomic constraint: the point of base_link's x axis at
  // x = nonholonomic_x (the rear axle of a car; 0 for a vehicle that moves
  // along its heading at base_link, as the simulator's does) has no lateral
  // velocity: vy + w * nonholonomic_x = 0, within nonholonomic_sigma.
  bool nonholonomic = false;
  double nonholonomic_x = 0.0;      // m, base_link
  double nonholonomic_sigma = 0.02; // m/s
  EgoStamp stamp = EgoStamp::kYawRate;  // see EgoStamp

  // The settable keys with bounds, unit and meaning (src/ego/ego_motion.cpp);
  // the defaults are the initialisers above. `seed` is not a key.
  static const OptionTable<EgoMotionOptions>& table();
};

// Why a cycle gave no estimate, or a point was not used.
enum class EgoReject : int {
  kTooFewDetections = 0,  // fewer than min_detections usable detections
  kTooFewInliers,         // the best consensus is below min_inliers or min_inlier_ratio
  kDegenerateGeometry,    // the inliers leave (vx, vy, w) undetermined
  kCount
};
const char* egoRejectName(EgoReject r);

enum class EgoPointSkip : int {
  kUnknownUnit = 0,  // the unit index has no mount in the configuration
  kNonFinite,        // NaN / Inf position or range rate
  kTooClose,         // within min_range of its unit
  kImplausibleRate,  // |range rate| above max_abs_range_rate
  kCount
};
const char* egoPointSkipName(EgoPointSkip r);

struct EgoMotion {
  Time stamp = 0.0;            // mean measurement time of the inliers
  double vx = 0.0;             // m/s, forward, base_link
  double vy = 0.0;             // m/s, lateral (left), base_link
  double yaw_rate = 0.0;       // rad/s, counter-clockwise
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  // of (vx, vy, yaw_rate)
  int detections = 0;          // points in the cloud
  int usable = 0;              // points that entered the fit
  int inliers = 0;
  double inlier_ratio = 0.0;   // inliers / usable
  double residual_rms = 0.0;   // m/s, over the inliers
  double speed() const { return vx; }
};

struct EgoMotionStats {
  uint64_t cycles = 0, estimates = 0;
  std::array<uint64_t, static_cast<size_t>(EgoReject::kCount)> rejected{};
  std::array<uint64_t, static_cast<size_t>(EgoPointSkip::kCount)> skipped{};
};

class EgoMotionEstimator {
 public:
  // mounts[i] is the mount of the unit with index i (the `unit` field of radar/points).
  // Throws std::invalid_argument on an option out of range.
  EgoMotionEstimator(const std::vector<Mount>& mounts, const EgoMotionOptions& o = EgoMotionOptions());
  static std::vector<Mount> mountsOf(const VehicleConfig& c);

  // Estimates the ego-motion of one cloud. Returns true with `out` filled, or
  // false with `why` set (and counted). `inlier` (optional) gets one flag per
  // cloud point: 1 when the point is in the consensus set.
  bool estimate(const Cloud& c, EgoMotion& out, EgoReject* why = nullptr, std::vector<uint8_t>* inlier = nullptr);

  // The range rate a stationary target at base_link (x, y) would show to unit
  // `unit` under the ego-motion `m` (NaN for an unknown unit or a point on the unit).
  double staticRangeRate(const EgoMotion& m, int unit, double x, double y) const;

  const EgoMotionStats& stats() const { return stats_; }
  const EgoMotionOptions& options() const { return o_; }

 private:
  std::vector<Mount> mounts_;
  std::vector<bool> known_;
  EgoMotionOptions o_;
  EgoMotionStats stats_;
  uint64_t rng_;
  // Scratch, reused between cycles.
  std::vector<Eigen::Vector3d> rows_;
  std::vector<double> z_, t_;
  std::vector<int> index_;
};

}  // namespace radar_slam
