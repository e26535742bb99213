// Which angular sector a direction falls in, without atan2: a monotonic
// "diamond" pseudo-angle, a bucket table and one boundary comparison. Sector
// i covers [-pi + i*alpha, -pi + (i+1)*alpha).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace radar_slam {

class SectorLookup {
 public:
  explicit SectorLookup(int sectors = 180);

  // Monotonic in the angle of (x, y) measured from -pi: [0, 4). Branch-free
  // (the sign tests become selects), one division.
  static inline float pseudoAngle(float x, float y) {
    const float u = -x, v = -y;  // rotate by pi so that -pi maps to 0
    const float d = std::fabs(u) + std::fabs(v);
    const float r = d > 0.0f ? v / d : 0.0f;  // in [-1, 1]
    float q = u >= 0.0f ? r : 2.0f - r;
    q += q < 0.0f ? 4.0f : 0.0f;
    return q;
  }

  inline int sector(float x, float y) const {
    const float p = pseudoAngle(x, y);
    int b = static_cast<int>(p * bucket_scale_);
    if (b >= buckets_) b = buckets_ - 1;
    const Bucket& k = table_[static_cast<size_t>(b)];
    const int s = k.sector + (p >= k.next_boundary ? 1 : 0);
    return s >= sectors_ ? sectors_ - 1 : s;
  }

  // Is (x, y) inside sector s? Two cross products with its boundary
  // directions: the cheap check of a guess.
  inline bool contains(int s, float x, float y) const {
    const float* lo = &edge_[static_cast<size_t>(2 * s)];
    return lo[0] * y - lo[1] * x >= 0.0f && lo[2] * y - lo[3] * x < 0.0f;
  }

  int sectors() const { return sectors_; }
  // cos, sin of sector s's lower edge at [2s], of its upper edge at [2s + 2]:
  // the four floats contains() reads, for a vector load.
  const float* edges() const { return edge_.data(); }

 private:
  struct Bucket {
    int sector;           // sector at the bucket's lower edge
    float next_boundary;  // pseudo-angle of the next sector boundary (> 4 if none in the bucket)
  };
  int sectors_;
  int buckets_;
  float bucket_scale_;
  std::vector<Bucket> table_;
  std::vector<float> edge_;  // cos, sin of each sector's lower boundary (sectors + 1 of them)
};

}  // namespace radar_slam
