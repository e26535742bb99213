// libFuzzer target: the PointCloud2 reader (ros_conv::fromPointCloud2) on
// clouds whose layout comes from the input: width, height, point_step,
// row_step, fields with any offset, datatype and count, and any data. A
// cloud is read or refused with a reason; no read outside the data (ASan).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "radar_slam/ros/conversions.h"

namespace {
struct Reader {
  const uint8_t* p;
  size_t n;
  uint32_t u32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | u8();
    return v;
  }
  uint8_t u8() {
    if (!n) return 0;
    --n;
    return *p++;
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radar_slam;
  Reader in{data, size};
  sensor_msgs::PointCloud2 m;
  m.header.stamp.sec = 1700000000;
  m.header.frame_id = "base_link";
  const uint8_t mode = in.u8();
  // Small values most of the time, any 32-bit value now and then.
  auto dim = [&](uint32_t small) { return (mode & 0x80) ? in.u32() : in.u8() % small; };
  m.width = dim(64);
  m.height = dim(4);
  m.point_step = dim(40);
  m.row_step = (mode & 0x40) ? in.u32() : m.width * m.point_step + in.u8() % 4;
  m.is_bigendian = (mode & 0x20) && (mode & 0x10);
  static const char* names[] = {"x", "y", "z", "rcs", "range_rate", "t", "unit", "intensity"};
  const unsigned nf = in.u8() % 9;
  for (unsigned i = 0; i < nf; ++i) {
    sensor_msgs::PointField f;
    const uint8_t b = in.u8();
    f.name = names[b % 8];
    f.offset = (b & 0x80) ? in.u32() : in.u8() % 40;
    f.datatype = (b & 0x40) ? in.u8() % 9 : sensor_msgs::PointField::FLOAT32;
    if (f.name == "unit" && !(b & 0x40)) f.datatype = sensor_msgs::PointField::UINT8;
    f.count = (b & 0x20) ? in.u8() % 3 : 1;
    m.fields.push_back(f);
  }
  m.data.assign(in.p, in.p + in.n);
  Cloud c;
  ros_conv::CloudReadStats st;
  std::string err;
  if (!ros_conv::fromPointCloud2(m, c, st, &err)) {
    if (err.empty() || st.reject_reason.empty()) std::abort();
    return 0;
  }
  for (const auto& p : c.points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !(p.t >= 0.0f && p.t <= ros_conv::kMaxPointTime)) std::abort();
  if (c.points.size() + st.non_finite + st.t_out_of_range != size_t(m.width) * m.height) std::abort();
  return 0;
}
