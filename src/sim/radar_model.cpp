#include "radar_slam/sim/radar_model.h"

#include <algorithm>
#include <cmath>

namespace radar_slam {
namespace sim {

const char* className(DetectionClass c) {
  switch (c) {
    case DetectionClass::kDirect: return "direct";
    case DetectionClass::kMultibounce: return "multibounce";
    case DetectionClass::kMirror: return "mirror";
    case DetectionClass::kClutter: return "clutter";
    case DetectionClass::kMoving: return "moving";
  }
  return "direct";
}

SensorState sensorState(const Pose2D& base, double speed, double yaw_rate, double mx, double my, double myaw) {
  SensorState s;
  s.pose = compose(base, {mx, my, myaw});
  // Rigid body: v_unit = v_base + w x r, with base_link moving along its heading.
  const double vx = speed - yaw_rate * my, vy = yaw_rate * mx;
  const double c = std::cos(base.yaw), sn = std::sin(base.yaw);
  s.velocity = {c * vx - sn * vy, sn * vx + c * vy};
  return s;
}

double staticRangeRate(const SensorState& s, const Point2D& p) {
  const double dx = p.x - s.pose.x, dy = p.y - s.pose.y;
  const double r = std::hypot(dx, dy);
  if (r < 1e-9) return 0.0;
  return -(s.velocity.x * dx + s.velocity.y * dy) / r;
}

RadarModel::RadarModel(const World& world, const RadarModelOptions& o) : world_(world), o_(o) {
  for (size_t i = 0; i < world_.segments.size(); ++i) {
    const Material& m = world_.material(world_.segments[i].material);
    if (std::isfinite(m.specular_rcs_dbsm)) glint_.push_back(static_cast<int>(i));
    if (m.reflection_loss_db <= o_.mirror_max_loss_db) mirror_.push_back(static_cast<int>(i));
  }
  for (size_t i = 0; i < world_.scatterers.size(); ++i)
    if (world_.object(world_.scatterers[i].object).mirrored) mirrored_scatterers_.push_back(static_cast<int>(i));
}

double RadarModel::meanSnrDb(double rcs_dbsm, double range, double azimuth, double z) const {
  const double a = azimuth / o_.fov;
  const double el = std::atan2(z - o_.radar_height, range) / o_.elevation_half_width;
  return o_.ref_snr_db + (rcs_dbsm - o_.ref_rcs_dbsm) - 40.0 * std::log10(range / o_.ref_range) -
         o_.edge_loss_db * a * a - std::min(40.0, 3.0 * el * el);
}

// RCS towards a radar in direction -u (u: unit vector from the radar to the centre).
double RadarModel::scattererRcs(const Scatterer& sc, const Point2D& /*from*/, const Point2D& u) const {
  double c = -(u.x * sc.n.x + u.y * sc.n.y);
  if (sc.two_sided) c = std::fabs(c);
  if (c <= 0.0) return -1e9;  // back face
  if (sc.type == ScattererType::kReflector) {
    const double off = std::acos(std::min(1.0, c)) / sc.pattern_half_width;
    return sc.rcs_dbsm - std::min(40.0, 3.0 * off * off);
  }
  return sc.rcs_dbsm + 10.0 * sc.angle_exponent * std::log10(std::max(c, 0.05));
}

void RadarModel::moveTo(double t) {
  if (world_.movers.empty()) return;
  segments_.assign(world_.segments.begin(), world_.segments.end());
  moving_.clear();
  placed_.clear();
  for (const Mover& m : world_.movers) {
    const MoverState st = moverState(m, t);
    const double c = std::cos(st.pose.yaw), sn = std::sin(st.pose.yaw);
    auto rot = [&](const Point2D& v) { return Point2D{c * v.x - sn * v.y, sn * v.x + c * v.y}; };
    const int off = static_cast<int>(segments_.size());
    for (Segment g : m.segments) {
      g.a = transform(st.pose, g.a.x, g.a.y);
      g.b = transform(st.pose, g.b.x, g.b.y);
      g.n = rot(g.n);
      segments_.push_back(g);
    }
    Placed p;
    p.velocity = st.velocity;
    p.first = moving_.size();
    p.count = m.scatterers.size();
    for (Scatterer sc : m.scatterers) {
      sc.p = transform(st.pose, sc.p.x, sc.p.y);
      sc.n = rot(sc.n);
      if (sc.seg0 >= 0) sc.seg0 += off;
      if (sc.seg1 >= 0) sc.seg1 += off;
      moving_.push_back(sc);
    }
    placed_.push_back(p);
  }
}

// Echoes of scattering centres moving with `vt` (0: the static world).
void RadarModel::directEchoes(const SensorState& s, const Scatterer* first, size_t n, Point2D vt, DetectionClass cls,
                              std::vector<Echo>& e) const {
  const Point2D S{s.pose.x, s.pose.y};
  const double cut = o_.threshold_db - 10.0;
  const double c = std::cos(s.pose.yaw), sn = std::sin(s.pose.yaw);
  const double r2min = o_.min_range * o_.min_range, r2max = o_.max_range * o_.max_range;
  const bool narrow = o_.fov < 0.5 * kPi;
  const double tan_fov = narrow ? std::tan(o_.fov) : 0.0;
  for (const Scatterer* it = first; it != first + n; ++it) {
    const Scatterer& sc = *it;
    const double dx = sc.p.x - S.x, dy = sc.p.y - S.y;
    const double r2 = dx * dx + dy * dy;
    if (r2 < r2min || r2 > r2max) continue;
    const double lx = c * dx + sn * dy, ly = -sn * dx + c * dy;  // in the sensor frame
    if (narrow && (lx <= 0.0 || std::fabs(ly) > lx * tan_fov)) continue;
    const double az = std::atan2(ly, lx);
    if (!inFov(az)) continue;
    const double r = std::sqrt(r2);
    const Point2D u{dx / r, dy / r};
    const double rcs = scattererRcs(sc, S, u);
    if (rcs < -200.0) continue;
    const double snr = meanSnrDb(rcs, r, az, sc.z);
    if (snr < cut) continue;
    if (!index_.visible(sc.p, sc.seg0, sc.seg1)) continue;
    // Range rate: the relative velocity along the line of sight (x - 0 == x: the static world is unchanged).
    e.push_back({r, az, -((s.velocity.x - vt.x) * u.x + (s.velocity.y - vt.y) * u.y), std::pow(10.0, 0.1 * snr),
                 std::pow(10.0, 0.1 * rcs), cls, sc.object});
  }
}

void RadarModel::glintEchoes(const SensorState& s, Rng& rng, bool noise_free, std::vector<Echo>& e) const {
  const Point2D S{s.pose.x, s.pose.y};
  const double cut = o_.threshold_db - 10.0;
  for (int gi : glint_) {
    const Segment& g = world_.segments[static_cast<size_t>(gi)];
    const double sx = g.b.x - g.a.x, sy = g.b.y - g.a.y;
    const double t = ((S.x - g.a.x) * sx + (S.y - g.a.y) * sy) / (g.length * g.length);
    if (t < 0.0 || t > 1.0) continue;  // the foot of the perpendicular is off the surface
    if (!g.two_sided && (S.x - g.a.x) * g.n.x + (S.y - g.a.y) * g.n.y <= 0.0) continue;
    const Point2D F{g.a.x + t * sx, g.a.y + t * sy};
    const double d = std::hypot(F.x - S.x, F.y - S.y);
    if (d < o_.min_range || d > o_.max_range) continue;
    const Point2D u{(F.x - S.x) / d, (F.y - S.y) / d};
    const double az = wrapAngle(std::atan2(u.y, u.x) - s.pose.yaw);
    if (std::fabs(az) > o_.fov + o_.ghost_azimuth_spread) continue;
    if (!index_.visible(F, gi)) continue;
    const Material& m = world_.material(g.material);
    const double z = world_.object(g.object).z;
    const double rr1 = -(s.velocity.x * u.x + s.velocity.y * u.y);
    if (inFov(az)) {
      const double snr = meanSnrDb(m.specular_rcs_dbsm, d, az, z);
      if (snr >= cut)
        e.push_back({d, az, rr1, std::pow(10.0, 0.1 * snr), std::pow(10.0, 0.1 * m.specular_rcs_dbsm),
                     DetectionClass::kDirect, g.object});
    }
    // radar -> surface -> vehicle -> surface ... -> radar: n R and n times the range rate.
    for (int n = 2; n <= o_.max_order; ++n) {
      const double r = n * d;
      if (r > o_.max_range) break;
      const double rcs = m.specular_rcs_dbsm - (n - 1) * (m.reflection_loss_db + o_.vehicle_loss_db);
      const int k = noise_free ? 1 : std::max(1, rng.poisson(o_.ghosts_per_order));
      for (int i = 0; i < k; ++i) {
        const double a = noise_free ? az : az + rng.uniform(-o_.ghost_azimuth_spread, o_.ghost_azimuth_spread);
        if (!inFov(a)) continue;
        const double snr = meanSnrDb(rcs, r, a, z);
        if (snr < cut) continue;
        e.push_back({r, a, n * rr1, std::pow(10.0, 0.1 * snr), std::pow(10.0, 0.1 * rcs),
                     DetectionClass::kMultibounce, g.object});
      }
    }
  }
}

void RadarModel::mirrorEchoes(const SensorState& s, std::vector<Echo>& e) {
  const Point2D S{s.pose.x, s.pose.y};
  const double cut = o_.threshold_db - 10.0;
  const double c = std::cos(s.pose.yaw), sn = std::sin(s.pose.yaw);
  const double r2min = o_.min_range * o_.min_range, r2max = o_.max_range * o_.max_range;
  const bool narrow = o_.fov < 0.5 * kPi;
  const double tan_fov = narrow ? std::tan(o_.fov) : 0.0;
  for (int gi : mirror_) {
    const Segment& g = world_.segments[static_cast<size_t>(gi)];
    const double sd = (S.x - g.a.x) * g.n.x + (S.y - g.a.y) * g.n.y;
    if (std::fabs(sd) < 0.1 || (!g.two_sided && sd < 0.0)) continue;
    const double loss = 2.0 * world_.material(g.material).reflection_loss_db;
    const Point2D Si{S.x - 2.0 * sd * g.n.x, S.y - 2.0 * sd * g.n.y};  // the radar's image
    bool built = false;
    for (int idx : mirrored_scatterers_) {
      const Scatterer& sc = world_.scatterers[static_cast<size_t>(idx)];
      const double xd = (sc.p.x - g.a.x) * g.n.x + (sc.p.y - g.a.y) * g.n.y;
      if (xd * sd <= 0.0) continue;  // behind the surface
      const Point2D X{sc.p.x - 2.0 * xd * g.n.x, sc.p.y - 2.0 * xd * g.n.y};  // the target's image
      const double dx = X.x - S.x, dy = X.y - S.y;
      const double r2 = dx * dx + dy * dy;
      if (r2 < r2min || r2 > r2max) continue;
      const double lx = c * dx + sn * dy, ly = -sn * dx + c * dy;
      if (narrow && (lx <= 0.0 || std::fabs(ly) > lx * tan_fov)) continue;
      const double az = std::atan2(ly, lx);
      if (!inFov(az)) continue;
      const double r = std::sqrt(r2);
      const double t = segmentCrossing(S, X, g.a, g.b);
      if (t < 0.0) continue;  // the path misses the reflecting surface
      // The target sees the radar's image: its RCS towards Si.
      const double ux = sc.p.x - Si.x, uy = sc.p.y - Si.y, ul = std::sqrt(ux * ux + uy * uy);
      const double rcs = scattererRcs(sc, Si, {ux / ul, uy / ul}) - loss;
      if (rcs < -200.0) continue;
      const double snr = meanSnrDb(rcs, r, az, sc.z);
      if (snr < cut) continue;
      const Point2D P{S.x + t * dx, S.y + t * dy};
      if (!index_.visible(P, gi)) continue;
      if (!built) {
        mirror_index_.build(segments(), Si, o_.max_range);
        built = true;
      }
      if (!mirror_index_.clear(P, sc.p, gi, sc.seg0, sc.seg1)) continue;
      e.push_back({r, az, -(s.velocity.x * dx + s.velocity.y * dy) / r, std::pow(10.0, 0.1 * snr),
                   std::pow(10.0, 0.1 * rcs), DetectionClass::kMirror, sc.object});
    }
  }
}

void RadarModel::clutterEchoes(const SensorState& s, Rng& rng, std::vector<SimDetection>& out) const {
  for (const ClutterModel& c : world_.clutter) {
    const int k = rng.poisson(c.rate_per_cycle);
    for (int i = 0; i < k; ++i) {
      double r = 0.0;
      if (c.mean_range > 0.0) {
        do r = c.min_range + c.mean_range * rng.exponential();
        while (r > c.max_range);
      } else {
        r = rng.uniform(c.min_range, c.max_range);
      }
      const double az = rng.uniform(-o_.fov, o_.fov);
      const Point2D p{s.pose.x + r * std::cos(s.pose.yaw + az), s.pose.y + r * std::sin(s.pose.yaw + az)};
      SimDetection d;
      d.range = r;
      d.azimuth = az;
      d.range_rate = staticRangeRate(s, p) + rng.normal(0.0, c.range_rate_sigma);
      d.rcs = rng.normal(c.rcs_mean_dbsm, c.rcs_sigma_db);
      d.snr_db = meanSnrDb(d.rcs, r, az, o_.radar_height);
      d.cls = DetectionClass::kClutter;
      d.object = 0;
      out.push_back(d);
    }
  }
}

void RadarModel::cycle(const SensorState& s, Rng& rng, std::vector<SimDetection>& out, bool noise_free) {
  out.clear();
  echoes_.clear();
  index_.build(segments(), {s.pose.x, s.pose.y}, o_.max_range);
  directEchoes(s, world_.scatterers.data(), world_.scatterers.size(), {0.0, 0.0}, DetectionClass::kDirect, echoes_);
  glintEchoes(s, rng, noise_free, echoes_);
  mirrorEchoes(s, echoes_);
  for (const Placed& p : placed_)
    directEchoes(s, moving_.data() + p.first, p.count, p.velocity, DetectionClass::kMoving, echoes_);

  // Resolution cells: echoes in one range-azimuth cell merge into one detection
  // (powers add; the strongest echo gives position, Doppler, class and object).
  struct Cell {
    long key;
    int echo;
  };
  std::vector<Cell> cells;
  cells.reserve(echoes_.size());
  const long n_az = static_cast<long>(std::ceil(2.0 * kPi / o_.azimuth_cell)) + 1;
  for (size_t i = 0; i < echoes_.size(); ++i) {
    const Echo& ec = echoes_[i];
    const long ri = static_cast<long>(ec.range / o_.range_cell);
    const long ai = static_cast<long>((ec.azimuth + kPi) / o_.azimuth_cell);
    cells.push_back({ri * n_az + ai, static_cast<int>(i)});
  }
  std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) {
    return a.key != b.key ? a.key < b.key : a.echo < b.echo;
  });
  // Sum the (faded) echoes per cell.
  std::vector<Power>& pw = powers_;
  pw.clear();
  for (size_t i = 0; i < cells.size();) {
    size_t j = i;
    Power p{cells[i].key, 0.0, 0.0, cells[i].echo};
    double best = -1.0;
    for (; j < cells.size() && cells[j].key == cells[i].key; ++j) {
      const Echo& ec = echoes_[static_cast<size_t>(cells[j].echo)];
      const double f = noise_free ? 1.0 : rng.exponential();  // Swerling-1 fading
      p.snr += ec.snr_lin * f;
      p.rcs += ec.rcs_lin * f;
      if (ec.snr_lin * f > best) {
        best = ec.snr_lin * f;
        p.strongest = cells[j].echo;
      }
    }
    i = j;
    pw.push_back(p);
  }
  // Threshold, and peak detection: a cell weaker than one of its eight
  // neighbours in range and azimuth is part of that neighbour's peak.
  const double thr = std::pow(10.0, 0.1 * o_.threshold_db);
  auto powerAt = [&](long key) {
    const auto it = std::lower_bound(pw.begin(), pw.end(), key, [](const Power& p, long k) { return p.key < k; });
    return (it != pw.end() && it->key == key) ? it->snr : 0.0;
  };
  for (const Power& p : pw) {
    if (p.snr < thr) continue;
    if (o_.peak_detection) {
      bool peak = true;
      for (long dr = -1; dr <= 1 && peak; ++dr)
        for (long da = -1; da <= 1 && peak; ++da)
          if ((dr || da) && powerAt(p.key + dr * n_az + da) > p.snr) peak = false;
      if (!peak) continue;
    }
    const Echo& ec = echoes_[static_cast<size_t>(p.strongest)];
    SimDetection d;
    d.range = ec.range;
    d.azimuth = ec.azimuth;
    d.range_rate = ec.range_rate;
    d.rcs = 10.0 * std::log10(p.rcs);
    d.snr_db = 10.0 * std::log10(p.snr);
    d.cls = ec.cls;
    d.object = ec.object;
    if (!noise_free) {
      const double az_sigma = o_.azimuth_sigma_boresight +
                              (o_.azimuth_sigma_edge - o_.azimuth_sigma_boresight) * std::fabs(d.azimuth) / o_.fov;
      d.range = std::max(o_.min_range, d.range + rng.normal(0.0, o_.range_sigma));
      d.azimuth = std::max(-o_.fov, std::min(o_.fov, d.azimuth + rng.normal(0.0, az_sigma)));
      d.range_rate += rng.normal(0.0, o_.range_rate_sigma);
      d.rcs += rng.normal(0.0, o_.rcs_sigma_db);
    }
    out.push_back(d);
  }
  if (!noise_free) clutterEchoes(s, rng, out);

  if (out.size() > o_.max_clusters) {  // the cluster list keeps the strongest
    std::stable_sort(out.begin(), out.end(), [](const SimDetection& a, const SimDetection& b) { return a.snr_db > b.snr_db; });
    out.resize(o_.max_clusters);
  }
  std::stable_sort(out.begin(), out.end(), [](const SimDetection& a, const SimDetection& b) { return a.range < b.range; });
}

}  // namespace sim
}  // namespace radar_slam
