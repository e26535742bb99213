#include "radar_slam/ros/conversions.h"

#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/LinearMath/Quaternion.h>

#include <cmath>
#include <cstring>

namespace radar_slam {
namespace ros_conv {

namespace {

void addField(sensor_msgs::PointCloud2& m, const std::string& name, uint32_t offset, uint8_t type) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  m.fields.push_back(f);
}

const sensor_msgs::PointField* findField(const sensor_msgs::PointCloud2& m, const std::string& name) {
  for (const auto& f : m.fields)
    if (f.name == name) return &f;
  return nullptr;
}

template <typename T>
inline T readAt(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace

sensor_msgs::PointCloud2 toPointCloud2(const Cloud& c, const std::string& frame_id) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = toRos(c.stamp);
  m.header.frame_id = frame_id;
  addField(m, "x", 0, sensor_msgs::PointField::FLOAT32);
  addField(m, "y", 4, sensor_msgs::PointField::FLOAT32);
  addField(m, "z", 8, sensor_msgs::PointField::FLOAT32);
  addField(m, "rcs", 12, sensor_msgs::PointField::FLOAT32);
  addField(m, "range_rate", 16, sensor_msgs::PointField::FLOAT32);
  addField(m, "t", 20, sensor_msgs::PointField::FLOAT32);
  addField(m, "unit", 24, sensor_msgs::PointField::UINT8);
  m.point_step = 25;
  m.height = 1;
  m.width = static_cast<uint32_t>(c.points.size());
  m.row_step = m.point_step * m.width;
  m.is_bigendian = false;
  m.is_dense = true;
  m.data.resize(m.row_step);
  uint8_t* p = m.data.data();
  for (const auto& q : c.points) {
    const float v[6] = {q.x, q.y, q.z, q.rcs, q.range_rate, q.t};
    std::memcpy(p, v, sizeof(v));
    p[24] = q.unit;
    p += m.point_step;
  }
  return m;
}

bool fromPointCloud2(const sensor_msgs::PointCloud2& m, Cloud& out, CloudReadStats& st, std::string* error,
                     double max_t) {
  out = Cloud();
  out.stamp = fromRos(m.header.stamp);
  st = CloudReadStats();
  auto refuse = [&](const char* reason, const std::string& what) {
    st.reject_reason = reason;
    if (error) *error = what;
    return false;
  };
  const auto* fx = findField(m, "x");
  const auto* fy = findField(m, "y");
  if (!fx || fx->datatype != sensor_msgs::PointField::FLOAT32) return refuse("missing_field", "field 'x' missing or not FLOAT32");
  if (!fy || fy->datatype != sensor_msgs::PointField::FLOAT32) return refuse("missing_field", "field 'y' missing or not FLOAT32");
  if (m.is_bigendian) return refuse("big_endian", "big-endian clouds are not supported");
  auto f32 = [&](const char* name) {
    const auto* f = findField(m, name);
    return (f && f->datatype == sensor_msgs::PointField::FLOAT32) ? f : nullptr;
  };
  const auto* fz = f32("z");
  const auto* frcs = f32("rcs");
  const auto* frr = f32("range_rate");
  const auto* ft = f32("t");
  const auto* fu = findField(m, "unit");
  if (fu && fu->datatype != sensor_msgs::PointField::UINT8) fu = nullptr;
  st.has_t = ft != nullptr;
  st.has_rcs = frcs != nullptr;
  st.has_unit = fu != nullptr;
  // The layout against the data, in 64 bits (the message's fields are 32):
  // every field read inside a point, every point inside its row, every row
  // inside the data. A 't' at offset 100000 once read far past the buffer.
  const uint64_t width = m.width, height = m.height, step = m.point_step, row = m.row_step;
  const sensor_msgs::PointField* used[] = {fx, fy, fz, frcs, frr, ft, fu};
  for (const auto* f : used) {
    if (!f) continue;
    const uint64_t size = f->datatype == sensor_msgs::PointField::UINT8 ? 1 : 4;
    if (f->count < 1) return refuse("bad_layout", "field '" + f->name + "' has count 0");
    if (uint64_t(f->offset) + size > step)
      return refuse("bad_layout", "field '" + f->name + "' at offset " + std::to_string(f->offset) +
                                      " does not fit in point_step " + std::to_string(step));
  }
  const uint64_t n64 = width * height;
  if (n64 > 0) {
    if (row < width * step)
      return refuse("bad_layout", "row_step " + std::to_string(row) + " is shorter than width * point_step (" +
                                      std::to_string(width * step) + ")");
    const uint64_t need = (height - 1) * row + width * step;
    if (m.data.size() < need)
      return refuse("bad_layout", "data has " + std::to_string(m.data.size()) + " bytes, the layout needs " +
                                      std::to_string(need));
  }
  const size_t n = static_cast<size_t>(n64);
  out.points.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t row = i / m.width, col = i % m.width;
    const uint8_t* p = m.data.data() + row * m.row_step + col * m.point_step;
    RadarPoint q;
    q.x = readAt<float>(p + fx->offset);
    q.y = readAt<float>(p + fy->offset);
    q.z = fz ? readAt<float>(p + fz->offset) : 0.0f;
    q.rcs = frcs ? readAt<float>(p + frcs->offset) : 0.0f;
    q.range_rate = frr ? readAt<float>(p + frr->offset) : 0.0f;
    q.t = ft ? readAt<float>(p + ft->offset) : 0.0f;
    q.unit = fu ? p[fu->offset] : 0;
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.t) ||
        !std::isfinite(q.rcs) || !std::isfinite(q.range_rate)) {
      ++st.non_finite;
      continue;
    }
    if (!(q.t >= 0.0f && q.t <= max_t)) {  // radar/points' t: >= 0, within one aggregation window (README, can_aggregator's topics)
      ++st.t_out_of_range;
      continue;
    }
    out.points.push_back(q);
  }
  return true;
}

sensor_msgs::PointCloud2 beamPointsToPointCloud2(const std::vector<BeamPoint>& pts, Time stamp,
                                                 const std::string& frame_id) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = toRos(stamp);
  m.header.frame_id = frame_id;
  addField(m, "x", 0, sensor_msgs::PointField::FLOAT32);
  addField(m, "y", 4, sensor_msgs::PointField::FLOAT32);
  addField(m, "z", 8, sensor_msgs::PointField::FLOAT32);
  addField(m, "rcs", 12, sensor_msgs::PointField::FLOAT32);
  addField(m, "t", 16, sensor_msgs::PointField::FLOAT32);
  m.point_step = 20;
  m.height = 1;
  m.width = static_cast<uint32_t>(pts.size());
  m.row_step = m.point_step * m.width;
  m.is_dense = true;
  m.data.resize(m.row_step);
  if (!pts.empty()) std::memcpy(m.data.data(), pts.data(), m.data.size());
  static_assert(sizeof(BeamPoint) == 20, "BeamPoint must be packed as the cloud layout");
  return m;
}

radar_slam::RadarDetectionArray toDetectionArray(const UnitCycle& c, const UnitConfig& unit) {
  radar_slam::RadarDetectionArray a;
  a.header.stamp = toRos(c.meas_time);
  a.header.frame_id = unit.frame_id;
  a.unit = static_cast<uint8_t>(c.unit);
  a.meas_counter = static_cast<uint16_t>(c.counter);
  a.announced = static_cast<uint16_t>(c.announced);
  a.short_cycle = c.short_cycle;
  a.detections.reserve(c.detections.size());
  for (const auto& d : c.detections) {
    radar_slam::RadarDetection m;
    m.unit = static_cast<uint8_t>(c.unit);
    m.id = static_cast<uint16_t>(d.fields.id);
    m.stamp = a.header.stamp;
    m.x = static_cast<float>(d.fields.x);
    m.y = static_cast<float>(d.fields.y);
    m.range = static_cast<float>(d.fields.range);
    m.azimuth = static_cast<float>(d.fields.azimuth);
    m.range_rate = static_cast<float>(d.fields.range_rate);
    m.vx = static_cast<float>(d.fields.vx);
    m.vy = static_cast<float>(d.fields.vy);
    m.rcs = static_cast<float>(d.fields.rcs);
    m.dyn_prop = static_cast<int8_t>(d.fields.dyn_prop);
    m.has_quality = d.has_quality;
    const auto& q = d.quality;
    m.dist_long_rms = static_cast<int8_t>(d.has_quality ? q.dist_long_rms : -1);
    m.dist_lat_rms = static_cast<int8_t>(d.has_quality ? q.dist_lat_rms : -1);
    m.vrel_long_rms = static_cast<int8_t>(d.has_quality ? q.vrel_long_rms : -1);
    m.vrel_lat_rms = static_cast<int8_t>(d.has_quality ? q.vrel_lat_rms : -1);
    m.pdh0 = static_cast<int8_t>(d.has_quality ? q.pdh0 : -1);
    m.ambig_state = static_cast<int8_t>(d.has_quality ? q.ambig_state : -1);
    m.invalid_state = static_cast<int8_t>(d.has_quality ? q.invalid_state : -1);
    a.detections.push_back(m);
  }
  return a;
}

geometry_msgs::TwistWithCovarianceStamped toTwist(const VehicleTwist& t, const std::string& frame_id,
                                                  double speed_sigma, double yaw_rate_sigma) {
  geometry_msgs::TwistWithCovarianceStamped m;
  m.header.stamp = toRos(t.stamp);
  m.header.frame_id = frame_id;
  m.twist.twist.linear.x = t.speed;
  m.twist.twist.angular.z = t.yaw_rate;
  // Unmeasured axes get a large variance; measured ones their sensor sigma.
  for (int i = 0; i < 6; ++i) m.twist.covariance[i * 7] = 1e6;
  m.twist.covariance[0] = speed_sigma * speed_sigma;
  m.twist.covariance[35] = yaw_rate_sigma * yaw_rate_sigma;
  return m;
}

nav_msgs::Odometry toOdometry(const EkfState& s, const std::string& odom_frame, const std::string& base_frame) {
  nav_msgs::Odometry o;
  o.header.stamp = toRos(s.stamp);
  o.header.frame_id = odom_frame;
  o.child_frame_id = base_frame;
  o.pose.pose.position.x = s.x(0);
  o.pose.pose.position.y = s.x(1);
  o.pose.pose.orientation = toQuaternion(s.x(2));
  o.twist.twist.linear.x = s.x(3);
  o.twist.twist.angular.z = s.x(4);
  // 6x6 row-major (x y z roll pitch yaw); planar: z/roll/pitch fixed.
  const int idx[3] = {0, 1, 5};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) o.pose.covariance[idx[i] * 6 + idx[j]] = s.P(i, j);
  o.pose.covariance[2 * 6 + 2] = o.pose.covariance[3 * 6 + 3] = o.pose.covariance[4 * 6 + 4] = 1e-9;
  o.twist.covariance[0] = s.P(3, 3);
  o.twist.covariance[5] = o.twist.covariance[30] = s.P(3, 4);
  o.twist.covariance[35] = s.P(4, 4);
  o.twist.covariance[7] = o.twist.covariance[14] = o.twist.covariance[21] = o.twist.covariance[28] = 1e-9;
  return o;
}

geometry_msgs::TransformStamped toTransform(const Pose2D& p, Time t, const std::string& parent,
                                            const std::string& child, double z) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = toRos(t);
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform.translation.x = p.x;
  m.transform.translation.y = p.y;
  m.transform.translation.z = z;
  m.transform.rotation = toQuaternion(p.yaw);
  return m;
}

geometry_msgs::Quaternion toQuaternion(double yaw) {
  tf2::Quaternion q;
  q.setRPY(0, 0, yaw);
  geometry_msgs::Quaternion m;
  m.x = q.x();
  m.y = q.y();
  m.z = q.z();
  m.w = q.w();
  return m;
}

nav_msgs::OccupancyGrid toOccupancyGrid(const slam::GridMap& g, const std::string& frame_id, const ros::Time& stamp) {
  nav_msgs::OccupancyGrid m;
  m.header.stamp = stamp;
  m.header.frame_id = frame_id;
  m.info.map_load_time = stamp;
  m.info.resolution = float(g.resolution);
  m.info.width = uint32_t(g.width);
  m.info.height = uint32_t(g.height);
  m.info.origin.position.x = g.origin_x;
  m.info.origin.position.y = g.origin_y;
  m.info.origin.orientation.w = 1.0;
  m.data = g.data;
  return m;
}

bool fromOccupancyGrid(const nav_msgs::OccupancyGrid& m, slam::GridMap& out, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  const auto& i = m.info;
  if (uint64_t(i.width) * i.height != m.data.size())
    return fail("data has " + std::to_string(m.data.size()) + " cells, width x height is " +
                std::to_string(uint64_t(i.width) * i.height));
  if (!(i.resolution > 0.0f) || !std::isfinite(i.resolution)) return fail("resolution is not a positive number");
  if (std::fabs(yawOf(i.origin.orientation)) > 1e-9) return fail("the origin is rotated");
  out.resolution = i.resolution;
  out.width = int(i.width);
  out.height = int(i.height);
  out.origin_x = i.origin.position.x;
  out.origin_y = i.origin.position.y;
  out.data = m.data;
  return true;
}

nav_msgs::Path toPath(const std::vector<StampedPose>& poses, const std::string& frame_id, const ros::Time& stamp) {
  nav_msgs::Path path;
  path.header.stamp = stamp;
  path.header.frame_id = frame_id;
  path.poses.reserve(poses.size());
  for (const StampedPose& p : poses) {
    geometry_msgs::PoseStamped ps;
    ps.header.frame_id = frame_id;
    ps.header.stamp = toRos(p.t);
    ps.pose.position.x = p.pose.x;
    ps.pose.position.y = p.pose.y;
    ps.pose.orientation = toQuaternion(p.pose.yaw);
    path.poses.push_back(ps);
  }
  return path;
}

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

Pose2D fromTransform(const geometry_msgs::Transform& t) { return {t.translation.x, t.translation.y, yawOf(t.rotation)}; }

Pose2D fromPose(const geometry_msgs::Pose& p) { return {p.position.x, p.position.y, yawOf(p.orientation)}; }

std::vector<geometry_msgs::TransformStamped> radarStaticTransforms(const VehicleConfig& c, Time stamp) {
  std::vector<geometry_msgs::TransformStamped> out;
  for (const auto& u : c.units)
    out.push_back(toTransform({u.mount.x, u.mount.y, u.mount.yaw}, stamp, c.base_frame, u.frame_id, u.mount.z));
  return out;
}

sensor_msgs::LaserScan toLaserScan(const Scan& s, const std::string& frame_id) {
  sensor_msgs::LaserScan m;
  m.header.stamp = toRos(s.stamp);
  m.header.frame_id = frame_id;
  m.angle_min = static_cast<float>(s.angle_min);
  m.angle_max = static_cast<float>(s.angle_max);
  m.angle_increment = static_cast<float>(s.angle_increment);
  m.time_increment = static_cast<float>(s.time_increment);
  m.scan_time = static_cast<float>(s.scan_time);
  m.range_min = static_cast<float>(s.range_min);
  m.range_max = static_cast<float>(s.range_max);
  m.ranges = s.ranges;
  m.intensities = s.intensities;
  return m;
}

bool checkLaserScan(const sensor_msgs::LaserScan& m, std::string* error) {
  auto bad = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!std::isfinite(m.angle_min) || !std::isfinite(m.angle_max) || !std::isfinite(m.angle_increment) ||
      m.angle_increment == 0.0f)
    return bad("angle_min, angle_max or angle_increment not finite (or a zero increment)");
  if (!std::isfinite(m.time_increment) || !std::isfinite(m.scan_time) || m.scan_time < 0.0f)
    return bad("time_increment or scan_time not finite (or a negative scan_time)");
  if (!std::isfinite(m.range_min) || !std::isfinite(m.range_max) || m.range_min < 0.0f || m.range_min > m.range_max)
    return bad("range_min, range_max not finite or not 0 <= range_min <= range_max");
  if (m.ranges.empty() || m.ranges.size() > 100000) return bad("ranges empty or longer than 100000");
  const double beams = double(m.angle_max - m.angle_min) / double(m.angle_increment) + 1.0;
  if (std::fabs(beams - double(m.ranges.size())) > 1.5)
    return bad("ranges has " + std::to_string(m.ranges.size()) + " beams, the angles give " + std::to_string(beams));
  if (!m.intensities.empty() && m.intensities.size() != m.ranges.size())
    return bad("intensities has " + std::to_string(m.intensities.size()) + " values for " +
               std::to_string(m.ranges.size()) + " ranges");
  return true;
}

Scan fromLaserScan(const sensor_msgs::LaserScan& m) {
  Scan s;
  s.stamp = fromRos(m.header.stamp);
  s.angle_min = m.angle_min;
  s.angle_max = m.angle_max;
  s.angle_increment = m.angle_increment;
  s.time_increment = m.time_increment;
  s.scan_time = m.scan_time;
  s.range_min = m.range_min;
  s.range_max = m.range_max;
  s.ranges = m.ranges;
  s.intensities = m.intensities;
  return s;
}

}  // namespace ros_conv
}  // namespace radar_slam
