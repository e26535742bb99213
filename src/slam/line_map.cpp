#include "line_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace radar_slam {
namespace slam {

void LineMap::clear() {
  pts_.clear();
  nrm_.clear();
  has_.clear();
  start_.clear();
  items_.clear();
  sorted_.clear();
  nx_ = ny_ = 0;
  neighbours_ = 0;
}

void LineMap::reserve(size_t n) {
  pts_.reserve(n);
  nrm_.reserve(n);
  has_.reserve(n);
}

void LineMap::add(float x, float y) {
  pts_.push_back({x, y});
  nrm_.push_back({0.f, 0.f});
  has_.push_back(kUnknown);
}

void LineMap::add(float x, float y, float nx, float ny, bool has) {
  pts_.push_back({x, y});
  nrm_.push_back({nx, ny});
  has_.push_back(has ? kLine : kNoLine);
}

void LineMap::index(float cell) {
  start_.clear();
  items_.clear();
  nx_ = ny_ = 0;
  if (pts_.empty()) return;
  float x0 = pts_[0].x, x1 = x0, y0 = pts_[0].y, y1 = y0;
  for (const XY& p : pts_) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  // At most ~4 cells per point (plus a floor): the search stays exact with
  // any cell size, only slower when the cells are far from the radius.
  const double cells_max = 4.0 * double(pts_.size()) + 4096.0;
  double c = std::max(1e-3, double(cell));
  while ((std::floor((x1 - x0) / c) + 1) * (std::floor((y1 - y0) / c) + 1) > cells_max) c *= 1.5;
  cell_ = float(c);
  inv_cell_ = float(1.0 / c);
  x0_ = x0, y0_ = y0;
  nx_ = int((x1 - x0) * inv_cell_) + 1;
  ny_ = int((y1 - y0) * inv_cell_) + 1;
  // counting sort of the points by cell
  std::vector<uint32_t> of(pts_.size());
  start_.assign(size_t(nx_) * size_t(ny_) + 1, 0);
  for (size_t i = 0; i < pts_.size(); ++i) {
    const int cx = std::min(nx_ - 1, int((pts_[i].x - x0_) * inv_cell_));
    const int cy = std::min(ny_ - 1, int((pts_[i].y - y0_) * inv_cell_));
    of[i] = uint32_t(cy * nx_ + cx);
    ++start_[of[i] + 1];
  }
  for (size_t c2 = 1; c2 < start_.size(); ++c2) start_[c2] += start_[c2 - 1];
  items_.resize(pts_.size());
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < pts_.size(); ++i) items_[fill[of[i]]++] = uint32_t(i);
  sorted_.resize(pts_.size());
  for (size_t k = 0; k < items_.size(); ++k) sorted_[k] = pts_[items_[k]];
}

// Visits the cells ring by ring around (x, y)'s cell: visit(item_begin,
// item_end) for each cell of ring r, then done(bound2) with the squared
// distance below which no unvisited cell can hold a point; stops when that
// reaches max_d2, when done() says so, or when the grid is exhausted.
// Returns a lower bound (m) of the distance to every point not visited.
template <class Visit>
float LineMap::rings(float x, float y, float max_d2, Visit&& visit) const {
  constexpr float kAll = std::numeric_limits<float>::infinity();
  if (nx_ == 0) return kAll;
  if (!std::isfinite(x) || !std::isfinite(y)) return 0.f;
  const float maxd = std::sqrt(max_d2);
  // farther than the radius from the grid's box: nothing to find
  const float bx0 = x0_, bx1 = x0_ + float(nx_) * cell_, by0 = y0_, by1 = y0_ + float(ny_) * cell_;
  const float ox = x < bx0 ? bx0 - x : (x > bx1 ? x - bx1 : 0.f);
  const float oy = y < by0 ? by0 - y : (y > by1 ? y - by1 : 0.f);
  if (ox * ox + oy * oy > max_d2) return std::sqrt(ox * ox + oy * oy);
  const float gx = (x - x0_) * inv_cell_, gy = (y - y0_) * inv_cell_;
  const int cx = int(std::floor(gx)), cy = int(std::floor(gy));
  const uint32_t* st = start_.data();
  const size_t nx = size_t(nx_);
  for (int r = 0;; ++r) {
    const int xa = std::max(0, cx - r), xb = std::min(nx_ - 1, cx + r);
    if (xa <= xb) {
      // the ring's top and bottom rows: the cells of a row are one span of items_
      for (int yy = cy - r;; yy = cy + r) {
        if (yy >= 0 && yy < ny_) {
          const size_t row = size_t(yy) * nx;
          if (st[row + size_t(xa)] != st[row + size_t(xb) + 1]) visit.cell(st[row + size_t(xa)], st[row + size_t(xb) + 1]);
        }
        if (r == 0 || yy == cy + r) break;
      }
      // its side columns between them
      const int ya = std::max(0, cy - r + 1), yb = std::min(ny_ - 1, cy + r - 1);
      for (int yy = ya; yy <= yb; ++yy) {
        const size_t row = size_t(yy) * nx;
        if (cx - r >= 0) {
          const size_t c = row + size_t(cx - r);
          if (st[c] != st[c + 1]) visit.cell(st[c], st[c + 1]);
        }
        if (cx + r < nx_) {
          const size_t c = row + size_t(cx + r);
          if (st[c] != st[c + 1]) visit.cell(st[c], st[c + 1]);
        }
      }
    }
    const float bound = std::min(std::min(gx - float(cx - r), float(cx + r + 1) - gx),
                                 std::min(gy - float(cy - r), float(cy + r + 1) - gy)) * cell_;
    if (bound > maxd || visit.done(bound * bound)) return bound;
    if (cx - r <= 0 && cx + r >= nx_ - 1 && cy - r <= 0 && cy + r >= ny_ - 1) return kAll;  // the whole grid seen
  }
}

long LineMap::nearest(float x, float y, float max_d2, float* d2, float* others) const {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  struct V {
    const LineMap& m;
    float x, y, max_d2;
    float best = kInf, second = kInf;  // squared, over the points visited
    long idx = -1;
    void cell(uint32_t a, uint32_t b) {
      const XY* p = m.sorted_.data();
      const uint32_t* items = m.items_.data();  // once: the stores below would reload it
      for (uint32_t k = a; k < b; ++k) {
        const float dx = x - p[k].x, dy = y - p[k].y;
        const float d = dx * dx + dy * dy;
        if (d > best) {
          second = std::min(second, d);
          continue;
        }
        const long i = long(items[k]);
        if (d < best || i < idx) {  // ties: the lowest index
          second = std::min(second, best);
          best = d, idx = i;
        } else {
          second = std::min(second, d);
        }
      }
    }
    bool done(float bound2) const { return best <= max_d2 && best <= bound2; }
  } v{*this, x, y, max_d2};
  const float unvisited = rings(x, y, max_d2, v);
  const bool found = v.idx >= 0 && v.best <= max_d2;
  if (others) *others = std::min(unvisited, std::sqrt(found ? v.second : v.best));
  if (!found) return -1;
  if (d2) *d2 = v.best;
  return v.idx;
}

void LineMap::nearestK(float x, float y, size_t k, float max_d2, std::vector<std::pair<float, uint32_t>>* out) const {
  out->clear();
  if (k == 0) return;
  using E = std::pair<float, uint32_t>;  // (squared distance, index): ties by the lower index
  // The k best so far, sorted, in `best` (a local array for the usual small
  // k: the normals ask for ~6, and through the vector every insertion
  // reloaded its size and data), else in *out.
  constexpr size_t kLocal = 16;
  struct V {
    const LineMap& m;
    float x, y, lim;  // lim: the radius², then (k found) the k-th distance²
    size_t k;
    E* best;
    size_t n = 0;
    void cell(uint32_t a, uint32_t b) {
      const XY* p = m.sorted_.data();
      const uint32_t* items = m.items_.data();
      for (uint32_t j = a; j < b; ++j) {
        const float dx = x - p[j].x, dy = y - p[j].y;
        const float d = dx * dx + dy * dy;
        if (d > lim) continue;  // farther than the radius, or than the k-th
        const E e{d, items[j]};
        size_t at = n;
        if (n == k) {
          if (!(e < best[k - 1])) continue;
          at = k - 1;  // the k-th drops out
        } else {
          ++n;
        }
        for (; at > 0 && e < best[at - 1]; --at) best[at] = best[at - 1];
        best[at] = e;
        if (n == k) lim = best[k - 1].first;
      }
    }
    bool done(float bound2) const { return n == k && best[k - 1].first <= bound2; }
  };
  E local[kLocal];
  // never more than the map's points, whatever k asks for
  const bool big = k > kLocal && pts_.size() > kLocal;
  if (big) out->resize(std::min(k, pts_.size()));
  V v{*this, x, y, max_d2, k, big ? out->data() : local};
  (void)rings(x, y, max_d2, v);
  if (big)
    out->resize(v.n);
  else
    out->assign(v.best, v.best + v.n);
}

bool LineMap::lineNormal(float px, float py, int neighbours, double radius, float* nx, float* ny) const {
  nearestK(px, py, size_t(std::max(0, neighbours)), float(radius * radius), &knn_);
  const int k = int(knn_.size());
  if (k < 3) return false;
  double mx = 0, my = 0;
  for (const auto& e : knn_) mx += pts_[e.second].x, my += pts_[e.second].y;
  mx /= k, my /= k;
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& e : knn_) {
    const double qx = pts_[e.second].x, qy = pts_[e.second].y;
    sxx += (qx - mx) * (qx - mx), sxy += (qx - mx) * (qy - my), syy += (qy - my) * (qy - my);
  }
  // direction of the line: major eigenvector; its normal is the minor one
  const double th = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
  const double l1 = 0.5 * tr + std::sqrt(std::max(0.0, 0.25 * tr * tr - det)), l2 = tr - l1;
  if (l1 <= 0 || l2 > 0.25 * l1) return false;  // not line-like
  *nx = float(-std::sin(th));
  *ny = float(std::cos(th));
  return true;
}

void LineMap::estimateNormals(int neighbours, double radius) {
  neighbours_ = neighbours;
  radius_ = radius;
}

void LineMap::estimate(size_t i) const {
  float nx = 0, ny = 0;
  const bool line = neighbours_ > 0 && lineNormal(pts_[i].x, pts_[i].y, neighbours_, radius_, &nx, &ny);
  has_[i] = line ? kLine : kNoLine;
  nrm_[i] = {nx, ny};
}

}  // namespace slam
}  // namespace radar_slam
