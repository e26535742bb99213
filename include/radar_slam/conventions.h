// Units and frame conventions, written once (see README "Conventions").
//
//  * Time: double seconds since the Unix epoch in the core ("Time");
//    CAN receive records carry integer microseconds (can::Received).
//  * Lengths in metres, angles in radians inside the code, degrees only in
//    configuration files and at their parsing; RCS in dBsm; velocities in m/s;
//    yaw rates in rad/s.
//  * Frames follow REP-103 / REP-105: map -> odom -> base_link -> radar_*;
//    x forward, y left, z up, angles counter-clockwise.
//  * base_link is the thesis's VCS origin (front bumper). Table 4.1 gives VCS
//    in NED (x forward, y right, z down) and is converted by nedToFlu().
//  * Doppler range rate is positive when the target recedes.
#pragma once

#include <cmath>

namespace radar_slam {

using Time = double;  // seconds since the Unix epoch

constexpr double kPi = 3.14159265358979323846;
inline constexpr double deg2rad(double d) { return d * kPi / 180.0; }
inline constexpr double rad2deg(double r) { return r * 180.0 / kPi; }

// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

// The same for an angle already within (-3 pi, 3 pi): two compares, no fmod.
inline double wrapAngleNear(double a) {
  if (a > kPi) a -= 2.0 * kPi;
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// A mounting position in the thesis's VCS (NED axes, degrees), verbatim from Table 4.1.
struct VcsNedMount {
  double x = 0, y = 0, z = 0;                    // m
  double pitch_deg = 0, roll_deg = 0, yaw_deg = 0;
};

// The same mounting in base_link (REP-103 FLU axes, radians).
struct Mount {
  double x = 0, y = 0, z = 0;  // m
  double yaw = 0;              // boresight, rad, counter-clockwise from x
};

// x_flu = x, y_flu = -y, z_flu = -z, yaw_flu = -yaw_ned (wrapped to (-pi, pi]).
// The table's "pitch 180 deg" is the z-up sensor frame against the z-down VCS,
// not a literal pitch (that would point FL to the rear right), so it adds no
// rotation beyond the axis flip.
inline Mount nedToFlu(const VcsNedMount& n) {
  Mount m;
  m.x = n.x;
  m.y = -n.y;
  m.z = -n.z;
  m.yaw = wrapAngle(-deg2rad(n.yaw_deg));
  return m;
}

}  // namespace radar_slam
