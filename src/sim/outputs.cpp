#include "radar_slam/sim/outputs.h"

#include "radar_slam/json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "radar_slam/tum.h"

namespace radar_slam {
namespace sim {

std::vector<GroundTruthSample> groundTruthAt(const Trajectory& traj, const std::vector<OdometrySample>& odometry,
                                             double start_time) {
  std::vector<GroundTruthSample> out;
  out.reserve(odometry.size());
  for (const OdometrySample& s : odometry) {
    const MotionState m = traj.at(s.t - start_time);
    GroundTruthSample g;
    g.t = s.t;
    g.pose = toGroundTruthFrame(traj, m.pose);
    g.speed = m.speed;
    g.yaw_rate = m.yaw_rate;
    out.push_back(g);
  }
  return out;
}

void writeTum(const Trajectory& traj, double start_time, double rate, std::ostream& out) {
  const int64_t t0_us = std::llround(start_time * 1e6);
  const double dur = traj.endTime();
  const int64_t n = static_cast<int64_t>(std::floor(dur * rate + 1e-9));
  for (int64_t i = 0; i <= n; ++i) {
    const int64_t us = std::llround(static_cast<double>(i) * 1e6 / rate);
    const Pose2D p = toGroundTruthFrame(traj, traj.at(static_cast<double>(us) * 1e-6).pose);
    writeTumLine(out, static_cast<double>(t0_us + us) * 1e-6, p);  // exact: the line has microsecond digits
  }
}

namespace {
struct Grid {
  int w = 0, h = 0;
  double x0 = 0, y0 = 0, res = 0.05;
  std::vector<uint8_t> cells;
  void mark(double x, double y) {
    const int i = static_cast<int>(std::floor((x - x0) / res)), j = static_cast<int>(std::floor((y - y0) / res));
    if (i >= 0 && i < w && j >= 0 && j < h) cells[static_cast<size_t>(j) * w + i] = 0;
  }
};

bool inside(const std::vector<Point2D>& poly, double x, double y) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if (((poly[i].y > y) != (poly[j].y > y)) &&
        x < (poly[j].x - poly[i].x) * (y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x)
      in = !in;
  }
  return in;
}
}  // namespace

std::string writeFloorplan(const World& w, const Trajectory& traj, const FloorplanOptions& o, std::ostream& pgm,
                           const std::string& image_name) {
  // Every outline in the ground-truth frame.
  std::vector<std::vector<Point2D>> outlines;
  double xmin = 1e18, ymin = 1e18, xmax = -1e18, ymax = -1e18;
  const Pose2D inv = inverse(traj.startPose());
  for (const WorldObject& obj : w.objects) {
    std::vector<Point2D> q;
    if (obj.moving) {  // its outline is in its own frame, and it is no part of the floor plan
      outlines.push_back(q);
      continue;
    }
    for (const Point2D& p : obj.outline) {
      const Point2D g = transform(inv, p.x, p.y);
      q.push_back(g);
      xmin = std::min(xmin, g.x);
      ymin = std::min(ymin, g.y);
      xmax = std::max(xmax, g.x);
      ymax = std::max(ymax, g.y);
    }
    outlines.push_back(q);
  }
  Grid g;
  g.res = o.resolution;
  g.x0 = std::floor((xmin - o.margin) / g.res) * g.res;
  g.y0 = std::floor((ymin - o.margin) / g.res) * g.res;
  g.w = static_cast<int>(std::ceil((xmax + o.margin - g.x0) / g.res));
  g.h = static_cast<int>(std::ceil((ymax + o.margin - g.y0) / g.res));
  g.cells.assign(static_cast<size_t>(g.w) * g.h, 254);
  for (size_t k = 0; k < w.objects.size(); ++k) {
    const WorldObject& obj = w.objects[k];
    const std::vector<Point2D>& q = outlines[k];
    if (q.empty() || obj.moving) continue;  // moving objects are not part of the floor plan
    if (obj.kind == ObjectKind::kReflector) {  // a 0.2 m square
      for (double dx = -0.1; dx <= 0.1; dx += g.res * 0.5)
        for (double dy = -0.1; dy <= 0.1; dy += g.res * 0.5) g.mark(q[0].x + dx, q[0].y + dy);
      continue;
    }
    if (obj.closed) {  // filled polygon
      double bx0 = 1e18, by0 = 1e18, bx1 = -1e18, by1 = -1e18;
      for (const Point2D& p : q) {
        bx0 = std::min(bx0, p.x);
        by0 = std::min(by0, p.y);
        bx1 = std::max(bx1, p.x);
        by1 = std::max(by1, p.y);
      }
      for (double y = std::floor(by0 / g.res) * g.res + 0.5 * g.res; y <= by1; y += g.res)
        for (double x = std::floor(bx0 / g.res) * g.res + 0.5 * g.res; x <= bx1; x += g.res)
          if (inside(q, x, y)) g.mark(x, y);
    }
    // Outlines (walls with their thickness).
    const size_t n = obj.closed ? q.size() : q.size() - 1;
    const double half = obj.closed ? 0.0 : 0.5 * obj.thickness;
    for (size_t i = 0; i < n; ++i) {
      const Point2D& a = q[i];
      const Point2D& b = q[(i + 1) % q.size()];
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      const double nx = -(b.y - a.y) / len, ny = (b.x - a.x) / len;
      const int steps = static_cast<int>(std::ceil(len / (0.5 * g.res)));
      for (int s = 0; s <= steps; ++s) {
        const double f = static_cast<double>(s) / steps;
        const double x = a.x + f * (b.x - a.x), y = a.y + f * (b.y - a.y);
        for (double d = -half; d <= half + 1e-9; d += 0.5 * g.res) g.mark(x + d * nx, y + d * ny);
      }
    }
  }
  // PGM rows run top (max y) to bottom, as map_server reads them.
  pgm << "P5\n" << g.w << " " << g.h << "\n255\n";
  for (int j = g.h - 1; j >= 0; --j) pgm.write(reinterpret_cast<const char*>(&g.cells[static_cast<size_t>(j) * g.w]), g.w);
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "# Ground-truth floor plan of %s in the odom frame (origin: base_link at the start pose).\n"
                "image: %s\nresolution: %.3f\norigin: [%.3f, %.3f, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
                "free_thresh: 0.196\n",
                w.scenario.c_str(), image_name.c_str(), g.res, g.x0, g.y0);
  return buf;
}


void writeSummaryJson(const SimSetup& s, const VehicleConfig& v, const SimulatorOptions& o, const SimulationSummary& sum,
                      std::ostream& out) {
  char b[256];
  out << "{\n  \"scenario\": " << jsonString(s.scenario.name) << ",\n";
  out << "  \"description\": " << jsonString(s.scenario.description) << ",\n";
  out << "  \"world\": " << jsonString(s.world.source.substr(s.world.source.find_last_of('/') + 1)) << ",\n";
  std::snprintf(b, sizeof(b), "  \"seed\": %llu,\n  \"laps\": %d,\n  \"cruise_speed\": %.3f,\n",
                static_cast<unsigned long long>(o.seed), o.laps, o.speed > 0 ? o.speed : s.world.route.speed.cruise);
  out << b;
  std::snprintf(b, sizeof(b), "  \"start_time\": %.6f,\n  \"end_time\": %.6f,\n  \"duration\": %.3f,\n", sum.start,
                sum.end, sum.end - sum.start);
  out << b;
  std::snprintf(b, sizeof(b), "  \"distance\": %.3f,\n  \"lap_length\": %.3f,\n  \"max_speed\": %.3f,\n  \"max_yaw_rate\": %.4f,\n",
                sum.distance, sum.lap_length, sum.max_speed, sum.max_yaw_rate);
  out << b;
  out << "  \"lap_times\": [";
  for (size_t i = 0; i < sum.lap_times.size(); ++i) {
    std::snprintf(b, sizeof(b), "%s%.3f", i ? ", " : "", sum.lap_times[i]);
    out << b;
  }
  out << "],\n";
  out << "  \"detections\": " << sum.detections << ",\n  \"by_class\": {";
  // "moving" only in a world with moving objects (static runs keep their files byte for byte).
  const int classes = s.world.movers.empty() ? static_cast<int>(DetectionClass::kMoving) : kDetectionClasses;
  for (int c = 0; c < classes; ++c)
    out << (c ? ", " : "") << "\"" << className(static_cast<DetectionClass>(c)) << "\": " << sum.by_class[c];
  out << "},\n  \"by_unit\": {";
  for (size_t u = 0; u < v.units.size(); ++u) out << (u ? ", " : "") << jsonString(v.units[u].name) << ": " << sum.unit_detections[u];
  out << "},\n";
  std::snprintf(b, sizeof(b), "  \"unit_cycles\": %llu,\n  \"mean_per_unit_cycle\": %.3f,\n  \"max_per_unit_cycle\": %u,\n",
                static_cast<unsigned long long>(sum.unit_cycles),
                sum.unit_cycles ? static_cast<double>(sum.detections) / sum.unit_cycles : 0.0, sum.max_per_cycle);
  out << b;
  out << "  \"unencodable_dropped\": " << sum.unencodable << ",\n  \"can_frames\": " << sum.frames << ",\n";
  const OdometryModelOptions& q = s.odometry;
  std::snprintf(b, sizeof(b),
                "  \"odometry_model\": {\"speed_scale_error\": %.4f, \"speed_noise_sigma\": %.4f, \"gyro_scale_error\": %.4f, "
                "\"gyro_bias\": %.6f, \"gyro_bias_final\": %.6f, \"gyro_bias_walk\": %.6f, \"gyro_noise_sigma\": %.5f},\n",
                q.speed_scale_error, q.speed_noise_sigma, q.gyro_scale_error, q.gyro_bias, sum.final_gyro_bias,
                q.gyro_bias_walk, q.gyro_noise_sigma);
  out << b;
  out << "  \"objects\": [\n";
  for (size_t i = 0; i < s.world.objects.size(); ++i) {
    const WorldObject& ob = s.world.objects[i];
    out << "    {\"id\": " << ob.id << ", \"name\": " << jsonString(ob.name) << ", \"kind\": \"" << objectKindName(ob.kind)
        << "\", \"material\": " << jsonString(ob.material >= 0 ? s.world.material(ob.material).name : std::string())
        << (ob.moving ? ", \"moving\": true" : "") << "}" << (i + 1 < s.world.objects.size() ? "," : "") << "\n";
  }
  out << "  ]\n}\n";
}

}  // namespace sim
}  // namespace radar_slam
