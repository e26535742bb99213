#include "radar_slam/ddaf/scan_converter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace radar_slam {

int ConverterOptions::beams() const { return static_cast<int>(std::lround(360.0 / angular_resolution)); }

namespace {
inline int validatedBeams(const ConverterOptions& o) {
  o.validate();
  return o.beams();
}
// Every cell's sum to 0 and maximum to -inf: pairs {0, -inf}, two per
// vector store (std::fill of a non-zero pattern is a scalar loop here).
void resetSums(float* p, size_t n_floats) {
  const float inf = std::numeric_limits<float>::infinity();
  size_t i = 0;
#if defined(__SSE2__)
  const __m128 pattern = _mm_setr_ps(0.0f, -inf, 0.0f, -inf);
  for (; i + 4 <= n_floats; i += 4) _mm_storeu_ps(p + i, pattern);
#endif
  for (; i + 2 <= n_floats; i += 2) {
    p[i] = 0.0f;
    p[i + 1] = -inf;
  }
}

}  // namespace

ScanConverter::ScanConverter(const ConverterOptions& options)
    : o_(options),
      n_beams_(validatedBeams(options)),
      n_bins_(static_cast<int>(std::ceil(options.max_range / options.bin_length - 1e-9))),
      row_stride_((n_bins_ + 7) / 8 * 8),
      alpha_(deg2rad(options.angular_resolution)),
      sectors_(n_beams_) {
  slots_.resize(o_.ddaf() ? static_cast<size_t>(o_.buffer_size) : 1u);
  reservePoints(2 * slots_.size() * 128 + kPad);
  const size_t n = static_cast<size_t>(n_beams_);
  beam_pose_.resize(n);
  beam_rec_.resize(n);
  copyEdges(sectors_, beam_rec_.data());
  for (int i = 0; i < n_beams_; ++i) {
    const double th = -kPi + (i + 0.5) * alpha_;
    beam_cos_.push_back(static_cast<float>(std::cos(th)));
    beam_sin_.push_back(static_cast<float>(std::sin(th)));
  }
  beam_x_.resize(n);
  beam_y_.resize(n);
  const size_t cells = (n + 1) * static_cast<size_t>(row_stride_);  // + the row of detections out of range
  cell_count_.assign(cells, 0u);
  cell_acc_.resize(2 * cells);
  resetSums(cell_acc_.data(), cell_acc_.size());
  closest_r_.assign(n, std::numeric_limits<float>::infinity());
  closest_rcs_.assign(n, 0.0f);
  closest_idx_.assign(n, 0u);
  best_bin_.resize(n);
  best_count_.resize(n);
  point_cell_.reserve(static_cast<size_t>(o_.buffer_size) * 256);
  point_range_.reserve(static_cast<size_t>(o_.buffer_size) * 256);

  grid_.beams = n_beams_;
  grid_.bins = n_bins_;
  grid_.row_stride = row_stride_;
  grid_.min_r2 = static_cast<float>(o_.min_range * o_.min_range);
  grid_.max_r2 = static_cast<float>(o_.max_range * o_.max_range);
  grid_.inv_bin = static_cast<float>(1.0 / o_.bin_length);
  grid_.sweep = o_.sweep();
  grid_.mid = n_beams_ / 2;
}

void ScanConverter::clear() {
  for (auto& s : slots_) s = Slot{};
  head_ = 0;
  slots_used_ = 0;
  first_ = end_ = 0;
}

void ScanConverter::reservePoints(size_t n) {
  if (x_.size() >= n) return;
  x_.resize(n);
  y_.resize(n);
  rcs_.resize(n);
  tag_.resize(n);
}

size_t ScanConverter::makeRoom(size_t m) {
  if (end_ + m + kPad > x_.size()) {
    // Move the live points to the front (each point moves about once per
    // pass through a store twice the live size), then grow if needed.
    const size_t live = end_ - first_;
    if (first_ > 0) {
      const auto from = static_cast<ptrdiff_t>(first_), to = static_cast<ptrdiff_t>(end_);
      std::copy(x_.begin() + from, x_.begin() + to, x_.begin());
      std::copy(y_.begin() + from, y_.begin() + to, y_.begin());
      std::copy(rcs_.begin() + from, rcs_.begin() + to, rcs_.begin());
      std::copy(tag_.begin() + from, tag_.begin() + to, tag_.begin());
    }
    first_ = 0;
    end_ = live;
    reservePoints(2 * (live + m) + kPad);
  }
  return end_;
}

bool ScanConverter::insert(const Cloud& cloud, const PoseLookup& odom, const std::vector<uint32_t>* tags,
                           Time& newest, Status& why) {
  // Odometry must cover every detection time before anything is changed.
  // stamp + t is monotonic in t: the extremes of t give those of the times.
  float dt_min = 0.0f, dt_max = 0.0f;
  for (const auto& p : cloud.points) {
    dt_min = p.t < dt_min ? p.t : dt_min;
    dt_max = p.t > dt_max ? p.t : dt_max;
  }
  const Time t_min = cloud.stamp + dt_min, t_max = cloud.stamp + dt_max;
  if (odom.empty() || t_max > odom.latest()) {
    why = t_max < odom.earliest() ? Status::kNoOdometry : Status::kNeedOdometry;
    return false;
  }
  if (t_min < odom.earliest()) {
    why = Status::kNoOdometry;
    return false;
  }
  // Written by index after the live points; committed only once the whole
  // cloud is in (a failure below leaves the buffer as it was).
  const size_t at = makeRoom(cloud.points.size());
  float* xs = x_.data() + at;
  float* ys = y_.data() + at;
  float* rs = rcs_.data() + at;
  uint32_t* ts = tag_.data() + at;
  size_t n = 0;
  float cached_dt = std::numeric_limits<float>::quiet_NaN();
  const size_t n_tags = tags ? tags->size() : 0;
  double c = 1, sn = 0, tx = 0, ty = 0;
  const float min_rcs = static_cast<float>(o_.min_rcs);
  for (size_t k = 0; k < cloud.points.size(); ++k) {
    const RadarPoint& p = cloud.points[k];
    // x * 0 is 0 for finite x and NaN for NaN or Inf: one test for all four.
    if (!(p.x * 0.0f + p.y * 0.0f + p.t * 0.0f + p.rcs * 0.0f == 0.0f)) {
      ++stats_.non_finite;
      continue;
    }
    if (p.rcs < min_rcs) {
      ++stats_.below_min_rcs;
      continue;
    }
    if (p.t != cached_dt) {  // points come grouped by unit: one lookup per unit time
      const Time t = cloud.stamp + p.t;
      Pose2D pose;
      if (!odom.at(t, pose)) {
        why = Status::kNoOdometry;
        return false;
      }
      cached_dt = p.t;
      c = std::cos(pose.yaw);
      sn = std::sin(pose.yaw);
      tx = pose.x;
      ty = pose.y;
    }
    xs[n] = static_cast<float>(tx + c * p.x - sn * p.y);
    ys[n] = static_cast<float>(ty + sn * p.x + c * p.y);
    rs[n] = p.rcs;
    ts[n] = k < n_tags ? (*tags)[k] : 0u;
    ++n;
  }
  // A harmless point after the end, for the vector loop's last group.
  std::fill(xs + n, xs + n + kPad, 1.0f);
  std::fill(ys + n, ys + n + kPad, 0.0f);
  if (slots_used_ == slots_.size()) first_ += slots_[head_].n;  // the oldest cloud leaves
  end_ = at + n;
  Slot& s = slots_[head_];
  s.n = n;
  s.newest = t_max;
  stats_.detections += n;
  newest = t_max;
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
  Time newest = cloud.stamp;
  Status why = Status::kNeedOdometry;
  if (!insert(cloud, odom, tags, newest, why)) {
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

void ScanConverter::beamFrames(const PoseLookup& odom, Time stamp, double dt) {
  const size_t N = static_cast<size_t>(n_beams_);
  // Beam poses (odom <- base_link at each beam time), their rotation as cos/sin.
  if (o_.sweep()) {
    odom.atTimes(stamp, dt, N, beam_pose_.data());
  } else {
    odom.at(stamp, beam_pose_[0]);
    std::fill(beam_pose_.begin() + 1, beam_pose_.end(), beam_pose_[0]);
  }
  double c = std::cos(beam_pose_[0].yaw), sn = std::sin(beam_pose_[0].yaw);
  double prev_yaw = beam_pose_[0].yaw;
  double step = 0.0, cd = 1.0, sd = 0.0;  // the last rotation step and its cos, sin
  for (size_t i = 0; i < N; ++i) {
    const Pose2D& p = beam_pose_[i];
    // Consecutive beams differ by a tiny rotation d: rotate (c, s) by it
    // (Taylor terms to 5th order: exact to double rounding for |d| < 0.01;
    // d = 0 in instant mode leaves (c, s) exactly as they are). Within an
    // odometry segment d is the same up to rounding (1e-15 rad): its cos and
    // sin are reused, an error far below float precision even after 180 beams.
    const double d = wrapAngleNear(p.yaw - prev_yaw);
    prev_yaw = p.yaw;
    if (std::fabs(d) < 0.01) {
      if (std::fabs(d - step) > 1e-14) {
        step = d;
        const double d2 = d * d;
        cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0));
        sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)));
      }
      const double nc = c * cd - sn * sd, ns = sn * cd + c * sd;
      c = nc;
      sn = ns;
    } else {
      c = std::cos(p.yaw);
      sn = std::sin(p.yaw);
    }
    // odom -> base_link at this beam: b = R(-yaw) (q - t) = (c qx + s qy + e, -s qx + c qy + f);
    // its inverse for the output point is (c, s) and the position.
    BeamFrame& f = beam_rec_[i].frame;
    f.c = static_cast<float>(c);
    f.s = static_cast<float>(sn);
    f.e = static_cast<float>(-(c * p.x + sn * p.y));
    f.f = static_cast<float>(sn * p.x - c * p.y);
    beam_x_[i] = static_cast<float>(p.x);
    beam_y_[i] = static_cast<float>(p.y);
  }
  // The guess model of the locator: yaw step and translation per beam, the
  // latter in base_link at the middle beam.
  const Pose2D& first = beam_pose_.front();
  const Pose2D& last = beam_pose_.back();
  const double steps = N > 1 ? N - 1 : 1;
  const double dx = (last.x - first.x) / steps, dy = (last.y - first.y) / steps;
  const BeamFrame& m = beam_rec_[static_cast<size_t>(grid_.mid)].frame;
  grid_.records = beam_rec_.data();
  grid_.yaw_step = static_cast<float>(wrapAngleNear(last.yaw - first.yaw) / steps);
  grid_.vx = static_cast<float>(m.c * dx + m.s * dy);
  grid_.vy = static_cast<float>(-m.s * dx + m.c * dy);
}

void ScanConverter::binDdaf() {
  const size_t n = end_ - first_;
  int32_t* cell = point_cell_.data();
  float* range = point_range_.data();
  locateCells(grid_, sectors_, x_.data() + first_, y_.data() + first_, n, cell, range);
  uint32_t* cnt = cell_count_.data();
  float* acc = cell_acc_.data();
  const float* rcs = rcs_.data() + first_;
  // No branch: detections out of range go to the extra row.
#pragma GCC unroll 4
  for (size_t j = 0; j < n; ++j) {
    const size_t ci = static_cast<size_t>(cell[j]);
    ++cnt[ci];
    float* a = acc + 2 * ci;
    a[0] += range[j];
    a[1] = rcs[j] > a[1] ? rcs[j] : a[1];
  }
}

void ScanConverter::binClosest() {
  const size_t n = slotAge(0).n, begin = end_ - n;  // only the latest cloud
  int32_t* cell = point_cell_.data();
  float* range = point_range_.data();
  locateCells(grid_, sectors_, x_.data() + begin, y_.data() + begin, n, cell, range);
  const int32_t outside = grid_.outside();
  for (size_t j = 0; j < n; ++j) {
    if (cell[j] == outside) continue;
    const size_t sec = static_cast<size_t>(cell[j] / row_stride_);
    if (range[j] < closest_r_[sec]) {  // ties: the first detection stays
      closest_r_[sec] = range[j];
      closest_rcs_[sec] = rcs_[begin + j];
      closest_idx_[sec] = static_cast<uint32_t>(j);
    }
  }
}

void ScanConverter::makeScan(const PoseLookup& odom, Time newest, ScanOutput& out, bool want_tags) {
  const int N = n_beams_;
  const double dt = o_.sweep() ? o_.scan_time / N : 0.0;
  const Time stamp = newest - (N - 1) * dt;
  beamFrames(odom, stamp, dt);

  const bool ddaf = o_.ddaf();
  const size_t n_points = ddaf ? end_ - first_ : slotAge(0).n;  // closest: only the latest cloud
  const size_t begin = end_ - n_points;
  point_cell_.resize(n_points + kPad);  // the locator writes whole groups of 8
  point_range_.resize(n_points + kPad);
  if (ddaf) {
    binDdaf();
    densestBins(cell_count_.data(), static_cast<size_t>(N), row_stride_, best_bin_.data(), best_count_.data());
  } else {
    binClosest();
  }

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

  const float inf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < N; ++i) {
    const size_t si = static_cast<size_t>(i);
    float range, rcs;
    if (ddaf) {
      const int best = best_bin_[si];
      if (best < 0) continue;
      const size_t ci = si * static_cast<size_t>(row_stride_) + static_cast<size_t>(best);
      const uint32_t count = best_count_[si];
      if (static_cast<int64_t>(count) < o_.lnib) {
        best_bin_[si] = -1;
        continue;
      }
      range = cell_acc_[2 * ci] / static_cast<float>(count);
      rcs = cell_acc_[2 * ci + 1];
    } else {
      range = closest_r_[si];
      if (range == inf) continue;
      rcs = closest_rcs_[si];
    }
    sc.ranges[si] = range;
    sc.intensities[si] = rcs;
    // The beam's point in odom: its range at its angle, with the pose at its time.
    const float lx = range * beam_cos_[si], ly = range * beam_sin_[si];
    const BeamFrame& f = beam_rec_[si].frame;
    BeamPoint bp;
    bp.x = beam_x_[si] + f.c * lx - f.s * ly;
    bp.y = beam_y_[si] + f.s * lx + f.c * ly;
    bp.rcs = rcs;
    bp.t = static_cast<float>(i * dt);
    out.points.push_back(bp);
  }
  stats_.beams_valid += out.points.size();
  ++stats_.scans;

  if (want_tags) {
    const int32_t outside = grid_.outside();
    for (size_t p = 0; p < n_points; ++p) {
      const int32_t ci = point_cell_[p];
      if (ci == outside) continue;
      const size_t sec = static_cast<size_t>(ci / row_stride_);
      if (ddaf ? best_bin_[sec] != ci % row_stride_ : closest_idx_[sec] != p || closest_r_[sec] == inf)
        continue;  // closest: only the chosen detection
      out.used_tags.push_back(tag_[begin + p]);
    }
  }
  // Cleared for the next scan.
  if (ddaf) {
    resetSums(cell_acc_.data(), cell_acc_.size());
  } else {
    std::fill(closest_r_.begin(), closest_r_.end(), inf);
  }
}

}  // namespace radar_slam
