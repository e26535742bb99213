#include "radar_slam/ddaf/cell_locator.h"

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

namespace radar_slam {

namespace {

constexpr float kPiF = 3.14159265358979f;
constexpr float kHalfPiF = 1.57079632679490f;
// atan on [0, 1] to 1e-5 rad (Abramowitz & Stegun 4.4.49): only the guess uses it.
constexpr float kA1 = 0.9998660f, kA3 = -0.3302995f, kA5 = 0.1801410f, kA7 = -0.0851330f, kA9 = 0.0208351f;

// The exact part, shared by every path: the detection in the frame of beam
// `sec` must lie in sector `sec`; if not, look the sector up there and move to
// that beam's frame, at most twice (then a detection oscillating on an edge
// stays in the beam it was last expressed at). Instant mode: one frame, one lookup.
inline void resolve(const CellGrid& g, const SectorLookup& sl, float x, float y, int sec, int32_t& cell,
                    float& range) {
  const BeamFrame* f = &g.frames[g.sweep ? sec : 0];
  float bx = f->toX(x, y), by = f->toY(x, y);
  for (int tries = 0; tries < 2 && !sl.contains(sec, bx, by); ++tries) {
    sec = sl.sector(bx, by);
    if (!g.sweep) break;
    f = &g.frames[sec];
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
  const BeamFrame& m = g.frames[g.sweep ? g.mid : 0];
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
  const float u = a + kPiF;                                      // from -pi, in [0, 2 pi]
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

inline __m128 madd(__m128 a, __m128 b, __m128 c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }

// Four detections: the guess as above, then the verification with the
// guessed beams' frames and edges (gathered and transposed); lanes that fail
// go through resolve().
template <bool kSweep>
void locateSse2(const CellGrid& g, const SectorLookup& sl, const float* x, const float* y, size_t n,
                int32_t* cell, float* range) {
  const BeamFrame& m = g.frames[kSweep ? g.mid : 0];
  const __m128 mc = _mm_set1_ps(m.c), ms = _mm_set1_ps(m.s), mns = _mm_set1_ps(-m.s);
  const __m128 me = _mm_set1_ps(m.e), mf = _mm_set1_ps(m.f);
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), sign = _mm_set1_ps(-0.0f);
  const __m128 pi = _mm_set1_ps(kPiF), half_pi = _mm_set1_ps(kHalfPiF);
  const __m128 a1 = _mm_set1_ps(kA1), a3 = _mm_set1_ps(kA3), a5 = _mm_set1_ps(kA5), a7 = _mm_set1_ps(kA7),
               a9 = _mm_set1_ps(kA9);
  const __m128 vx = _mm_set1_ps(g.vx), vy = _mm_set1_ps(g.vy), yaw_step = _mm_set1_ps(g.yaw_step);
  const float nf = static_cast<float>(g.beams);
  const __m128 beams = _mm_set1_ps(nf), inv_alpha = _mm_set1_ps(nf / (2.0f * kPiF)),
               mid = _mm_set1_ps(static_cast<float>(g.mid)), top = _mm_set1_ps(3.0f * nf - 1.0f);
  const __m128i beams_i = _mm_set1_epi32(g.beams - 1);  // compare "greater than beams - 1"
  const __m128i beams_n = _mm_set1_epi32(g.beams);
  const __m128 min_r2 = _mm_set1_ps(g.min_r2), max_r2 = _mm_set1_ps(g.max_r2), inv_bin = _mm_set1_ps(g.inv_bin),
               last_bin = _mm_set1_ps(static_cast<float>(g.bins - 1)),
               stride = _mm_set1_ps(static_cast<float>(g.row_stride));
  const __m128i outside = _mm_set1_epi32(g.outside());
  const float* edges = sl.edges();
  const BeamFrame* frames = g.frames;

  for (size_t j = 0; j < n; j += 4) {
    const __m128 px = _mm_loadu_ps(x + j), py = _mm_loadu_ps(y + j);
    // The guess: bearing in the mid-scan frame, moved to the guessed beam.
    const __m128 gxx = _mm_add_ps(_mm_add_ps(_mm_mul_ps(mc, px), _mm_mul_ps(ms, py)), me);
    const __m128 gyy = _mm_add_ps(_mm_add_ps(_mm_mul_ps(mns, px), _mm_mul_ps(mc, py)), mf);
    const __m128 ax = _mm_andnot_ps(sign, gxx), ay = _mm_andnot_ps(sign, gyy);
    const __m128 lo = _mm_min_ps(ax, ay), hi = _mm_max_ps(ax, ay);
    const __m128 r2g = _mm_add_ps(_mm_mul_ps(gxx, gxx), _mm_mul_ps(gyy, gyy));
    const __m128 q = _mm_div_ps(one, _mm_mul_ps(hi, r2g));
    const __m128 t = _mm_mul_ps(_mm_mul_ps(lo, r2g), q), inv_r2 = _mm_mul_ps(hi, q);
    const __m128 t2 = _mm_mul_ps(t, t);
    __m128 a = _mm_mul_ps(t, madd(t2, madd(t2, madd(t2, madd(t2, a9, a7), a5), a3), a1));
    const __m128 swap = _mm_cmpgt_ps(ay, ax);
    a = _mm_or_ps(_mm_and_ps(swap, _mm_sub_ps(half_pi, a)), _mm_andnot_ps(swap, a));
    const __m128 xneg = _mm_cmplt_ps(gxx, zero);
    a = _mm_or_ps(_mm_and_ps(xneg, _mm_sub_ps(pi, a)), _mm_andnot_ps(xneg, a));
    a = _mm_xor_ps(a, _mm_and_ps(_mm_cmplt_ps(gyy, zero), sign));
    const __m128 rate =
        _mm_sub_ps(_mm_mul_ps(_mm_sub_ps(_mm_mul_ps(gyy, vx), _mm_mul_ps(gxx, vy)), inv_r2), yaw_step);
    const __m128 u = _mm_add_ps(a, pi);
    const __m128 s0 = _mm_cvtepi32_ps(_mm_cvttps_epi32(_mm_mul_ps(u, inv_alpha)));
    __m128 s = _mm_add_ps(_mm_mul_ps(_mm_add_ps(u, _mm_mul_ps(rate, _mm_sub_ps(s0, mid))), inv_alpha), beams);
    s = _mm_min_ps(_mm_max_ps(s, zero), top);  // max first: a NaN becomes 0
    __m128i si = _mm_cvttps_epi32(s);
    si = _mm_sub_epi32(si, _mm_and_si128(_mm_cmpgt_epi32(si, beams_i), beams_n));
    si = _mm_sub_epi32(si, _mm_and_si128(_mm_cmpgt_epi32(si, beams_i), beams_n));
    alignas(16) int32_t sec[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(sec), si);

    // The verification, exact: the frames and edges of the guessed sectors.
    __m128 bx = gxx, by = gyy;
    if (kSweep) {
      __m128 c = _mm_loadu_ps(&frames[sec[0]].c), sn = _mm_loadu_ps(&frames[sec[1]].c),
             e = _mm_loadu_ps(&frames[sec[2]].c), f = _mm_loadu_ps(&frames[sec[3]].c);
      _MM_TRANSPOSE4_PS(c, sn, e, f);
      bx = _mm_add_ps(_mm_add_ps(_mm_mul_ps(c, px), _mm_mul_ps(sn, py)), e);
      by = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_xor_ps(sn, sign), px), _mm_mul_ps(c, py)), f);
    }
    __m128 lc = _mm_loadu_ps(edges + 2 * sec[0]), ls = _mm_loadu_ps(edges + 2 * sec[1]),
           hc = _mm_loadu_ps(edges + 2 * sec[2]), hs = _mm_loadu_ps(edges + 2 * sec[3]);
    _MM_TRANSPOSE4_PS(lc, ls, hc, hs);
    const __m128 inside = _mm_and_ps(_mm_cmpge_ps(_mm_sub_ps(_mm_mul_ps(lc, by), _mm_mul_ps(ls, bx)), zero),
                                     _mm_cmplt_ps(_mm_sub_ps(_mm_mul_ps(hc, by), _mm_mul_ps(hs, bx)), zero));
    const __m128 r2 = _mm_add_ps(_mm_mul_ps(bx, bx), _mm_mul_ps(by, by));
    const __m128 in_range = _mm_and_ps(_mm_cmpge_ps(r2, min_r2), _mm_cmplt_ps(r2, max_r2));
    const __m128 r = _mm_sqrt_ps(r2);
    const __m128 bin = _mm_cvtepi32_ps(_mm_cvttps_epi32(_mm_min_ps(_mm_mul_ps(r, inv_bin), last_bin)));
    const __m128i c = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(_mm_cvtepi32_ps(si), stride), bin));
    const __m128i keep = _mm_castps_si128(in_range);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(cell + j),
                     _mm_or_si128(_mm_and_si128(keep, c), _mm_andnot_si128(keep, outside)));
    _mm_storeu_ps(range + j, _mm_and_ps(in_range, r));
    int wrong = _mm_movemask_ps(inside) ^ 0xF;
    while (wrong) {
      const int lane = __builtin_ctz(static_cast<unsigned>(wrong));
      wrong &= wrong - 1;
      const size_t k = j + static_cast<size_t>(lane);
      if (k < n) resolve(g, sl, x[k], y[k], sec[lane], cell[k], range[k]);
    }
  }
}

#endif

}  // namespace

void locateCells(const CellGrid& g, const SectorLookup& sectors, const float* x, const float* y, size_t n,
                 int32_t* cell, float* range) {
#if defined(__SSE2__)
  g.sweep ? locateSse2<true>(g, sectors, x, y, n, cell, range) : locateSse2<false>(g, sectors, x, y, n, cell, range);
#else
  locateCellsScalar(g, sectors, x, y, n, cell, range);
#endif
}

void locateCellsScalar(const CellGrid& g, const SectorLookup& sectors, const float* x, const float* y, size_t n,
                       int32_t* cell, float* range) {
  for (size_t j = 0; j < n; ++j) resolve(g, sectors, x[j], y[j], guess(g, x[j], y[j]), cell[j], range[j]);
}

}  // namespace radar_slam
