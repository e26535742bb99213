#include "radar_slam/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace radar_slam {
namespace sim {

namespace {
std::string pieceField(size_t i, const char* f) { return "route.pieces[" + std::to_string(i) + "]." + f; }
}  // namespace

std::vector<PathSample> sampleLap(const RouteSpec& r, double ds) {
  if (r.pieces.empty()) throw std::invalid_argument("route.pieces: empty");
  std::vector<PathSample> out;
  PathSample cur;
  cur.pose = r.start;
  cur.piece = 0;
  out.push_back(cur);
  for (size_t i = 0; i < r.pieces.size(); ++i) {
    const RoutePiece& p = r.pieces[i];
    // Curvature as a function of the arc length within the piece.
    double len = 0.0, k0 = 0.0, lc = 0.0, la = 0.0;
    if (p.turn == 0.0) {
      if (!(p.straight > 0.0)) throw std::invalid_argument(pieceField(i, "straight") + ": must be > 0 m");
      len = p.straight;
    } else {
      if (!(p.radius > 0.0)) throw std::invalid_argument(pieceField(i, "radius") + ": must be > 0 m");
      if (p.transition < 0.0) throw std::invalid_argument(pieceField(i, "transition") + ": must be >= 0 m");
      lc = p.transition;
      la = p.radius * std::fabs(p.turn) - lc;
      if (la < 0.0)
        throw std::invalid_argument(pieceField(i, "transition") + ": too long for the turn (radius x angle < transition)");
      k0 = (p.turn > 0 ? 1.0 : -1.0) / p.radius;
      len = 2.0 * lc + la;
    }
    auto kappa = [&](double u) {
      if (p.turn == 0.0) return 0.0;
      if (u < lc) return k0 * u / lc;
      if (u > lc + la) return k0 * std::max(0.0, len - u) / lc;
      return k0;
    };
    const int n = std::max(1, static_cast<int>(std::ceil(len / ds - 1e-9)));
    const double h = len / n;
    for (int k = 0; k < n; ++k) {
      const double km = kappa((k + 0.5) * h);
      const double yaw_mid = cur.pose.yaw + 0.5 * km * h;
      cur.pose.x += std::cos(yaw_mid) * h;
      cur.pose.y += std::sin(yaw_mid) * h;
      cur.pose.yaw = wrapAngle(cur.pose.yaw + km * h);
      cur.s += h;
      cur.kappa = kappa((k + 1) * h);
      cur.piece = static_cast<int>(i);
      out.push_back(cur);
    }
  }
  // Resample to a uniform step so that laps repeat sample for sample.
  const double total = out.back().s;
  const int n = std::max(2, static_cast<int>(std::lround(total / ds)));
  std::vector<PathSample> u;
  u.reserve(static_cast<size_t>(n) + 1);
  size_t j = 0;
  for (int k = 0; k <= n; ++k) {
    const double s = total * k / n;
    while (j + 2 < out.size() && out[j + 1].s < s) ++j;
    const PathSample& a = out[j];
    const PathSample& b = out[j + 1];
    const double f = b.s > a.s ? std::max(0.0, std::min(1.0, (s - a.s) / (b.s - a.s))) : 0.0;
    PathSample q;
    q.s = s;
    q.pose = interpolate(a.pose, b.pose, f);
    q.kappa = a.kappa + f * (b.kappa - a.kappa);
    q.piece = f < 0.5 ? a.piece : b.piece;
    u.push_back(q);
  }
  return u;
}

void checkLoopCloses(const std::vector<PathSample>& lap) {
  const Pose2D& a = lap.front().pose;
  const Pose2D& b = lap.back().pose;
  const double gap = std::hypot(a.x - b.x, a.y - b.y);
  const double turn = rad2deg(std::fabs(wrapAngle(a.yaw - b.yaw)));
  if (gap > 0.05 || turn > 0.5) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "route.pieces: the loop does not close (it ends %.2f m and %.1f deg from the start)",
                  gap, turn);
    throw std::invalid_argument(buf);
  }
}

Trajectory::Trajectory(const RouteSpec& r, int laps, double speed, double t0) : laps_(laps), t0_(t0) {
  if (laps < 1) throw std::invalid_argument("--laps: must be >= 1");
  if (!(speed > 0.0)) throw std::invalid_argument("--speed: must be > 0 m/s");
  lap_ = sampleLap(r, ds_);
  lap_length_ = lap_.back().s;
  ds_ = lap_length_ / static_cast<double>(lap_.size() - 1);
  checkLoopCloses(lap_);
  const SpeedLimits& L = r.speed;
  const size_t n = static_cast<size_t>(laps) * (lap_.size() - 1) + 1;
  v_.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double k = std::fabs(sample(i).kappa);
    v_[i] = k > 1e-9 ? std::min(speed, std::sqrt(L.max_lateral_accel / k)) : speed;
  }
  v_.front() = v_.back() = 0.0;
  for (size_t i = 1; i < n; ++i) v_[i] = std::min(v_[i], std::sqrt(v_[i - 1] * v_[i - 1] + 2.0 * L.max_accel * ds_));
  for (size_t i = n - 1; i-- > 0;) v_[i] = std::min(v_[i], std::sqrt(v_[i + 1] * v_[i + 1] + 2.0 * L.max_decel * ds_));
  t_dep_ = t0 + L.standstill_before;
  t_.assign(n, t_dep_);
  for (size_t i = 1; i < n; ++i) t_[i] = t_[i - 1] + 2.0 * ds_ / (v_[i - 1] + v_[i]);
  t_arr_ = t_.back();
  t_end_ = t_arr_ + L.standstill_after;
  for (size_t i = 0; i < n; ++i) max_yaw_rate_ = std::max(max_yaw_rate_, std::fabs(v_[i] * sample(i).kappa));
}

MotionState Trajectory::at(double t) const {
  MotionState m;
  if (t <= t_dep_) {
    m.pose = lap_.front().pose;
    return m;
  }
  if (t >= t_arr_) {
    m.pose = lap_.back().pose;
    m.distance = distance();
    return m;
  }
  const size_t i = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  const double f = (t - t_[i]) / (t_[i + 1] - t_[i]);
  const PathSample& a = sample(i);
  const PathSample& b = sample(i + 1);
  // Within one step the speed changes linearly in time, so the arc length is quadratic.
  const double v = v_[i] + f * (v_[i + 1] - v_[i]);
  const double dt = t_[i + 1] - t_[i];
  const double s_frac = (v_[i] * f * dt + 0.5 * (v - v_[i]) * f * dt) / ds_;
  m.pose = interpolate(a.pose, b.pose, std::max(0.0, std::min(1.0, s_frac)));
  m.speed = v;
  m.yaw_rate = v * (a.kappa + s_frac * (b.kappa - a.kappa));
  m.distance = (static_cast<double>(i) + s_frac) * ds_;
  return m;
}

std::vector<double> Trajectory::lapTimes() const {
  std::vector<double> out;
  const size_t per = lap_.size() - 1;
  for (int k = 1; k <= laps_; ++k) out.push_back(t_[static_cast<size_t>(k) * per] - t_[static_cast<size_t>(k - 1) * per]);
  return out;
}

}  // namespace sim
}  // namespace radar_slam
