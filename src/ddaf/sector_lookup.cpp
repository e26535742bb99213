#include "radar_slam/ddaf/sector_lookup.h"

#include <cmath>

#include "radar_slam/conventions.h"

namespace radar_slam {

SectorLookup::SectorLookup(int sectors) : sectors_(sectors) {
  // Buckets narrower than the narrowest sector in pseudo-angle (dp/dtheta >= 1/2).
  buckets_ = 16 * sectors;
  bucket_scale_ = static_cast<float>(buckets_) / 4.0f;
  const double alpha = 2.0 * kPi / sectors;
  std::vector<float> boundary(static_cast<size_t>(sectors) + 1);
  for (int i = 0; i <= sectors; ++i) {
    const double th = -kPi + i * alpha;
    boundary[static_cast<size_t>(i)] =
        i == sectors ? 4.0f : pseudoAngle(static_cast<float>(std::cos(th)), static_cast<float>(std::sin(th)));
  }
  boundary[0] = 0.0f;
  for (int i = 0; i <= sectors; ++i) {
    const double th = -kPi + i * alpha;
    edge_.push_back(static_cast<float>(std::cos(th)));
    edge_.push_back(static_cast<float>(std::sin(th)));
  }
  table_.resize(static_cast<size_t>(buckets_));
  int s = 0;
  for (int b = 0; b < buckets_; ++b) {
    const float lo = 4.0f * b / buckets_, hi = 4.0f * (b + 1) / buckets_;
    while (s + 1 < sectors && boundary[static_cast<size_t>(s + 1)] <= lo) ++s;
    const float nb = boundary[static_cast<size_t>(s + 1)];
    table_[static_cast<size_t>(b)] = {s, nb < hi ? nb : 8.0f};
  }
}

}  // namespace radar_slam
