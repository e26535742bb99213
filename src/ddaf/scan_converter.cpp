#include "radar_slam/ddaf/scan_converter.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace radar_slam {

void ConverterOptions::validate() const {
  auto bad = [](const std::string& name, const std::string& why) {
    throw std::invalid_argument("parameter '" + name + "' " + why);
  };
  if (converter != "ddaf" && converter != "closest") bad("converter", "must be 'ddaf' or 'closest'");
  if (scan_timing != "sweep" && scan_timing != "instant") bad("scan_timing", "must be 'sweep' or 'instant'");
  if (buffer_size < 1 || buffer_size > 200) bad("buffer_size", "must be in [1, 200] clouds");
  if (!(angular_resolution >= 0.25 && angular_resolution <= 45.0)) bad("angular_resolution", "must be in [0.25, 45] deg");
  const double n = 360.0 / angular_resolution;
  if (std::fabs(n - std::round(n)) > 1e-6) bad("angular_resolution", "must divide 360 deg evenly");
  if (!(max_range > 0.0 && max_range <= 250.0)) bad("max_range", "must be in (0, 250] m");
  if (!(min_range >= 0.0 && min_range < max_range)) bad("min_range", "must be in [0, max_range) m");
  if (!(bin_length >= 0.05 && bin_length <= max_range)) bad("bin_length", "must be in [0.05 m, max_range]");
  if (std::ceil(max_range / bin_length - 1e-9) > 32) bad("bin_length", "gives more than 32 bins up to max_range");
  if (lnib < 1 || lnib > 10000) bad("lnib", "must be in [1, 10000] detections");
  if (!(scan_time > 0.0 && scan_time <= 1.0)) bad("scan_time", "must be in (0, 1] s");
}

int ConverterOptions::beams() const { return static_cast<int>(std::lround(360.0 / angular_resolution)); }

namespace {
inline int validatedBeams(const ConverterOptions& o) {
  o.validate();
  return o.beams();
}
}  // namespace

ScanConverter::ScanConverter(const ConverterOptions& options)
    : o_(options),
      n_beams_(validatedBeams(options)),
      n_bins_(static_cast<int>(std::ceil(options.max_range / options.bin_length - 1e-9))),
      alpha_(deg2rad(options.angular_resolution)),
      sectors_(n_beams_) {
  slots_.resize(o_.ddaf() ? static_cast<size_t>(o_.buffer_size) : 1u);
  for (auto& s : slots_) {
    s.x.reserve(256);
    s.y.reserve(256);
    s.rcs.reserve(256);
    s.tag.reserve(256);
    s.sector.reserve(256);
  }
  beam_pose_.resize(static_cast<size_t>(n_beams_));
  beam_frame_.resize(static_cast<size_t>(n_beams_));
  for (int i = 0; i < n_beams_; ++i) {
    const double th = -kPi + (i + 0.5) * alpha_;
    beam_cos_.push_back(static_cast<float>(std::cos(th)));
    beam_sin_.push_back(static_cast<float>(std::sin(th)));
  }
  inv_c_.resize(static_cast<size_t>(n_beams_));
  inv_s_.resize(static_cast<size_t>(n_beams_));
  inv_x_.resize(static_cast<size_t>(n_beams_));
  inv_y_.resize(static_cast<size_t>(n_beams_));
  cell_count_.resize(static_cast<size_t>(n_beams_ * n_bins_));
  cell_sum_.resize(static_cast<size_t>(n_beams_ * n_bins_));
  cell_max_.resize(static_cast<size_t>(n_beams_ * n_bins_));
  touched_.resize(static_cast<size_t>(n_beams_));
  best_bin_.resize(static_cast<size_t>(n_beams_));
  point_cell_.reserve(static_cast<size_t>(o_.buffer_size) * 256);
}

void ScanConverter::clear() {
  for (auto& s : slots_) {
    s.x.clear();
    s.y.clear();
    s.rcs.clear();
    s.tag.clear();
    s.sector.clear();
  }
  head_ = 0;
  slots_used_ = 0;
}

bool ScanConverter::insert(const Cloud& cloud, const PoseLookup& odom, const std::vector<uint32_t>* tags, Slot& s,
                           Time& newest, Status& why) {
  // Odometry must cover every detection time before anything is changed.
  Time t_min = cloud.stamp, t_max = cloud.stamp;
  for (const auto& p : cloud.points) {
    const Time t = cloud.stamp + p.t;
    if (t < t_min) t_min = t;
    if (t > t_max) t_max = t;
  }
  if (odom.empty() || t_max > odom.latest()) {
    why = t_max < odom.earliest() ? Status::kNoOdometry : Status::kNeedOdometry;
    return false;
  }
  if (t_min < odom.earliest()) {
    why = Status::kNoOdometry;
    return false;
  }
  s.x.clear();
  s.y.clear();
  s.rcs.clear();
  s.tag.clear();
  s.sector.clear();
  Time cached_t = std::numeric_limits<double>::quiet_NaN();
  double c = 1, sn = 0, tx = 0, ty = 0;
  for (size_t k = 0; k < cloud.points.size(); ++k) {
    const RadarPoint& p = cloud.points[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.t) || !std::isfinite(p.rcs)) {
      ++stats_.non_finite;
      continue;
    }
    const Time t = cloud.stamp + p.t;
    if (t != cached_t) {  // points come grouped by unit: one lookup per unit time
      Pose2D pose;
      if (!odom.at(t, pose)) {
        why = Status::kNoOdometry;
        return false;
      }
      cached_t = t;
      c = std::cos(pose.yaw);
      sn = std::sin(pose.yaw);
      tx = pose.x;
      ty = pose.y;
    }
    s.x.push_back(static_cast<float>(tx + c * p.x - sn * p.y));
    s.y.push_back(static_cast<float>(ty + sn * p.x + c * p.y));
    s.rcs.push_back(p.rcs);
    s.tag.push_back(tags && k < tags->size() ? (*tags)[k] : 0u);
    s.sector.push_back(-1);
    ++stats_.detections;
  }
  newest = t_max;
  s.newest = t_max;
  return true;
}

ScanConverter::Status ScanConverter::addCloud(const Cloud& cloud, const PoseLookup& odom, ScanOutput& out,
                                              const std::vector<uint32_t>* tags) {
  Status result = Status::kScan;
  if (last_stamp_ >= 0.0 && cloud.stamp < last_stamp_) {
    clear();
    ++stats_.resets;
    result = Status::kTimeBackwards;
  }
  Slot& slot = slots_[head_];
  Time newest = cloud.stamp;
  Status why = Status::kNeedOdometry;
  if (!insert(cloud, odom, tags, slot, newest, why)) {
    if (why == Status::kNoOdometry) ++stats_.dropped_no_odom;
    return why;
  }
  last_stamp_ = cloud.stamp;
  head_ = (head_ + 1) % slots_.size();
  if (slots_used_ < slots_.size()) ++slots_used_;
  ++stats_.clouds;
  if (result == Status::kTimeBackwards) return result;
  if (o_.ddaf() && o_.require_full_buffer && slots_used_ < slots_.size()) return Status::kBuffering;
  makeScan(odom, newest, out, tags != nullptr);
  return Status::kScan;
}

template <bool kDdaf, bool kSweep, bool kTags>
void ScanConverter::binPoints(size_t n_slots) {
  const float min_r2 = static_cast<float>(o_.min_range * o_.min_range);
  const float max_r2 = static_cast<float>(o_.max_range * o_.max_range);
  const float inv_bin = static_cast<float>(1.0 / o_.bin_length);
  const int n_bins = n_bins_;
  const int last_bin = n_bins - 1;
  const BeamFrame* bf = beam_frame_.data();
  uint32_t* cnt = cell_count_.data();
  float* sum = cell_sum_.data();
  float* mx = cell_max_.data();
  uint32_t* touched = touched_.data();
  const int mid = n_beams_ / 2;
  uint32_t point_index = 0;

  for (size_t k = 0; k < n_slots; ++k) {
    Slot& s = slots_[(head_ + slots_.size() - 1 - k) % slots_.size()];
    const size_t n = s.x.size();
    const float* px = s.x.data();
    const float* py = s.y.data();
    const float* prcs = s.rcs.data();
    int16_t* guess = s.sector.data();
    for (size_t j = 0; j < n; ++j, ++point_index) {
      const float x = px[j], y = py[j];
      // Guess: the sector it fell in last scan, else where the mid-scan pose puts it.
      int sec = guess[j];
      if (sec < 0) sec = sectors_.sector(bf[mid].toX(x, y), bf[mid].toY(x, y));
      const BeamFrame& f = bf[kSweep ? sec : 0];  // instant: every beam has the same pose
      float bx = f.toX(x, y), by = f.toY(x, y);
      // Wrong guess: look the sector up and express the point at that beam's
      // time (sweep); at most twice more, then it stays in the beam it was
      // last expressed at (a point oscillating on a boundary).
      for (int tries = 0; tries < 2 && !sectors_.contains(sec, bx, by); ++tries) {
        sec = sectors_.sector(bx, by);
        if (!kSweep) break;
        bx = bf[sec].toX(x, y);
        by = bf[sec].toY(x, y);
      }
      guess[j] = static_cast<int16_t>(sec);
      const float r2 = bx * bx + by * by;
      if (r2 < min_r2 || r2 >= max_r2) {
        if (kTags) point_cell_.push_back(-1);
        continue;
      }
      const float r = std::sqrt(r2);
      if (kDdaf) {
        // Cells were cleared for this scan: no branch on first use.
        int bin = static_cast<int>(r * inv_bin);
        bin = bin > last_bin ? last_bin : bin;
        const size_t ci = static_cast<size_t>(sec * n_bins + bin);
        touched[sec] |= 1u << bin;
        ++cnt[ci];
        sum[ci] += r;
        mx[ci] = prcs[j] > mx[ci] ? prcs[j] : mx[ci];
        if (kTags) point_cell_.push_back(static_cast<int32_t>(ci));
      } else {
        const size_t ci = static_cast<size_t>(sec * n_bins);
        if (!(touched[sec] & 1u) || r < sum[ci]) {
          touched[sec] |= 1u;
          cnt[ci] = point_index + 1u;  // which point is the closest, for tags
          sum[ci] = r;
          mx[ci] = prcs[j];
        }
        if (kTags) point_cell_.push_back(static_cast<int32_t>(ci));
      }
    }
  }
}

void ScanConverter::makeScan(const PoseLookup& odom, Time newest, ScanOutput& out, bool want_tags) {
  const int N = n_beams_;
  const bool sweep = o_.sweep();
  const double dt = sweep ? o_.scan_time / N : 0.0;
  const Time stamp = newest - (N - 1) * dt;

  // Beam poses (odom <- base_link at each beam time), their rotation as cos/sin.
  if (sweep) {
    odom.atTimes(stamp, dt, static_cast<size_t>(N), beam_pose_.data());
  } else {
    odom.at(stamp, beam_pose_[0]);
    for (int i = 1; i < N; ++i) beam_pose_[static_cast<size_t>(i)] = beam_pose_[0];
  }
  double c = std::cos(beam_pose_[0].yaw), sn = std::sin(beam_pose_[0].yaw);
  for (int i = 0; i < N; ++i) {
    const Pose2D& p = beam_pose_[static_cast<size_t>(i)];
    if (i > 0) {
      // Consecutive beams differ by a tiny rotation: rotate (c, s) by it
      // (Taylor terms to 5th order: exact to double rounding for |d| < 0.01).
      const double d = wrapAngleNear(p.yaw - beam_pose_[static_cast<size_t>(i - 1)].yaw);
      if (std::fabs(d) < 0.01) {
        const double d2 = d * d;
        const double cd = 1.0 - d2 * (0.5 - d2 / 24.0), sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 / 120.0));
        const double nc = c * cd - sn * sd, ns = sn * cd + c * sd;
        c = nc;
        sn = ns;
      } else {
        c = std::cos(p.yaw);
        sn = std::sin(p.yaw);
      }
    }
    inv_c_[static_cast<size_t>(i)] = static_cast<float>(c);
    inv_s_[static_cast<size_t>(i)] = static_cast<float>(sn);
    inv_x_[static_cast<size_t>(i)] = static_cast<float>(p.x);
    inv_y_[static_cast<size_t>(i)] = static_cast<float>(p.y);
    // odom -> base_link at this beam: b = R(-yaw) (q - t) = (c qx + s qy + e, -s qx + c qy + f)
    BeamFrame& bfr = beam_frame_[static_cast<size_t>(i)];
    bfr.c = static_cast<float>(c);
    bfr.s = static_cast<float>(sn);
    bfr.e = static_cast<float>(-(c * p.x + sn * p.y));
    bfr.f = static_cast<float>(sn * p.x - c * p.y);
  }
  std::fill(touched_.begin(), touched_.end(), 0u);
  if (o_.ddaf()) {
    std::fill(cell_count_.begin(), cell_count_.end(), 0u);
    std::fill(cell_sum_.begin(), cell_sum_.end(), 0.0f);
    std::fill(cell_max_.begin(), cell_max_.end(), -std::numeric_limits<float>::infinity());
  }
  point_cell_.clear();
  const bool ddaf = o_.ddaf();
  const size_t n_slots = ddaf ? slots_used_ : 1;  // closest: only the latest cloud
  if (ddaf) {
    if (sweep) {
      want_tags ? binPoints<true, true, true>(n_slots) : binPoints<true, true, false>(n_slots);
    } else {
      want_tags ? binPoints<true, false, true>(n_slots) : binPoints<true, false, false>(n_slots);
    }
  } else {
    if (sweep) {
      want_tags ? binPoints<false, true, true>(n_slots) : binPoints<false, true, false>(n_slots);
    } else {
      want_tags ? binPoints<false, false, true>(n_slots) : binPoints<false, false, false>(n_slots);
    }
  }
  const uint32_t* touched = touched_.data();
  const uint32_t* cnt = cell_count_.data();
  const float* sum = cell_sum_.data();
  const float* mx = cell_max_.data();
  const float* ic = inv_c_.data();
  const float* is = inv_s_.data();
  const float* ix = inv_x_.data();
  const float* iy = inv_y_.data();

  Scan& sc = out.scan;
  sc.stamp = stamp;
  sc.angle_min = -kPi + 0.5 * alpha_;
  sc.angle_increment = alpha_;
  sc.angle_max = sc.angle_min + (N - 1) * alpha_;
  sc.time_increment = dt;
  sc.scan_time = o_.scan_time;
  sc.range_min = o_.min_range;
  sc.range_max = o_.max_range;
  sc.ranges.assign(static_cast<size_t>(N), std::numeric_limits<float>::infinity());
  sc.intensities.assign(static_cast<size_t>(N), 0.0f);
  out.points.clear();
  out.used_tags.clear();

  for (int i = 0; i < N; ++i) {
    const uint32_t mask = touched[i];
    best_bin_[static_cast<size_t>(i)] = -1;
    if (!mask) continue;
    const size_t row = static_cast<size_t>(i * n_bins_);
    int best = -1;
    float range;
    if (ddaf) {
      // Highest density: count / area, the area of bin j proportional to (2j + 1). Ties: nearer bin.
      uint32_t m = mask;
      while (m) {
        const int j = __builtin_ctz(m);
        m &= m - 1;
        if (best < 0 || static_cast<uint64_t>(cnt[row + j]) * static_cast<uint64_t>(2 * best + 1) >
                            static_cast<uint64_t>(cnt[row + best]) * static_cast<uint64_t>(2 * j + 1))
          best = j;
      }
      if (static_cast<int>(cnt[row + best]) < o_.lnib) continue;
      range = sum[row + best] / static_cast<float>(cnt[row + best]);
    } else {
      best = 0;
      range = sum[row];
    }
    sc.ranges[static_cast<size_t>(i)] = range;
    sc.intensities[static_cast<size_t>(i)] = mx[row + best];
    best_bin_[static_cast<size_t>(i)] = best;
    // The beam's point in odom: its range at its angle, with the pose at its time.
    const float lx = range * beam_cos_[static_cast<size_t>(i)], ly = range * beam_sin_[static_cast<size_t>(i)];
    BeamPoint bp;
    bp.x = ix[i] + ic[i] * lx - is[i] * ly;
    bp.y = iy[i] + is[i] * lx + ic[i] * ly;
    bp.rcs = mx[row + best];
    bp.t = static_cast<float>(i * dt);
    out.points.push_back(bp);
  }
  stats_.beams_valid += out.points.size();
  ++stats_.scans;

  if (want_tags) {
    size_t p = 0;
    for (size_t k = 0; k < n_slots; ++k) {
      const size_t si = (head_ + slots_.size() - 1 - k) % slots_.size();
      const Slot& s = slots_[si];
      for (size_t j = 0; j < s.x.size(); ++j, ++p) {
        const int ci = point_cell_[p];
        if (ci < 0) continue;
        const int sec = ci / n_bins_, bin = ci % n_bins_;
        if (best_bin_[static_cast<size_t>(sec)] != bin) continue;
        if (!ddaf && cnt[ci] != p + 1) continue;  // closest: only the chosen detection
        out.used_tags.push_back(s.tag[j]);
      }
    }
  }
}

}  // namespace radar_slam
