// Synthetic radar streams for the DDAF benchmark and the instruction-count
// driver: 20 Hz clouds of 95 detections (4 units, 12.5 ms apart) and 50 Hz
// odometry, while driving and turning.
//   random: detections uniform over 360 deg and 0.5-14 m: the worst case for
//           caches and branches (every cell of the grid is as likely).
//   room:   80 % on the walls of a 20 x 12 m room around the vehicle (5 cm
//           noise), 20 % random clutter: the structure of a real scene.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "radar_slam/geometry.h"
#include "radar_slam/cloud.h"

namespace radar_slam {
namespace bench {

struct Stream {
  PoseHistory odom{1e9};
  std::vector<Cloud> clouds;

  explicit Stream(const std::string& scene = "random") {
    const bool room = scene == "room";
    // random: a 8.3 m circle; room: a 3 m circle about the room's centre.
    const double v = room ? 1.5 : 2.5, w = room ? 0.5 : 0.3;
    auto pose = [&](double t) { return Pose2D{v / w * std::sin(w * t), v / w * (1.0 - std::cos(w * t)), w * t}; };
    for (int k = 0; k <= 40 * 50; ++k) odom.add(0.02 * k, pose(0.02 * k));
    const double cx = 0.0, cy = v / w, half_x = 10.0, half_y = 6.0;  // room walls about the circle's centre
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ang(-kPi, kPi), rng_r(0.5, 14.0), rcs(-15, 15), u01(0.0, 1.0);
    std::normal_distribution<double> noise(0.0, 0.05);
    for (int k = 0; k < 600; ++k) {
      Cloud c;
      c.stamp = 1.0 + 0.05 * k;
      for (int u = 0; u < 4; ++u) {
        const double t = 0.0125 * u;
        const Pose2D p = pose(c.stamp + t);
        for (int i = 0; i < 24 - (u == 3); ++i) {
          RadarPoint q;
          if (room && u01(rng) < 0.8) {
            // A point on a random wall (perimeter-weighted), seen from the pose at its time.
            const double s = u01(rng) * 2.0 * (2.0 * half_x + 2.0 * half_y);
            double wx, wy;
            if (s < 4.0 * half_x) {
              wx = cx - half_x + std::fmod(s, 2.0 * half_x);
              wy = cy + (s < 2.0 * half_x ? -half_y : half_y);
            } else {
              wx = cx + (s < 4.0 * half_x + 2.0 * half_y ? -half_x : half_x);
              wy = cy - half_y + std::fmod(s - 4.0 * half_x, 2.0 * half_y);
            }
            wx += noise(rng);
            wy += noise(rng);
            const Point2D b = transform(inverse(p), wx, wy);
            q.x = static_cast<float>(b.x);
            q.y = static_cast<float>(b.y);
          } else {
            const double a = ang(rng), r = rng_r(rng);
            q.x = static_cast<float>(r * std::cos(a));
            q.y = static_cast<float>(r * std::sin(a));
          }
          q.rcs = static_cast<float>(rcs(rng));
          q.t = static_cast<float>(t);
          q.unit = static_cast<uint8_t>(u);
          c.points.push_back(q);
        }
      }
      clouds.push_back(c);
    }
  }
};

}  // namespace bench
}  // namespace radar_slam
