// The radar model of one unit cycle (ROS-free): which scattering centres a
// unit sees (field of view, occlusion by 2D ray casting, front faces), their
// mean SNR by the radar equation (RCS, R^4, antenna pattern), Swerling-1
// fading against a detection threshold, resolution cells that merge echoes,
// peak detection over neighbouring cells,
// measurement noise, the Doppler of the true ego motion with the unit's lever
// arm, and the multipath of metal surfaces:
//  * vehicle-wall multi-bounce: a flat surface at perpendicular distance R
//    gives a glint at R and ghosts at n R with n times the range rate
//    (n = 2..max_order), smeared in azimuth (the arcs of thesis Fig. 5.1);
//  * mirror images: a car, column or reflector seen by way of a metal surface
//    appears at its reflection behind that surface;
//  * clutter: false alarms from the world's clutter models (snow outdoors);
//  * moving objects (World::movers, placed by moveTo): their own scattering
//    centres with the Doppler of the relative velocity (class "moving"); they
//    occlude what lies behind them, have no mirror images or multi-bounce.
// Every detection keeps its truth class and the object it came from.
// Quantisation is left to the protocol encoding.
#pragma once

#include <string>
#include <vector>

#include "radar_slam/geometry.h"
#include "radar_slam/sim/rng.h"
#include "radar_slam/sim/visibility.h"
#include "radar_slam/sim/world.h"

namespace radar_slam {
namespace sim {

enum class DetectionClass : uint8_t { kDirect = 0, kMultibounce = 1, kMirror = 2, kClutter = 3, kMoving = 4 };
constexpr int kDetectionClasses = 5;
const char* className(DetectionClass c);

struct RadarModelOptions {
  double fov = deg2rad(75.0);      // rad, half field of view
  double max_range = 100.0;        // m
  double min_range = 0.3;          // m
  // Radar equation: mean SNR = ref_snr + (rcs - ref_rcs) - 40 log10(R / ref_range) - pattern losses.
  double ref_snr_db = 12.0, ref_rcs_dbsm = 10.0, ref_range = 70.0;
  double threshold_db = 12.0;      // detection threshold on the faded SNR
  double edge_loss_db = 6.0;       // two-way azimuth pattern loss at the edge of the field of view
  double elevation_half_width = deg2rad(8.0);  // rad, 3 dB (two-way) half width in elevation
  double radar_height = 0.64;      // m (Table 4.1 z)
  double range_cell = 0.4;         // m, resolution cell (echoes in one cell merge)
  double azimuth_cell = deg2rad(2.0);
  unsigned max_clusters = 250;     // per unit cycle (ARS408 cluster list)
  bool peak_detection = true;      // keep only cells that are local maxima of their 3 x 3 neighbourhood
  // Noise (1 sigma): azimuth grows linearly from boresight to the edge.
  double range_sigma = 0.10, azimuth_sigma_boresight = deg2rad(0.5), azimuth_sigma_edge = deg2rad(1.5);
  double range_rate_sigma = 0.05, rcs_sigma_db = 1.0;
  // Multipath.
  int max_order = 3;               // vehicle-wall bounces: ghosts at 2R .. max_order R
  double vehicle_loss_db = 3.0;    // loss of each bounce off the vehicle body
  double ghost_azimuth_spread = deg2rad(12.0);  // rad, half width of the azimuth smear
  double ghosts_per_order = 2.0;   // mean ghost echoes per order and glint (Poisson, at least 1)
  double mirror_max_loss_db = 3.0; // surfaces with a lower reflection loss make mirror images
};

struct SimDetection {
  double range = 0, azimuth = 0;  // m, rad (sensor frame, counter-clockwise from boresight)
  double range_rate = 0;          // m/s, positive receding
  double rcs = 0;                 // dBsm as reported
  double snr_db = 0;
  DetectionClass cls = DetectionClass::kDirect;
  int object = 0;
};

// The kinematic state of the unit at its measurement time, in the world frame.
struct SensorState {
  Pose2D pose;        // the unit's pose (boresight = yaw)
  Point2D velocity;   // m/s, of the unit's origin (including the lever arm)
};

// The unit state from the vehicle (base_link) pose, its forward speed and yaw
// rate (base_link has no lateral velocity) and the unit's mount in base_link.
SensorState sensorState(const Pose2D& base, double speed, double yaw_rate, double mount_x, double mount_y,
                        double mount_yaw);

// The Doppler range rate of a static point p seen from s (positive receding).
double staticRangeRate(const SensorState& s, const Point2D& p);

class RadarModel {
 public:
  RadarModel(const World& world, const RadarModelOptions& o);

  // One unit cycle: detections sorted by range (their ids are the positions).
  // `noise_free` leaves out fading, noise, clutter and the azimuth smear and
  // reports every echo above threshold at its mean SNR (for analytic tests).
  void cycle(const SensorState& s, Rng& rng, std::vector<SimDetection>& out, bool noise_free = false);

  // Places the world's moving objects at time t (s after the run starts) for
  // the cycles that follow; without movers it does nothing.
  void moveTo(double t);

  const RadarModelOptions& options() const { return o_; }
  const std::vector<int>& glintSegments() const { return glint_; }
  const std::vector<int>& mirrorSegments() const { return mirror_; }

 private:
  struct Echo {
    double range, azimuth, range_rate;
    double snr_lin;   // mean SNR (linear), before fading
    double rcs_lin;   // effective RCS (m^2)
    DetectionClass cls;
    int object;
  };
  double meanSnrDb(double rcs_dbsm, double range, double azimuth, double z) const;
  void directEchoes(const SensorState& s, const Scatterer* first, size_t n, Point2D target_velocity, DetectionClass cls,
                    std::vector<Echo>& e) const;
  const std::vector<Segment>& segments() const { return world_.movers.empty() ? world_.segments : segments_; }
  void glintEchoes(const SensorState& s, Rng& rng, bool noise_free, std::vector<Echo>& e) const;
  void mirrorEchoes(const SensorState& s, std::vector<Echo>& e);
  void clutterEchoes(const SensorState& s, Rng& rng, std::vector<SimDetection>& out) const;
  bool inFov(double azimuth) const { return azimuth >= -o_.fov && azimuth <= o_.fov; }
  double scattererRcs(const Scatterer& sc, const Point2D& from, const Point2D& u) const;

  const World& world_;
  RadarModelOptions o_;
  std::vector<int> glint_, mirror_;
  std::vector<int> mirrored_scatterers_;
  AngularIndex index_, mirror_index_;
  // Moving objects at the time of moveTo: the world's segments followed by the
  // movers' (placed), the movers' centres (placed, seg0/seg1 into segments_).
  std::vector<Segment> segments_;
  std::vector<Scatterer> moving_;
  struct Placed {
    Point2D velocity;
    size_t first = 0, count = 0;  // in moving_
  };
  std::vector<Placed> placed_;
  std::vector<Echo> echoes_;
  struct Power {
    long key;
    double snr, rcs;
    int strongest;
  };
  std::vector<Power> powers_;
};

}  // namespace sim
}  // namespace radar_slam
