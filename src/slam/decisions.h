// "Say why": what our deciders did with the candidate constraints they
// tried, and the odometry noise CRadarNRD estimates online from its accepted
// scan matches (internal to src/slam).
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <deque>
#include <map>
#include <string>
#include <vector>

namespace radar_slam {
namespace slam {

// Counts per outcome ("tried", "accepted", "rejected_by_GATE") and one line
// per decision for the debug log (the newest kMaxLines until taken).
class DecisionLog {
 public:
  void tried() { ++counts_["tried"]; }
  void accepted(const std::string& line) {
    ++counts_["accepted"];
    push(line + ": accepted");
  }
  void rejected(const std::string& gate, const std::string& line) {
    ++counts_["rejected_by_" + gate];
    push(line + ": rejected by " + gate);
  }
  void note(const std::string& line) { push(line); }
  const std::map<std::string, size_t>& counts() const { return counts_; }
  // The lines since the last call, oldest first.
  std::vector<std::string> take() {
    std::vector<std::string> out(lines_.begin(), lines_.end());
    lines_.clear();
    return out;
  }

 private:
  void push(const std::string& l) {
    lines_.push_back(l);
    if (lines_.size() > kMaxLines) lines_.pop_front();
  }
  static constexpr size_t kMaxLines = 2000;
  std::map<std::string, size_t> counts_{{"tried", 0}, {"accepted", 0}};
  std::deque<std::string> lines_;
};

// The odometry's noise from the scan matches CRadarNRD accepts: for a match
// with data information H (the scans alone) and the odometry prior P, the
// prior-free correction of the odometry increment is, to first order,
// nu = H^-1 (H + P) (x - x_odo). Over the last `window` well-conditioned
// matches, with d the odometry path of each:
//   yaw:  sigma^2 per metre = median(nu_yaw^2 / d) / 0.455 - median(var_match_yaw / d)
//   xy:   sigma^2 per metre^2 = median(|nu_xy|^2 / d^2) / 1.386 - median(var_match_xy / d^2)
// (0.455 and 1.386: the medians of chi-square with 1 and 2 degrees of
// freedom; var_match = match_var_scale * H^-1, the match's own noise as its
// edge states it (CRadarNRD: information_inflation), is taken off).
// Before `min_samples` matches, and while an estimate stays below min_ratio
// times the prior (the .ini's data-sheet figures), the prior is used; an
// estimate above is used, capped at the bounds. (On the simulated garage the
// radar's match noise lifts the yaw estimate to 2.5-3.4x the gyro's figure,
// where the prior is right; min_ratio 3 keeps it but for a few nodes.)
class OdometryNoiseEstimator {
 public:
  struct Options {
    bool enabled = true;
    int window = 50;
    int min_samples = 10;
    double min_distance = 0.2;  // m: shorter increments say too little
    double min_ratio = 3.0;     // an estimate replaces the prior only above min_ratio x prior
    double yaw_prior = 0.00087, yaw_max = 3.0 * M_PI / 180.0;  // rad per sqrt(m): floor (prior) and bound (3 deg)
    double xy_prior = 0.02, xy_max = 0.1;         // m per m
  };
  OdometryNoiseEstimator() = default;
  explicit OdometryNoiseEstimator(const Options& o) : o_(o) {}
  void setOptions(const Options& o) { o_ = o; }

  // Returns false (sample not used) when H is ill-conditioned.
  // nu: the prior-free correction (when not null and the sample is used).
  bool add(const Eigen::Matrix3d& H, const Eigen::Matrix3d& P, const Eigen::Vector3d& delta, double dist,
           double match_var_scale, Eigen::Vector3d* nu_out = nullptr);
  double yawPerSqrtM() const;   // in use: the prior, or an estimate above min_ratio x prior up to max
  double xyPerM() const;
  double yawEstimate() const { return yaw_est_; }  // raw (0 until min_samples)
  double xyEstimate() const { return xy_est_; }
  size_t samples() const { return n_; }

 private:
  void update();
  Options o_;
  std::deque<Eigen::Vector4d> s_;  // nu_yaw^2/d, var_yaw/d, |nu_xy|^2/d^2, var_xy/d^2
  double yaw_est_ = 0, xy_est_ = 0;
  size_t n_ = 0;
};

}  // namespace slam
}  // namespace radar_slam
