// The AVX2 instances of the cell locator's kernels (locate_kernel.h): eight
// detections, or eight bins of a row, at a time. This file alone is built with -mavx2 (no FMA: the
// results stay those of the SSE2 and scalar paths, bit for bit), and
// locateCells enters it only after checking the CPU. Everything but the one
// entry point has internal linkage, so no AVX2 code can stand in for a
// shared inline function elsewhere.
#include <immintrin.h>

#include "radar_slam/ddaf/cell_locator.h"

namespace radar_slam {
namespace {

#include "locate_kernel.h"

struct V8 {
  using F = __m256;
  using I = __m256i;
  static constexpr int kWidth = 8;
  static F set1(float v) { return _mm256_set1_ps(v); }
  static I set1i(int32_t v) { return _mm256_set1_epi32(v); }
  static F load(const float* p) { return _mm256_loadu_ps(p); }
  static void store(float* p, F v) { _mm256_storeu_ps(p, v); }
  static void storei(int32_t* p, I v) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v); }
  static I loadi(const uint32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
  static float reduceMax(F a) {
    __m128 h = _mm_max_ps(_mm256_castps256_ps128(a), _mm256_extractf128_ps(a, 1));
    h = _mm_max_ps(h, _mm_shuffle_ps(h, h, _MM_SHUFFLE(1, 0, 3, 2)));
    h = _mm_max_ps(h, _mm_shuffle_ps(h, h, _MM_SHUFFLE(2, 3, 0, 1)));
    return _mm_cvtss_f32(h);
  }
  static F add(F a, F b) { return _mm256_add_ps(a, b); }
  static F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  static F div(F a, F b) { return _mm256_div_ps(a, b); }
  static F min(F a, F b) { return _mm256_min_ps(a, b); }  // like SSE2: the second operand if either is NaN
  static F max(F a, F b) { return _mm256_max_ps(a, b); }
  static F sqrt(F a) { return _mm256_sqrt_ps(a); }
  static F and_(F a, F b) { return _mm256_and_ps(a, b); }
  static F or_(F a, F b) { return _mm256_or_ps(a, b); }
  static F andnot(F a, F b) { return _mm256_andnot_ps(a, b); }
  static F xor_(F a, F b) { return _mm256_xor_ps(a, b); }
  static F cmplt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }  // ordered: NaN compares false
  static F cmpgt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
  static F cmpge(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
  static int movemask(F a) { return _mm256_movemask_ps(a); }
  static I truncate(F a) { return _mm256_cvttps_epi32(a); }
  static F toFloat(I a) { return _mm256_cvtepi32_ps(a); }
  static I asInt(F a) { return _mm256_castps_si256(a); }
  static I andi(I a, I b) { return _mm256_and_si256(a, b); }
  static I ori(I a, I b) { return _mm256_or_si256(a, b); }
  static I andnoti(I a, I b) { return _mm256_andnot_si256(a, b); }
  static I subi(I a, I b) { return _mm256_sub_epi32(a, b); }
  static I cmpgti(I a, I b) { return _mm256_cmpgt_epi32(a, b); }
  // Four floats at base + 8 * idx[k] for each lane k, transposed (two 4 x 4
  // transposes side by side; no vgather, which is slow on CPUs with the
  // gather-data-sampling mitigation).
  static void gather4(const float* base, const int32_t* idx, F& o0, F& o1, F& o2, F& o3) {
    auto rows = [&](int a, int b) {
      return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(base + 8 * idx[a])),
                                  _mm_loadu_ps(base + 8 * idx[b]), 1);
    };
    const F r0 = rows(0, 4), r1 = rows(1, 5), r2 = rows(2, 6), r3 = rows(3, 7);
    const F t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
    const F t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
    o0 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
    o1 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    o2 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
    o3 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
  }
  // All eight floats of each lane's 32-byte record: one load per lane, an
  // 8 x 8 transpose.
  static void gather8(const float* base, const int32_t* idx, F* o) {
    F r[8];
    for (int k = 0; k < 8; ++k) r[k] = _mm256_loadu_ps(base + 8 * idx[k]);
    F t[8], u[8];
    for (int k = 0; k < 4; ++k) {
      t[2 * k] = _mm256_unpacklo_ps(r[2 * k], r[2 * k + 1]);
      t[2 * k + 1] = _mm256_unpackhi_ps(r[2 * k], r[2 * k + 1]);
    }
    for (int k = 0; k < 2; ++k) {
      u[4 * k + 0] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], _MM_SHUFFLE(1, 0, 1, 0));
      u[4 * k + 1] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], _MM_SHUFFLE(3, 2, 3, 2));
      u[4 * k + 2] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], _MM_SHUFFLE(1, 0, 1, 0));
      u[4 * k + 3] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], _MM_SHUFFLE(3, 2, 3, 2));
    }
    // u[f] holds field f of lanes 0-3 in its low half and field f + 4 in its
    // high half; u[4 + f] the same for lanes 4-7.
    for (int f = 0; f < 4; ++f) {
      o[f] = _mm256_permute2f128_ps(u[f], u[4 + f], 0x20);
      o[f + 4] = _mm256_permute2f128_ps(u[f], u[4 + f], 0x31);
    }
  }
};

}  // namespace

namespace detail {
size_t locateAvx2(const CellGrid& g, const float* x, const float* y, size_t n, int32_t* cell, float* range,
                  uint32_t* failed) {
  return g.sweep ? locateKernel<V8, true>(g, x, y, n, cell, range, failed)
                 : locateKernel<V8, false>(g, x, y, n, cell, range, failed);
}

void densestBinsAvx2(uint32_t* counts, size_t rows, int row_stride, int* best, uint32_t* best_count) {
  densestBinsKernel<V8>(counts, rows, row_stride, best, best_count);
}
}  // namespace detail

}  // namespace radar_slam
