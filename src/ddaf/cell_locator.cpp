#include "radar_slam/ddaf/cell_locator.h"

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

namespace radar_slam {

namespace {

#include "locate_kernel.h"  // the vector kernel and the guess's constants

// The exact part, shared by every path: the detection in the frame of beam
// `sec` must lie in sector `sec`; if not, look the sector up there and move to
// that beam's frame, at most twice (then a detection oscillating on an edge
// stays in the beam it was last expressed at). Instant mode: one frame, one lookup.
inline void resolve(const CellGrid& g, const SectorLookup& sl, float x, float y, int sec, int32_t& cell,
                    float& range) {
  const BeamFrame* f = &g.records[g.sweep ? sec : 0].frame;
  float bx = f->toX(x, y), by = f->toY(x, y);
  for (int tries = 0; tries < 2 && !sl.contains(sec, bx, by); ++tries) {
    sec = sl.sector(bx, by);
    if (!g.sweep) break;
    f = &g.records[sec].frame;
    bx = f->toX(x, y);
    by = f->toY(x, y);
  }
  const float r2 = bx * bx + by * by;
  if (r2 < g.min_r2 || r2 >= g.max_r2) {
    cell = g.outside();
    range = 0.0f;
    return;
  }
  range = std::sqrt(r2);
  const float b = range * g.inv_bin;
  const float last = static_cast<float>(g.bins - 1);
  cell = sec * g.row_stride + static_cast<int>(b < last ? b : last);
}

// The guess, one detection at a time, with the same float operations as the
// vector path (so both guess alike).
inline int guess(const CellGrid& g, float x, float y) {
  const BeamFrame& m = g.records[g.sweep ? g.mid : 0].frame;
  const float mx = m.toX(x, y), my = m.toY(x, y);
  const float ax = std::fabs(mx), ay = std::fabs(my);
  const float lo = ax < ay ? ax : ay, hi = ax < ay ? ay : ax;
  const float r2 = mx * mx + my * my;
  if (!(hi * r2 > 0.0f)) return 0;  // at the origin (the vector path's NaN guess becomes 0 too)
  const float q = 1.0f / (hi * r2);  // one division for both tan and 1 / r^2
  const float t = lo * r2 * q, inv_r2 = hi * q;
  const float t2 = t * t;
  float a = t * (kA1 + t2 * (kA3 + t2 * (kA5 + t2 * (kA7 + t2 * kA9))));
  if (ay > ax) a = kHalfPiF - a;
  if (mx < 0.0f) a = kPiF - a;
  if (my < 0.0f) a = -a;
  const float rate = (my * g.vx - mx * g.vy) * inv_r2 - g.yaw_step;  // bearing change per beam
  const float n = static_cast<float>(g.beams), inv_alpha = n / (2.0f * kPiF);
  const float u = a + kPiF;    // from -pi, in [0, 2 pi]
  if (!(u >= 0.0f)) return 0;  // NaN: within ~1e-13 m of the vehicle (the vector path gives 0 too)
  const float s0 = static_cast<float>(static_cast<int>(u * inv_alpha));  // sector at mid-scan
  // Sector at the bearing predicted for beam s0, shifted by one turn to stay positive.
  float s = (u + rate * (s0 - static_cast<float>(g.mid))) * inv_alpha + n;
  s = s > 0.0f ? s : 0.0f;
  s = s < 3.0f * n - 1.0f ? s : 3.0f * n - 1.0f;
  int i = static_cast<int>(s);
  if (i >= g.beams) i -= g.beams;
  if (i >= g.beams) i -= g.beams;
  return i;
}

#if defined(__SSE2__)

// Four lanes of SSE2 for locate_kernel.h.
struct V4 {
  using F = __m128;
  using I = __m128i;
  static constexpr int kWidth = 4;
  static F set1(float v) { return _mm_set1_ps(v); }
  static I set1i(int32_t v) { return _mm_set1_epi32(v); }
  static F load(const float* p) { return _mm_loadu_ps(p); }
  static void store(float* p, F v) { _mm_storeu_ps(p, v); }
  static void storei(int32_t* p, I v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }
  static I loadi(const uint32_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
  static float reduceMax(F a) {
    a = _mm_max_ps(a, _mm_shuffle_ps(a, a, _MM_SHUFFLE(1, 0, 3, 2)));
    a = _mm_max_ps(a, _mm_shuffle_ps(a, a, _MM_SHUFFLE(2, 3, 0, 1)));
    return _mm_cvtss_f32(a);
  }
  static F add(F a, F b) { return _mm_add_ps(a, b); }
  static F sub(F a, F b) { return _mm_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm_mul_ps(a, b); }
  static F div(F a, F b) { return _mm_div_ps(a, b); }
  static F min(F a, F b) { return _mm_min_ps(a, b); }
  static F max(F a, F b) { return _mm_max_ps(a, b); }
  static F sqrt(F a) { return _mm_sqrt_ps(a); }
  static F and_(F a, F b) { return _mm_and_ps(a, b); }
  static F or_(F a, F b) { return _mm_or_ps(a, b); }
  static F andnot(F a, F b) { return _mm_andnot_ps(a, b); }
  static F xor_(F a, F b) { return _mm_xor_ps(a, b); }
  static F cmplt(F a, F b) { return _mm_cmplt_ps(a, b); }
  static F cmpgt(F a, F b) { return _mm_cmpgt_ps(a, b); }
  static F cmpge(F a, F b) { return _mm_cmpge_ps(a, b); }
  static int movemask(F a) { return _mm_movemask_ps(a); }
  static I truncate(F a) { return _mm_cvttps_epi32(a); }
  static F toFloat(I a) { return _mm_cvtepi32_ps(a); }
  static I asInt(F a) { return _mm_castps_si128(a); }
  static I andi(I a, I b) { return _mm_and_si128(a, b); }
  static I ori(I a, I b) { return _mm_or_si128(a, b); }
  static I andnoti(I a, I b) { return _mm_andnot_si128(a, b); }
  static I subi(I a, I b) { return _mm_sub_epi32(a, b); }
  static I cmpgti(I a, I b) { return _mm_cmpgt_epi32(a, b); }
  // Four floats at base + 8 * idx[k] for each lane k, transposed: lane k of
  // o0..o3 holds the four floats of record idx[k].
  static void gather4(const float* base, const int32_t* idx, F& o0, F& o1, F& o2, F& o3) {
    o0 = _mm_loadu_ps(base + 8 * idx[0]);
    o1 = _mm_loadu_ps(base + 8 * idx[1]);
    o2 = _mm_loadu_ps(base + 8 * idx[2]);
    o3 = _mm_loadu_ps(base + 8 * idx[3]);
    _MM_TRANSPOSE4_PS(o0, o1, o2, o3);
  }
  // All eight floats of each lane's record.
  static void gather8(const float* base, const int32_t* idx, F* o) {
    gather4(base, idx, o[0], o[1], o[2], o[3]);
    gather4(base + 4, idx, o[4], o[5], o[6], o[7]);
  }
};

#endif

}  // namespace

#if defined(RADAR_SLAM_AVX2_KERNEL)
// cell_locator_avx2.cpp, built with -mavx2: entered only where the CPU has it.
namespace detail {
size_t locateAvx2(const CellGrid& g, const float* x, const float* y, size_t n, int32_t* cell, float* range,
                  uint32_t* failed);
void densestBinsAvx2(uint32_t* counts, size_t rows, int row_stride, int* best, uint32_t* best_count);
}
#endif

void copyEdges(const SectorLookup& sectors, BeamRecord* records) {
  const float* e = sectors.edges();
  for (int i = 0; i < sectors.sectors(); ++i)
    for (int k = 0; k < 4; ++k) records[i].edge[k] = e[2 * i + k];
}

bool locatorPathAvailable(LocatorPath path) {
  switch (path) {
    case LocatorPath::kFastest:
    case LocatorPath::kScalar:
      return true;
    case LocatorPath::kSse2:
#if defined(__SSE2__)
      return true;
#else
      return false;
#endif
    case LocatorPath::kAvx2:
#if defined(RADAR_SLAM_AVX2_KERNEL)
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
  }
  return false;
}

namespace {
LocatorPath fastestPath() {
  static const LocatorPath fastest = locatorPathAvailable(LocatorPath::kAvx2)   ? LocatorPath::kAvx2
                                     : locatorPathAvailable(LocatorPath::kSse2) ? LocatorPath::kSse2
                                                                                : LocatorPath::kScalar;
  return fastest;
}
}  // namespace

void locateCells(const CellGrid& g, const SectorLookup& sectors, const float* x, const float* y, size_t n,
                 int32_t* cell, float* range, LocatorPath path) {
  if (path == LocatorPath::kFastest) path = fastestPath();
  if (path == LocatorPath::kScalar || !locatorPathAvailable(path)) {
    for (size_t j = 0; j < n; ++j) resolve(g, sectors, x[j], y[j], guess(g, x[j], y[j]), cell[j], range[j]);
    return;
  }
  // Chunks, so that the indices of failed guesses fit a buffer on the stack.
  constexpr size_t kChunk = 512;
  uint32_t failed[kChunk];
  for (size_t begin = 0; begin < n; begin += kChunk) {
    const size_t len = n - begin < kChunk ? n - begin : kChunk;
    const float* cx = x + begin;
    const float* cy = y + begin;
    int32_t* cc = cell + begin;
    float* cr = range + begin;
    size_t n_failed = 0;
#if defined(RADAR_SLAM_AVX2_KERNEL)
    if (path == LocatorPath::kAvx2) n_failed = detail::locateAvx2(g, cx, cy, len, cc, cr, failed);
#endif
#if defined(__SSE2__)
    if (path == LocatorPath::kSse2)
      n_failed = g.sweep ? locateKernel<V4, true>(g, cx, cy, len, cc, cr, failed)
                         : locateKernel<V4, false>(g, cx, cy, len, cc, cr, failed);
#endif
    for (size_t k = 0; k < n_failed; ++k) {
      const size_t i = failed[k];
      resolve(g, sectors, cx[i], cy[i], -1 - cc[i], cc[i], cr[i]);
    }
  }
}

void densestBins(uint32_t* counts, size_t rows, int row_stride, int* best, uint32_t* best_count, LocatorPath path) {
  if (path == LocatorPath::kFastest) path = fastestPath();
#if defined(RADAR_SLAM_AVX2_KERNEL)
  if (path == LocatorPath::kAvx2 && locatorPathAvailable(path))
    return detail::densestBinsAvx2(counts, rows, row_stride, best, best_count);
#endif
#if defined(__SSE2__)
  if (path == LocatorPath::kSse2 || path == LocatorPath::kAvx2)
    return densestBinsKernel<V4>(counts, rows, row_stride, best, best_count);
#endif
  for (size_t r = 0; r < rows; ++r) {
    uint32_t* cnt = counts + r * static_cast<size_t>(row_stride);
    float key[32];
    float top = 0.0f;
    for (int j = 0; j < row_stride; ++j) {
      key[j] = static_cast<float>(static_cast<int32_t>(cnt[j])) * (1.0f / static_cast<float>(2 * j + 1));
      top = key[j] > top ? key[j] : top;
    }
    if (top == 0.0f) {
      best[r] = -1;
      best_count[r] = 0;
      continue;
    }
    const float threshold = top * kCandidateShrink;
    uint32_t candidates = 0;
    for (int j = 0; j < row_stride; ++j) candidates |= (key[j] >= threshold ? 1u : 0u) << j;
    best[r] = exactDensest(cnt, candidates);
    best_count[r] = cnt[best[r]];
    std::fill(cnt, cnt + row_stride, 0u);
  }
}

}  // namespace radar_slam
