#include "radar_slam/slam/synthetic_garage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace radar_slam {
namespace slam {

namespace {

struct Segment {
  double ax, ay, bx, by;
};

// Pose on the loop at arc length s (garage coordinates); the loop starts at
// the middle of its lower straight heading +x, counter-clockwise.
Pose2D loopPose(const GarageOptions& o, double s, double* curvature) {
  const double R = o.corner_radius, a = 0.5 * o.path_length - R, b = 0.5 * o.path_width;
  const double arc = 0.5 * kPi * R, side = 2.0 * (b - R);
  const double lap = 4.0 * a + 2.0 * side + 4.0 * arc;
  s = std::fmod(s, lap);
  if (s < 0) s += lap;
  *curvature = 0.0;
  auto onArc = [&](double cx, double cy, double a0, double u) {
    *curvature = 1.0 / R;
    const double ang = a0 + u / R;
    return Pose2D{cx + R * std::cos(ang), cy + R * std::sin(ang), wrapAngle(ang + 0.5 * kPi)};
  };
  if (s < a) return {s, -b, 0.0};
  s -= a;
  if (s < arc) return onArc(a, -b + R, -0.5 * kPi, s);
  s -= arc;
  if (s < side) return {a + R, -b + R + s, 0.5 * kPi};
  s -= side;
  if (s < arc) return onArc(a, b - R, 0.0, s);
  s -= arc;
  if (s < 2 * a) return {a - s, b, kPi};
  s -= 2 * a;
  if (s < arc) return onArc(-a, b - R, 0.5 * kPi, s);
  s -= arc;
  if (s < side) return {-a - R, b - R - s, -0.5 * kPi};
  s -= side;
  if (s < arc) return onArc(-a, -b + R, kPi, s);
  s -= arc;
  return {-a + s, -b, 0.0};
}

double lapLength(const GarageOptions& o) {
  const double R = o.corner_radius, a = 0.5 * o.path_length - R, b = 0.5 * o.path_width;
  return 4.0 * a + 4.0 * (b - R) + 2.0 * kPi * R;
}

std::vector<Segment> walls(const GarageOptions& o) {
  const double X = 0.5 * o.length, Y = 0.5 * o.width;
  std::vector<Segment> w = {{-X, -Y, X, -Y}, {X, -Y, X, Y}, {X, Y, -X, Y}, {-X, Y, -X, -Y}};
  const double h = 0.5 * o.column_size;
  for (int k = 0; k < o.columns; ++k) {
    const double cx = (k - 0.5 * (o.columns - 1)) * o.column_spacing;
    w.push_back({cx - h, -h, cx + h, -h});
    w.push_back({cx + h, -h, cx + h, h});
    w.push_back({cx + h, h, cx - h, h});
    w.push_back({cx - h, h, cx - h, -h});
  }
  return w;
}

double castRay(const std::vector<Segment>& w, double ox, double oy, double ang) {
  const double ux = std::cos(ang), uy = std::sin(ang);
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : w) {
    const double dx = s.bx - s.ax, dy = s.by - s.ay;
    const double den = ux * dy - uy * dx;
    if (std::fabs(den) < 1e-12) continue;
    const double rx = s.ax - ox, ry = s.ay - oy;
    const double t = (rx * dy - ry * dx) / den;
    const double u = (rx * uy - ry * ux) / den;
    if (t > 1e-6 && u >= 0.0 && u <= 1.0 && t < best) best = t;
  }
  return best;
}

}  // namespace

GarageData simulateGarage(const GarageOptions& o) {
  GarageData d;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double duration = o.laps * lapLength(o) / o.speed;
  double k0;
  const Pose2D start = loopPose(o, 0.0, &k0);
  auto truth = [&](double t, double* curvature) { return between(start, loopPose(o, o.speed * t, curvature)); };

  // Odometry: speed with a scale error, yaw rate integrated with a heading random walk.
  const double dt = 1.0 / o.odom_rate;
  Pose2D odo;
  double yaw_noise = 0.0;
  for (long i = 0;; ++i) {
    const double t = double(i) * dt;
    if (t > duration + 0.2) break;
    double curv;
    d.ground_truth.push_back({t, truth(t, &curv)});
    d.odometry.push_back({t, odo});
    const double v = o.speed * (1.0 + o.odom_scale_error), w = o.speed * curv;
    const double ds = o.speed * dt;
    yaw_noise = o.odom_yaw_walk * std::sqrt(ds) * gauss(rng);
    const double yaw_mid = odo.yaw + 0.5 * (w * dt + yaw_noise);
    odo.x += v * dt * std::cos(yaw_mid);
    odo.y += v * dt * std::sin(yaw_mid);
    odo.yaw = wrapAngle(odo.yaw + w * dt + yaw_noise);
  }

  const std::vector<Segment> w = walls(o);
  const double period = 1.0 / o.scan_rate;
  const double inc = 2.0 * kPi / o.beams;
  size_t valid = 0, total = 0;
  for (long k = 0;; ++k) {
    const double stamp = 0.01 + double(k) * period;
    if (stamp + period > duration) break;
    Scan s;
    s.stamp = stamp;
    s.angle_min = -kPi;
    s.angle_increment = inc;
    s.angle_max = -kPi + inc * (o.beams - 1);
    s.time_increment = o.sweep_timing ? period / o.beams : 0.0;
    s.scan_time = period;
    s.range_min = 0.2;
    s.range_max = o.max_range;
    s.ranges.assign(size_t(o.beams), std::numeric_limits<float>::infinity());
    s.intensities.assign(size_t(o.beams), 0.f);
    const bool sector_out = uni(rng) < o.sector_dropout_prob;
    const double sector_from = -kPi + 2.0 * kPi * uni(rng);
    for (int i = 0; i < o.beams; ++i) {
      const double t = s.beamTime(size_t(i));
      double curv;
      const Pose2D gp = compose(start, truth(t, &curv));  // in garage coordinates
      const double ang = s.angle(size_t(i));
      const double r = castRay(w, gp.x, gp.y, gp.yaw + ang + o.azimuth_sigma * gauss(rng));
      ++total;
      if (sector_out && std::fabs(wrapAngle(ang - sector_from)) < 0.25 * kPi) continue;
      if (!(r <= o.max_range) || uni(rng) > o.detection_prob) continue;
      double m = r + o.range_sigma * gauss(rng);
      if (uni(rng) < o.outlier_prob) m = (2.0 * r <= o.max_range && uni(rng) < 0.5) ? 2.0 * r : 0.5 + uni(rng) * (o.max_range - 0.5);
      if (m < s.range_min || m > s.range_max) continue;
      s.ranges[size_t(i)] = float(m);
      ++valid;
    }
    d.scans.push_back(std::move(s));
  }
  d.valid_fraction = total ? double(valid) / double(total) : 0.0;
  return d;
}

double distanceToStructure(const GarageOptions& o, double mx, double my) {
  double k0;
  const Pose2D start = loopPose(o, 0.0, &k0);
  const Point2D g = transform(start, mx, my);  // garage coordinates
  double d = std::numeric_limits<double>::infinity();
  for (const Segment& s : walls(o)) {
    const double dx = s.bx - s.ax, dy = s.by - s.ay;
    const double u = std::clamp(((g.x - s.ax) * dx + (g.y - s.ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
    d = std::min(d, std::hypot(g.x - (s.ax + u * dx), g.y - (s.ay + u * dy)));
  }
  return d;
}

}  // namespace slam
}  // namespace radar_slam
