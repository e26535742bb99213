// The simulated world, built from data files (config/worlds/*.yaml): the
// materials, the objects (walls, corrugated sheet-metal wall, metal door,
// columns, parked cars, corner reflectors, snow banks, poles) as 2D segments
// in the world frame, the fixed scattering centres sampled along their
// surfaces, the clutter models and the route. See config/worlds/README.md.
//
// Units per conventions.h: metres, radians (degrees only in the files), dBsm.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "radar_slam/geometry.h"

namespace radar_slam {
namespace sim {

// Backscatter and reflection of one material (config/worlds/materials.yaml).
struct Material {
  std::string name;
  double rcs_mean_dbsm = 0;       // diffuse scattering centre, normal incidence
  double rcs_sigma_db = 0;        // spread of the centres' mean RCS (log-normal)
  double angle_exponent = 1;      // RCS(theta) = mean + 10 n log10(cos theta)
  double scatterer_spacing = 0.5; // m between scattering centres along a surface
  double corner_rcs_dbsm = kNone; // a polygon corner (car corner, column edge); kNone: none
  double specular_rcs_dbsm = kNone;  // glint of a flat surface at normal incidence; kNone: none
  double reflection_loss_db = 10;    // per bounce, for multipath and mirror images
  static constexpr double kNone = -std::numeric_limits<double>::infinity();
};

enum class ObjectKind { kNone, kWall, kCorrugatedWall, kDoor, kColumn, kCar, kReflector, kSnowBank, kPole, kPedestrian };
const char* objectKindName(ObjectKind k);

struct WorldObject {
  int id = 0;  // index into World::objects; 0 is "none" (clutter)
  std::string name;
  ObjectKind kind = ObjectKind::kNone;
  int material = -1;
  double z = 0.64;          // m, height of its scattering centre above the floor
  bool mirrored = false;    // seen as mirror images behind metal surfaces
  std::vector<Point2D> outline;  // the polyline (closed for polygons)
  bool closed = false;
  double thickness = 0.1;   // m, drawn in the floor plan (walls)
  double spacing = 0;       // m between scattering centres; 0: the material's
  // Corner reflectors: the outline is one point.
  double yaw = 0;           // rad, boresight of the reflector
  double edge = 0;          // m, trihedral edge length
  double pattern_half_width = 0;  // rad, 3 dB half width of its RCS pattern
  // Moving objects (World::movers): the outline is in the object's own frame
  // (x forward), the floor plan leaves them out.
  bool moving = false;
};

struct Segment {
  Point2D a, b;
  Point2D n;              // unit normal (outward for polygons; for walls either side)
  double length = 0;
  bool two_sided = false; // walls are seen from either side
  int object = 0;
  int material = -1;
};

enum class ScattererType : uint8_t { kSurface, kCorner, kReflector };

// A fixed scattering centre with its mean RCS at normal incidence.
struct Scatterer {
  Point2D p;
  Point2D n;              // surface normal (corners: the bisector); reflectors: boresight
  ScattererType type = ScattererType::kSurface;
  bool two_sided = false;
  int object = 0;
  int material = -1;
  int seg0 = -1, seg1 = -1;  // segments it lies on (ignored by the occlusion test)
  double rcs_dbsm = 0;
  double z = 0.64;
  double pattern_half_width = 0;  // rad, reflectors: 3 dB half width of the RCS pattern
  double angle_exponent = 1;
};

// False alarms per unit cycle, not tied to any object (class "clutter").
struct ClutterModel {
  std::string name;              // "clutter", "snow"
  double rate_per_cycle = 0;     // mean count per unit cycle (Poisson)
  double min_range = 0.5, max_range = 40;  // m
  double mean_range = 0;         // m; > 0: ranges exponential with this mean, else uniform
  double rcs_mean_dbsm = -10, rcs_sigma_db = 4;
  double range_rate_sigma = 0.3; // m/s around the static-world Doppler
};

// One piece of the route: a straight, or a turn with clothoid transitions.
struct RoutePiece {
  double straight = 0;        // m (0 for a turn)
  double turn = 0;            // rad, positive left
  double radius = 0;          // m
  double transition = 0;      // m of clothoid on each side of the arc
};

struct SpeedLimits {
  double cruise = 2.5;          // m/s (the default of --speed)
  double max_lateral_accel = 2.0;  // m/s^2
  double max_accel = 1.0, max_decel = 1.5;  // m/s^2
  double standstill_before = 1.0, standstill_after = 1.0;  // s
};

struct RouteSpec {
  Pose2D start;
  std::vector<RoutePiece> pieces;
  double clearance = 0.8;  // m from every occluding segment
  SpeedLimits speed;
};

// A moving object (a car, a pedestrian): a rigid outline driven along a
// polyline at constant speed, heading along its direction of travel; at the
// end it turns round and goes back (`loop`: from the last point straight to
// the first). It starts at path[0] at `start_delay` (s after the run starts)
// and stands there before. Its segments and scattering centres are in its
// own frame (x forward, origin its centre); RadarModel::moveTo places them.
struct Mover {
  int object = 0;                 // id in World::objects (kind car or pedestrian, moving)
  std::vector<Point2D> path;      // world frame, at least two points
  double speed = 1.0;             // m/s, > 0
  bool loop = false;
  double start_delay = 0;         // s
  std::vector<Segment> segments;  // body frame; Scatterer::seg0/seg1 index into these
  std::vector<Scatterer> scatterers;
};

// Where a mover is at time t (s after the run starts): its pose (yaw along
// the direction of travel) and its velocity in the world frame.
struct MoverState {
  Pose2D pose;
  Point2D velocity;
};
MoverState moverState(const Mover& m, double t);

struct World {
  std::string scenario;     // e.g. garage_cars1_reflectors_low
  std::string source;       // the world file
  std::string description;
  std::vector<Material> materials;
  std::vector<WorldObject> objects;  // objects[0] is "none"
  std::vector<Segment> segments;     // every occluding surface
  std::vector<Scatterer> scatterers;
  std::vector<ClutterModel> clutter;
  RouteSpec route;
  std::vector<Mover> movers;         // moving objects (none in a static world)

  const Material& material(int i) const { return materials[static_cast<size_t>(i)]; }
  const WorldObject& object(int i) const { return objects[static_cast<size_t>(i)]; }
};

// Adds an object's segments and scattering centres (used by the loader and by
// tests that build worlds in code). `seed` fixes the jitter of the centres.
void addObject(World& w, WorldObject o, uint64_t seed);

// Adds a moving object: `o.outline` in its own frame (closed polygon), its
// centres jittered by `seed` as addObject's; the object joins World::objects
// (moving, so the floor plan leaves it out) but not World::segments or
// World::scatterers.
void addMover(World& w, WorldObject o, const std::vector<Point2D>& path, double speed, bool loop, double start_delay,
              uint64_t seed);

// RCS of a trihedral corner reflector of edge `a` (m) at wavelength `lambda`:
// 4 pi a^4 / (3 lambda^2), in dBsm.
double trihedralRcsDbsm(double edge, double lambda);

constexpr double kWavelength = 3.9e-3;  // m, 77 GHz

}  // namespace sim
}  // namespace radar_slam
