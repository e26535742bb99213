// Worlds built in code for the analytic simulator tests.
#pragma once

#include "radar_slam/sim/radar_model.h"
#include "radar_slam/sim/world.h"

namespace radar_slam {
namespace sim {
namespace testutil {

enum Mat { kMetal = 0, kConcrete = 1, kCar = 2, kReflectorMat = 3 };

inline World emptyWorld() {
  World w;
  Material metal;
  metal.name = "sheet_metal";
  metal.rcs_mean_dbsm = -20;
  metal.rcs_sigma_db = 0;
  metal.angle_exponent = 4;
  metal.scatterer_spacing = 0.4;
  metal.specular_rcs_dbsm = 30;
  metal.reflection_loss_db = 0.5;
  Material concrete = metal;
  concrete.name = "concrete";
  concrete.rcs_mean_dbsm = -20;
  concrete.specular_rcs_dbsm = 20;
  concrete.reflection_loss_db = 8.0;
  Material car;
  car.name = "car";
  car.rcs_mean_dbsm = 8;
  car.rcs_sigma_db = 0;
  car.angle_exponent = 0.5;
  car.scatterer_spacing = 0.5;
  car.corner_rcs_dbsm = 12;
  car.reflection_loss_db = 6;
  Material refl = car;
  refl.name = "reflector_metal";
  refl.corner_rcs_dbsm = Material::kNone;
  refl.reflection_loss_db = 10;
  w.materials = {metal, concrete, car, refl};
  return w;
}

inline int addWall(World& w, const std::string& name, Point2D a, Point2D b, int mat, ObjectKind kind = ObjectKind::kWall) {
  WorldObject o;
  o.name = name;
  o.kind = kind;
  o.material = mat;
  o.outline = {a, b};
  addObject(w, o, 1);
  return w.objects.back().id;
}

inline int addBox(World& w, const std::string& name, ObjectKind kind, int mat, Point2D c, double sx, double sy) {
  WorldObject o;
  o.name = name;
  o.kind = kind;
  o.material = mat;
  o.closed = true;
  o.mirrored = true;
  o.outline = {{c.x - sx / 2, c.y - sy / 2}, {c.x + sx / 2, c.y - sy / 2}, {c.x + sx / 2, c.y + sy / 2}, {c.x - sx / 2, c.y + sy / 2}};
  addObject(w, o, 1);
  return w.objects.back().id;
}

inline int addReflector(World& w, const std::string& name, Point2D p, double yaw, double edge = 0.1) {
  WorldObject o;
  o.name = name;
  o.kind = ObjectKind::kReflector;
  o.material = kReflectorMat;
  o.mirrored = true;
  o.outline = {p};
  o.yaw = yaw;
  o.edge = edge;
  o.z = 0.64;
  o.pattern_half_width = deg2rad(20);
  addObject(w, o, 1);
  return w.objects.back().id;
}

// A sensor at `p` with boresight `yaw`, moving with world velocity `v`.
inline SensorState sensorAt(Point2D p, double yaw, Point2D v) {
  SensorState s;
  s.pose = {p.x, p.y, yaw};
  s.velocity = v;
  return s;
}

// The detection's apparent position in the world frame.
inline Point2D worldPoint(const SensorState& s, const SimDetection& d) {
  return {s.pose.x + d.range * std::cos(s.pose.yaw + d.azimuth), s.pose.y + d.range * std::sin(s.pose.yaw + d.azimuth)};
}

}  // namespace testutil
}  // namespace sim
}  // namespace radar_slam
