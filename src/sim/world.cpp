#include "radar_slam/sim/world.h"

#include <cmath>

#include "radar_slam/sim/rng.h"

namespace radar_slam {
namespace sim {

const char* objectKindName(ObjectKind k) {
  switch (k) {
    case ObjectKind::kNone: return "none";
    case ObjectKind::kWall: return "wall";
    case ObjectKind::kCorrugatedWall: return "corrugated_wall";
    case ObjectKind::kDoor: return "door";
    case ObjectKind::kColumn: return "column";
    case ObjectKind::kCar: return "car";
    case ObjectKind::kReflector: return "reflector";
    case ObjectKind::kSnowBank: return "snow_bank";
    case ObjectKind::kPole: return "pole";
    case ObjectKind::kPedestrian: return "pedestrian";
  }
  return "none";
}

double trihedralRcsDbsm(double edge, double lambda) {
  const double sigma = 4.0 * kPi * std::pow(edge, 4) / (3.0 * lambda * lambda);
  return 10.0 * std::log10(sigma);
}

namespace {
double signedArea(const std::vector<Point2D>& p) {
  double a = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Point2D& u = p[i];
    const Point2D& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}
}  // namespace

void addObject(World& w, WorldObject o, uint64_t seed) {
  if (w.objects.empty()) {
    WorldObject none;
    none.name = "none";
    w.objects.push_back(none);
  }
  o.id = static_cast<int>(w.objects.size());
  Rng rng(seed, 1000 + static_cast<uint64_t>(o.id));
  const Material& m = w.material(o.material);

  if (o.kind == ObjectKind::kReflector) {
    Scatterer sc;
    sc.p = o.outline.at(0);
    sc.n = {std::cos(o.yaw), std::sin(o.yaw)};
    sc.type = ScattererType::kReflector;
    sc.object = o.id;
    sc.material = o.material;
    sc.rcs_dbsm = trihedralRcsDbsm(o.edge, kWavelength);
    sc.z = o.z;
    sc.pattern_half_width = o.pattern_half_width;
    w.scatterers.push_back(sc);
    w.objects.push_back(o);
    return;
  }

  const std::vector<Point2D>& p = o.outline;
  const size_t n_seg = o.closed ? p.size() : p.size() - 1;
  const bool ccw = o.closed && signedArea(p) > 0.0;
  const int first_seg = static_cast<int>(w.segments.size());
  const double spacing = o.spacing > 0.0 ? o.spacing : m.scatterer_spacing;
  for (size_t i = 0; i < n_seg; ++i) {
    Segment s;
    s.a = p[i];
    s.b = p[(i + 1) % p.size()];
    const double dx = s.b.x - s.a.x, dy = s.b.y - s.a.y;
    s.length = std::hypot(dx, dy);
    // Outward normal of a polygon edge; walls use the left normal and are two-sided.
    s.n = (o.closed && !ccw) ? Point2D{-dy / s.length, dx / s.length} : Point2D{dy / s.length, -dx / s.length};
    if (!o.closed) s.n = {-dy / s.length, dx / s.length};
    s.two_sided = !o.closed;
    s.object = o.id;
    s.material = o.material;
    const int seg_index = static_cast<int>(w.segments.size());
    w.segments.push_back(s);

    const int count = std::max(1, static_cast<int>(std::lround(s.length / spacing)));
    for (int k = 0; k < count; ++k) {
      const double f = (k + 0.5 + rng.uniform(-0.3, 0.3)) / count;
      Scatterer sc;
      sc.p = {s.a.x + f * dx, s.a.y + f * dy};
      sc.n = s.n;
      sc.type = ScattererType::kSurface;
      sc.two_sided = s.two_sided;
      sc.object = o.id;
      sc.material = o.material;
      sc.seg0 = seg_index;
      sc.rcs_dbsm = rng.normal(m.rcs_mean_dbsm, m.rcs_sigma_db);
      sc.z = o.z;
      sc.angle_exponent = m.angle_exponent;
      w.scatterers.push_back(sc);
    }
  }
  if (o.closed && std::isfinite(m.corner_rcs_dbsm)) {
    for (size_t i = 0; i < p.size(); ++i) {
      const int prev = first_seg + static_cast<int>((i + p.size() - 1) % p.size());
      const int next = first_seg + static_cast<int>(i);
      const Point2D& n0 = w.segments[static_cast<size_t>(prev)].n;
      const Point2D& n1 = w.segments[static_cast<size_t>(next)].n;
      Scatterer sc;
      sc.p = p[i];
      const double bx = n0.x + n1.x, by = n0.y + n1.y, bl = std::hypot(bx, by);
      sc.n = bl > 1e-9 ? Point2D{bx / bl, by / bl} : n1;
      sc.type = ScattererType::kCorner;
      sc.object = o.id;
      sc.material = o.material;
      sc.seg0 = prev;
      sc.seg1 = next;
      sc.rcs_dbsm = rng.normal(m.corner_rcs_dbsm, m.rcs_sigma_db);
      sc.z = o.z;
      sc.angle_exponent = 1.0;
      w.scatterers.push_back(sc);
    }
  }
  w.objects.push_back(std::move(o));
}

void addMover(World& w, WorldObject o, const std::vector<Point2D>& path, double speed, bool loop, double start_delay,
              uint64_t seed) {
  const size_t seg0 = w.segments.size(), sc0 = w.scatterers.size();
  o.moving = true;
  o.closed = true;
  o.mirrored = false;  // no mirror images of moving objects (see RadarModel)
  addObject(w, o, seed);
  Mover m;
  m.object = w.objects.back().id;
  m.path = path;
  m.speed = speed;
  m.loop = loop;
  m.start_delay = start_delay;
  m.segments.assign(w.segments.begin() + static_cast<long>(seg0), w.segments.end());
  m.scatterers.assign(w.scatterers.begin() + static_cast<long>(sc0), w.scatterers.end());
  for (Scatterer& sc : m.scatterers) {  // index into the mover's own segments
    if (sc.seg0 >= 0) sc.seg0 -= static_cast<int>(seg0);
    if (sc.seg1 >= 0) sc.seg1 -= static_cast<int>(seg0);
  }
  w.segments.resize(seg0);
  w.scatterers.resize(sc0);
  w.movers.push_back(std::move(m));
}

MoverState moverState(const Mover& m, double t) {
  // The legs travelled: out along the path (and back, or round the loop).
  std::vector<Point2D> pts = m.path;
  if (m.loop) pts.push_back(m.path.front());
  double length = 0.0;
  for (size_t i = 0; i + 1 < pts.size(); ++i) length += std::hypot(pts[i + 1].x - pts[i].x, pts[i + 1].y - pts[i].y);
  MoverState st;
  const Point2D d0{pts[1].x - pts[0].x, pts[1].y - pts[0].y};
  st.pose = {pts[0].x, pts[0].y, std::atan2(d0.y, d0.x)};
  st.velocity = {0.0, 0.0};
  if (t <= m.start_delay || !(length > 0.0)) return st;
  const double period = m.loop ? length : 2.0 * length;
  double s = std::fmod((t - m.start_delay) * m.speed, period);
  double dir = 1.0;
  if (s > length) {  // on the way back
    s = period - s;
    dir = -1.0;
  }
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const double dx = pts[i + 1].x - pts[i].x, dy = pts[i + 1].y - pts[i].y, l = std::hypot(dx, dy);
    if (s <= l || i + 2 == pts.size()) {
      const double f = l > 0.0 ? std::min(1.0, s / l) : 0.0;
      st.pose = {pts[i].x + f * dx, pts[i].y + f * dy, std::atan2(dir * dy, dir * dx)};
      st.velocity = {dir * m.speed * dx / l, dir * m.speed * dy / l};
      return st;
    }
    s -= l;
  }
  return st;
}

}  // namespace sim
}  // namespace radar_slam
