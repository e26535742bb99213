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

}  // namespace sim
}  // namespace radar_slam
