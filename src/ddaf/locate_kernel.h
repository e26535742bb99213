// The vector kernels of locateCells and densestBins (cell_locator.cpp),
// written once over a SIMD width: V provides the float/int vector type of W lanes and a dozen
// operations. Included, inside an anonymous namespace, by
// cell_locator.cpp (SSE2, W = 4) and cell_locator_avx2.cpp (AVX2, W = 8,
// a file built with -mavx2 and entered only after a CPU check). Every
// operation is an IEEE one (no FMA, no reciprocal estimate), so all widths
// give the scalar reference's results bit for bit. Lanes whose guess fails
// verification are not resolved here: their index is appended to `failed`
// and their cell is -1 - guess, for the caller's scalar retry.
//
// Two passes, guesses then verification, rather than one: in one pass each
// group is a single ~120-cycle dependency chain (division, polynomial,
// then loads indexed by its result) too long for out-of-order execution to
// overlap more than one or two groups, and the indices went through a
// vector store read back lane by lane. Split, each pass has short chains
// and the second reads the indices from memory: the locator takes about
// half the time for the same number of instructions.
#pragma once

constexpr float kPiF = 3.14159265358979f;
constexpr float kHalfPiF = 1.57079632679490f;
// atan on [0, 1] to 1e-5 rad (Abramowitz & Stegun 4.4.49): only the guess uses it.
constexpr float kA1 = 0.9998660f, kA3 = -0.3302995f, kA5 = 0.1801410f, kA7 = -0.0851330f, kA9 = 0.0208351f;

template <class V>
inline typename V::F select(typename V::F mask, typename V::F a, typename V::F b) {
  return V::or_(V::and_(mask, a), V::andnot(mask, b));
}

template <class V, bool kSweep>
inline size_t locateKernel(const CellGrid& g, const float* x, const float* y, size_t n, int32_t* cell, float* range,
                           uint32_t* failed) {
  using F = typename V::F;
  using I = typename V::I;
  constexpr int W = V::kWidth;
  const BeamFrame& m = g.records[kSweep ? g.mid : 0].frame;
  const F mc = V::set1(m.c), ms = V::set1(m.s), mns = V::set1(-m.s), me = V::set1(m.e), mf = V::set1(m.f);
  const F zero = V::set1(0.0f), one = V::set1(1.0f), sign = V::set1(-0.0f);
  const F pi = V::set1(kPiF), half_pi = V::set1(kHalfPiF);
  const F a1 = V::set1(kA1), a3 = V::set1(kA3), a5 = V::set1(kA5), a7 = V::set1(kA7), a9 = V::set1(kA9);
  const F vx = V::set1(g.vx), vy = V::set1(g.vy), yaw_step = V::set1(g.yaw_step);
  const float nf = static_cast<float>(g.beams);
  const F beams = V::set1(nf), inv_alpha = V::set1(nf / (2.0f * kPiF)), mid = V::set1(static_cast<float>(g.mid)),
          top = V::set1(3.0f * nf - 1.0f);
  const I beams_m1 = V::set1i(g.beams - 1), beams_i = V::set1i(g.beams);
  const F min_r2 = V::set1(g.min_r2), max_r2 = V::set1(g.max_r2), inv_bin = V::set1(g.inv_bin),
          last_bin = V::set1(static_cast<float>(g.bins - 1)), stride = V::set1(static_cast<float>(g.row_stride));
  const I outside = V::set1i(g.outside());
  size_t n_failed = 0;

  // Pass 1, the guesses, into `cell`: short dependency chains, no loads but x and y.
  for (size_t j = 0; j < n; j += W) {
    const F px = V::load(x + j), py = V::load(y + j);
    // The bearing in the mid-scan frame, moved to the beam it predicts.
    const F gx = V::add(V::add(V::mul(mc, px), V::mul(ms, py)), me);
    const F gy = V::add(V::add(V::mul(mns, px), V::mul(mc, py)), mf);
    const F ax = V::andnot(sign, gx), ay = V::andnot(sign, gy);
    const F lo = V::min(ax, ay), hi = V::max(ax, ay);
    const F r2g = V::add(V::mul(gx, gx), V::mul(gy, gy));
    const F q = V::div(one, V::mul(hi, r2g));  // one division for both tan and 1 / r^2
    const F t = V::mul(V::mul(lo, r2g), q), inv_r2 = V::mul(hi, q);
    const F t2 = V::mul(t, t);
    F a = V::mul(t, V::add(V::mul(t2, V::add(V::mul(t2, V::add(V::mul(t2, V::add(V::mul(t2, a9), a7)), a5)), a3)), a1));
    a = select<V>(V::cmpgt(ay, ax), V::sub(half_pi, a), a);
    a = select<V>(V::cmplt(gx, zero), V::sub(pi, a), a);
    a = V::xor_(a, V::and_(V::cmplt(gy, zero), sign));
    const F rate = V::sub(V::mul(V::sub(V::mul(gy, vx), V::mul(gx, vy)), inv_r2), yaw_step);
    const F u = V::add(a, pi);
    const F s0 = V::toFloat(V::truncate(V::mul(u, inv_alpha)));
    F s = V::add(V::mul(V::add(u, V::mul(rate, V::sub(s0, mid))), inv_alpha), beams);
    s = V::min(V::max(s, zero), top);  // max first: a NaN (a detection at the vehicle) becomes 0
    I si = V::truncate(s);
    si = V::subi(si, V::andi(V::cmpgti(si, beams_m1), beams_i));
    si = V::subi(si, V::andi(V::cmpgti(si, beams_m1), beams_i));
    V::storei(cell + j, si);
  }

  // Pass 2, the verification, exact: the frames and edges of the guessed
  // sectors (read back from `cell`), then the cell and range.
  const BeamFrame& f0 = g.records[0].frame;  // instant: every beam's frame
  const F c0 = V::set1(f0.c), s0f = V::set1(f0.s), ns0 = V::set1(-f0.s), e0 = V::set1(f0.e), h0 = V::set1(f0.f);
  for (size_t j = 0; j < n; j += W) {
    const F px = V::load(x + j), py = V::load(y + j);
    const int32_t* sec = cell + j;
    const I si = V::loadi(reinterpret_cast<const uint32_t*>(sec));
    F bx, by;
    F rec[8];  // c, s, e, f, then the edges: lower cos, sin, upper cos, sin
    if (kSweep) {
      V::gather8(&g.records[0].frame.c, sec, rec);
      bx = V::add(V::add(V::mul(rec[0], px), V::mul(rec[1], py)), rec[2]);
      by = V::add(V::add(V::mul(V::xor_(rec[1], sign), px), V::mul(rec[0], py)), rec[3]);
    } else {
      V::gather4(&g.records[0].edge[0], sec, rec[4], rec[5], rec[6], rec[7]);
      bx = V::add(V::add(V::mul(c0, px), V::mul(s0f, py)), e0);
      by = V::add(V::add(V::mul(ns0, px), V::mul(c0, py)), h0);
    }
    const F lc = rec[4], ls = rec[5], hc = rec[6], hs = rec[7];
    const F inside = V::and_(V::cmpge(V::sub(V::mul(lc, by), V::mul(ls, bx)), zero),
                             V::cmplt(V::sub(V::mul(hc, by), V::mul(hs, bx)), zero));
    const F r2 = V::add(V::mul(bx, bx), V::mul(by, by));
    const F in_range = V::and_(V::cmpge(r2, min_r2), V::cmplt(r2, max_r2));
    const F r = V::sqrt(r2);
    const F bin = V::toFloat(V::truncate(V::min(V::mul(r, inv_bin), last_bin)));
    const I c = V::truncate(V::add(V::mul(V::toFloat(si), stride), bin));
    const I keep = V::asInt(in_range);
    unsigned wrong = static_cast<unsigned>(V::movemask(inside)) ^ ((1u << W) - 1u);
    alignas(32) int32_t guessed[W];
    if (wrong) V::storei(guessed, si);  // rare: kept for the retry
    V::storei(cell + j, V::ori(V::andi(keep, c), V::andnoti(keep, outside)));
    V::store(range + j, V::and_(in_range, r));
    while (wrong) {
      const unsigned lane = static_cast<unsigned>(__builtin_ctz(wrong));
      wrong &= wrong - 1;
      const size_t k = j + lane;
      if (k >= n) break;
      cell[k] = -1 - guessed[lane];
      failed[n_failed++] = static_cast<uint32_t>(k);
    }
  }
  return n_failed;
}

// The exact decision among the candidate bins of a row (a bit mask): the
// highest count / (2j + 1) by integer cross products; ties: the nearer bin.
inline int exactDensest(const uint32_t* cnt, uint32_t candidates) {
  int best = __builtin_ctz(candidates);
  candidates &= candidates - 1;
  while (candidates) {
    const int j = __builtin_ctz(candidates);
    candidates &= candidates - 1;
    if (static_cast<uint64_t>(cnt[j]) * static_cast<uint64_t>(2 * best + 1) >
        static_cast<uint64_t>(cnt[best]) * static_cast<uint64_t>(2 * j + 1))
      best = j;
  }
  return best;
}

// 1 - 2^-20: float densities within this factor of a row's largest are candidates.
constexpr float kCandidateShrink = 1.0f - 1.0f / 1048576.0f;

template <class V>
inline void densestBinsKernel(uint32_t* counts, size_t rows, int stride, int* best, uint32_t* best_count) {
  using F = typename V::F;
  constexpr int W = V::kWidth;
  alignas(32) float w[32];
  for (int j = 0; j < 32; ++j) w[j] = 1.0f / static_cast<float>(2 * j + 1);
  const int groups = stride / W;
  for (size_t r = 0; r < rows; ++r) {
    uint32_t* cnt = counts + r * static_cast<size_t>(stride);
    F key[32 / W];
    F top = V::set1(0.0f);
    for (int k = 0; k < groups; ++k) {
      key[k] = V::mul(V::toFloat(V::loadi(cnt + k * W)), V::load(w + k * W));
      top = V::max(top, key[k]);
    }
    const float m = V::reduceMax(top);
    if (m == 0.0f) {  // an empty row: nothing to choose, nothing to clear
      best[r] = -1;
      best_count[r] = 0;
      continue;
    }
    const F threshold = V::set1(m * kCandidateShrink);
    uint32_t candidates = 0;
    for (int k = 0; k < groups; ++k)
      candidates |= static_cast<uint32_t>(V::movemask(V::cmpge(key[k], threshold))) << (k * W);
    const int b = exactDensest(cnt, candidates);
    best[r] = b;
    best_count[r] = cnt[b];
    for (int k = 0; k < groups; ++k) V::storei(reinterpret_cast<int32_t*>(cnt + k * W), V::set1i(0));
  }
}
