#include "radar_slam/slam/deskew.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace radar_slam {
namespace slam {

const char* toString(DeskewResult r) {
  switch (r) {
    case DeskewResult::kOk: return "ok";
    case DeskewResult::kTooFewBeams: return "too_few_beams";
    case DeskewResult::kOdometryNotYet: return "odometry_not_yet";
    case DeskewResult::kOdometryTooOld: return "odometry_too_old";
  }
  return "unknown";
}

void beamTimeSpan(const Scan& s, Time* first, Time* last) {
  const Time a = s.stamp;
  const Time b = s.size() ? s.beamTime(s.size() - 1) : s.stamp;
  *first = std::min(a, b);
  *last = std::max(a, b);
}

namespace {

bool usableRange(float r, double rmin, double rmax) {
  return std::isfinite(r) && r >= rmin && r <= rmax;
}

// mrpt::ros1bridge::fromROS(LaserScan): beam times ignored; MRPT beam k is
// taken from ROS beam int((N-1)/ap · (-ap/2 - angle_min + k·ap/(N-1))),
// wrapped by ±N; valid iff range_min < r < 0.95·range_max. The message fields
// are float32 and the step is computed in float, as in the bridge (checked
// beam by beam against it in test_slam_ros). A negative increment gives the bridge a
// negative aperture, so such scans are first put in increasing angle order.
void timingBlind(const Scan& in, const Pose2D& scan_in_base, UniformScan* out) {
  Scan s = in;
  if (s.angle_increment < 0) {
    std::reverse(s.ranges.begin(), s.ranges.end());
    const double first = in.angle_min + double(in.size() - 1) * in.angle_increment;
    s.angle_max = in.angle_min;
    s.angle_min = first;
    s.angle_increment = -in.angle_increment;
  }
  const size_t n = s.size();
  const float angle_min = float(s.angle_min), angle_max = float(s.angle_max);
  const float aperture = angle_max - angle_min;
  // as the bridge computes them: step and its inverse in float, the rest in double
  const double ang_step = double(aperture / float(n - 1));
  const double fov05 = 0.5 * double(aperture);
  const double inv_ang_step = double(float(n - 1) / aperture);
  const float range_max = float(s.range_max), range_min = float(s.range_min);
  out->stamp = s.stamp;
  out->aperture = aperture;
  out->range_min = s.range_min;
  out->range_max = s.range_max;
  out->sensor_pose = scan_in_base;
  out->ranges.assign(n, range_max);
  out->valid.assign(n, 0);
  for (size_t k = 0; k < n; ++k) {
    int i_ros = int(inv_ang_step * (-fov05 - angle_min + ang_step * double(k)));
    if (i_ros < 0)
      i_ros += int(n);
    else if (i_ros >= int(n))
      i_ros -= int(n);
    const float r = s.ranges[size_t(i_ros)];
    out->ranges[k] = std::isfinite(r) ? r : range_max;
    out->valid[k] = (r < range_max * 0.95f) && (r > range_min);
  }
}

struct Polar {
  double x = 0, y = 0, rho = 0, f = 0;  // grid frame; f = fractional grid index
  bool ok = false;
};

}  // namespace

DeskewResult convertScan(const Scan& s, const PoseHistory& odom, const Pose2D& scan_in_base,
                         const DeskewOptions& options, UniformScan* out) {
  const size_t n = s.size();
  if (n < 2 || s.angle_increment == 0.0 || !std::isfinite(s.angle_increment)) return DeskewResult::kTooFewBeams;
  if (!options.deskew) {
    timingBlind(s, scan_in_base, out);
    return DeskewResult::kOk;
  }
  Time first, last;
  beamTimeSpan(s, &first, &last);
  if (odom.empty() || odom.latest() < last) return DeskewResult::kOdometryNotYet;
  if (odom.earliest() > first) return DeskewResult::kOdometryTooOld;

  const double step = std::fabs(s.angle_increment);
  const double aperture = double(n - 1) * step;
  const double mid = s.angle_min + 0.5 * double(n - 1) * s.angle_increment;
  const bool full = double(n) * step >= 2.0 * kPi - 1e-6;
  out->stamp = s.stamp;
  out->aperture = aperture;
  out->range_min = s.range_min;
  out->range_max = s.range_max;
  out->sensor_pose = compose(scan_in_base, Pose2D{0.0, 0.0, mid});
  out->ranges.assign(n, float(s.range_max));
  out->valid.assign(n, 0);

  Pose2D base0;
  odom.at(s.stamp, base0);
  const Pose2D frame0 = compose(compose(base0, scan_in_base), Pose2D{0.0, 0.0, mid});  // grid frame at stamp

  // Every usable beam, moved into the grid frame at the stamp.
  std::vector<Polar> pts(n);
  for (size_t i = 0; i < n; ++i) {
    const float r = s.ranges[i];
    if (!usableRange(r, s.range_min, s.range_max)) continue;
    Pose2D base_i;
    if (!odom.at(s.beamTime(i), base_i)) return DeskewResult::kOdometryNotYet;  // not reached: span checked
    const Pose2D rel = between(frame0, compose(base_i, scan_in_base));  // scan frame at t_i in grid frame at stamp
    const double th = s.angle(i);
    const Point2D g = transform(rel, r * std::cos(th), r * std::sin(th));
    Polar& p = pts[i];
    p.x = g.x;
    p.y = g.y;
    p.rho = std::hypot(g.x, g.y);
    p.f = (std::atan2(g.y, g.x) + 0.5 * aperture) / step;
    p.ok = p.rho > 0.0;
  }

  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> seg_best(n, inf), pt_best(n, inf);
  auto binOf = [&](long k, size_t* out_k) {
    if (full) {
      k %= long(n);
      if (k < 0) k += long(n);
    } else if (k < 0 || k >= long(n)) {
      return false;
    }
    *out_k = size_t(k);
    return true;
  };
  // Isolated points: nearest grid ray.
  for (size_t i = 0; i < n; ++i) {
    if (!pts[i].ok) continue;
    size_t k;
    if (binOf(std::lround(pts[i].f), &k)) pt_best[k] = std::min(pt_best[k], pts[i].rho);
  }
  // Surface segments between neighbouring beams: intersect the grid rays
  // (preferred over the isolated-point assignment, which is off by up to half
  // a grid step in angle).
  auto join = [&](const Polar& a, const Polar& b) {
    if (!a.ok || !b.ok ||
        std::fabs(a.rho - b.rho) > options.max_join_jump + options.max_join_ratio * std::min(a.rho, b.rho))
      return;
    double fa = a.f, fb = b.f;
    if (full && std::fabs(fa - fb) > 0.5 * double(n)) (fa < fb ? fa : fb) += double(n);
    if (std::fabs(fa - fb) > options.max_join_steps) return;
    const double dx = b.x - a.x, dy = b.y - a.y;
    // the rays between the two beams, and the nearest ray of each end (the
    // surface extended by at most half a grid step)
    for (long k = std::lround(std::min(fa, fb)); k <= std::lround(std::max(fa, fb)); ++k) {
      size_t kk;
      if (!binOf(k, &kk)) continue;
      const double al = -0.5 * aperture + double(kk) * step;
      const double ux = std::cos(al), uy = std::sin(al);
      const double den = ux * dy - uy * dx;  // cross(u, d)
      double t;
      if (std::fabs(den) < 1e-12) {
        t = std::min(a.rho, b.rho);  // the segment lies along the ray
      } else {
        t = (a.x * dy - a.y * dx) / den;            // cross(a, d) / cross(u, d)
        const double sp = (a.x * uy - a.y * ux) / den;  // cross(a, u) / cross(u, d)
        const double ext = 0.5 / std::max(0.5, std::fabs(fa - fb)) + 1e-9;  // half a step, as a fraction of the segment
        if (sp < -ext || sp > 1.0 + ext) continue;
      }
      if (t > 0.0) seg_best[kk] = std::min(seg_best[kk], t);
    }
  };
  for (size_t i = 0; i + 1 < n; ++i) join(pts[i], pts[i + 1]);
  if (full) join(pts[n - 1], pts[0]);

  for (size_t k = 0; k < n; ++k) {
    const double r = seg_best[k] < inf ? seg_best[k] : pt_best[k];
    if (r < inf && r >= s.range_min && r <= s.range_max) {
      out->ranges[k] = float(r);
      out->valid[k] = 1;
    }
  }
  return DeskewResult::kOk;
}

std::vector<Point2D> pointsInBase(const UniformScan& u) {
  std::vector<Point2D> out;
  for (size_t k = 0; k < u.size(); ++k) {
    if (!u.valid[k]) continue;
    const double a = u.angle(k), r = u.ranges[k];
    out.push_back(transform(u.sensor_pose, r * std::cos(a), r * std::sin(a)));
  }
  return out;
}

}  // namespace slam
}  // namespace radar_slam
