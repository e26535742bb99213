#include "radar_slam/ego/doppler_filter.h"

#include <cmath>
#include <stdexcept>

namespace radar_slam {

const OptionTable<DopplerFilterOptions>& DopplerFilterOptions::table() {
  using O = DopplerFilterOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.flag("enabled", [](O& o) -> bool& { return o.enabled; },
           "drop detections whose range rate the static world cannot explain");
    t.real("max_residual", [](O& o) -> double& { return o.max_residual; }, 0.0, 100.0, "m/s",
           "largest kept |range rate - static-world prediction|", false, /*min_open=*/true);
    t.includeKey(EgoMotionOptions::table(), "inlier_threshold", [](O& o) -> EgoMotionOptions& { return o.ego; });
    return t;
  }();
  return t;
}

DopplerFilter::DopplerFilter(const std::vector<Mount>& mounts, const DopplerFilterOptions& o)
    : o_(o), est_(mounts, o.ego) {
  DopplerFilterOptions::table().checkBounds(o_, "doppler filter: ");  // OptionError, an invalid_argument
}

void DopplerFilter::apply(Cloud& c, std::vector<uint8_t>* kept) {
  ++stats_.clouds;
  if (kept) kept->assign(c.points.size(), 1);
  EgoMotion m;
  if (!est_.estimate(c, m)) {
    ++stats_.clouds_unjudged;
    stats_.kept_unjudged += c.points.size();
    return;
  }
  size_t w = 0;
  for (size_t i = 0; i < c.points.size(); ++i) {
    const RadarPoint& p = c.points[i];
    const double pred = est_.staticRangeRate(m, p.unit, p.x, p.y);
    bool keep = true;
    if (!std::isfinite(pred) || !std::isfinite(p.range_rate)) {
      ++stats_.kept_unjudged;
    } else if (std::fabs(p.range_rate - pred) > o_.max_residual) {
      keep = false;
      ++stats_.dropped_inconsistent;
    } else {
      ++stats_.kept;
    }
    if (kept) (*kept)[i] = keep;
    if (keep) c.points[w++] = p;
  }
  c.points.resize(w);
}

}  // namespace radar_slam
