// CRadarNRD: our node registration decider, written against MRPT's
// CNodeRegistrationDecider interface. A node is due after
// registration_max_distance / registration_max_angle of odometry (as the
// stock deciders); its relative pose then comes from ICP of the scans since
// the previous node (a keyframe) against a submap of the last
// submap_keyframes keyframes at their current graph poses, seeded with the
// odometry increment. The ICP result is used only when it fits (inlier
// fraction) and agrees with odometry within a gate that grows with the
// distance travelled (or within gate_sigmas standard deviations of the
// odometry noise in use, whichever is wider); otherwise the odometry edge is
// used, with a drift-model covariance. The drift model's yaw random walk and
// xy error per metre start at the .ini's values (the prior and floor) and
// follow the noise estimated online from the accepted matches
// (OdometryNoiseEstimator), within the .ini's bounds. The match is point-to-line (keyframes.h) with the odometry
// increment as a Gaussian prior, so a direction the scans leave unconstrained
// (along a single wall) keeps the odometry's estimate. The stock CICPCriteriaNRD, by contrast, matches scan to scan
// from an identity guess and keeps ICP only within a hard-coded Mahalanobis
// distance of 0.18 from odometry.
#pragma once

#include <cmath>
#include <mrpt/graphslam/interfaces/CNodeRegistrationDecider.h>

#include "decisions.h"
#include "keyframes.h"

namespace radar_slam {
namespace slam {

class CRadarNRD : public mrpt::graphslam::deciders::CNodeRegistrationDecider<Graph2D> {
 public:
  CRadarNRD();
  bool updateState(mrpt::obs::CActionCollection::Ptr action, mrpt::obs::CSensoryFrame::Ptr observations,
                   mrpt::obs::CObservation::Ptr observation) override;
  void loadParams(const std::string& source_fname) override;
  void printParams() const override;

  struct Params {
    double registration_max_distance = 1.0;  // m
    double registration_max_angle = 15.0 * M_PI / 180.0;  // rad (given in deg)
    int submap_keyframes = 6;
    int keyframe_scans = 1;                  // scans per keyframe (0: all since the last node)
    int query_scans = 3;                     // the latest scans matched (the node's own first)
    MatchOptions match{/*max_dist=*/0.6};    // keys match_* of the section
    double inlier_distance = 0.3;            // m
    double min_inlier_fraction = 0.45;
    double gate_xy_abs = 0.15, gate_xy_per_m = 0.05;      // m, m per m travelled
    double gate_yaw_abs = 2.0 * M_PI / 180.0, gate_yaw_per_m = 1.0 * M_PI / 180.0;  // rad, rad per m (given in deg)
    double information_inflation = 2.0;      // scan-match information divided by this
    double floor_xy = 0.005, floor_yaw = 0.05 * M_PI / 180.0;  // m, rad (floor_sigma_yaw_deg): smallest edge uncertainty
    OdometryNoise odometry;                  // the prior (data sheet); xy_rel and yaw_per_sqrt_m are re-estimated
    // The gates also open to gate_sigmas standard deviations of the odometry
    // increment under the noise in use (0: the fixed gates alone).
    double gate_sigmas = 4.0;
    OdometryNoiseEstimator::Options noise;   // odom_noise_* keys, bounds odom_sigma_*_max
    // An odometry edge's yaw sigma is at least what the odometry message's
    // covariance grew by over the increment, when it carries one.
    bool use_message_covariance = true;
    // [ours] The odometry's distance scale, estimated from the accepted
    // matches (their prior-free along-track length against the odometry's,
    // weighted by the match's along-track information) once
    // odom_scale_min_samples matches of at least 0.5 m agree, within
    // ±odom_scale_max; the odometry increment (the prior's mean and the
    // match's seed) is corrected by it. Off: the prior is the raw increment,
    // and a tyre-radius error the prior treats as noise leaks into the edges
    // where the scans constrain the motion weakly along track.
    bool scale_estimate = false;
    int scale_min_samples = 20;
    double scale_max = 0.05;  // relative
  } params;

  const DecisionLog& decisions() const { return log_; }
  DecisionLog& decisions() { return log_; }
  const OdometryNoiseEstimator& noise() const { return noise_; }
  // odometry edges whose yaw sigma the message covariance raised
  size_t timesUsedMessageCovariance() const { return msg_cov_used_; }
  // The growth of the odometry message's yaw variance since the previous
  // scan (rad^2; < 0: the message carries none), before that scan's step.
  void addOdometryYawVariance(double dv) {
    if (dv >= 0.0) {
      msg_var_since_ += dv;
      msg_var_seen_ = true;
    }
  }

  // The distance scale error in use (odometry / matches - 1; 0 until estimated
  // or when params.scale_estimate is off) and the matches it rests on.
  double odometryScaleError() const;
  size_t odometryScaleSamples() const { return scale_n_; }

  size_t timesUsedIcp() const { return used_icp_; }
  size_t timesUsedOdometry() const { return used_odom_; }

 private:
  bool registerNode(const mrpt::obs::CObservation2DRangeScan* scan);
  Keyframes keyframes_;
  bool seen_first_ = false;
  double dist_since_ = 0.0;  // m of odometry path since the last node
  size_t used_icp_ = 0, used_odom_ = 0;
  DecisionLog log_;
  OdometryNoiseEstimator noise_;
  double msg_var_since_ = 0.0;  // rad^2 of the message's yaw variance since the last node
  bool msg_var_seen_ = false;
  size_t msg_cov_used_ = 0;
  double scale_w_ = 0.0, scale_wb_ = 0.0;  // Σ w, Σ w·(match/odometry - 1) along track
  size_t scale_n_ = 0;
};

}  // namespace slam
}  // namespace radar_slam
