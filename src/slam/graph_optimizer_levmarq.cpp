// The levmarq back end (graph_optimizer.h): the steps of MRPT 2.5.8's
// optimize_graph_spa_levmarq, on a sparse solver that scales.
//
// MRPT's function, as shipped, finds each edge's free-node index by a linear
// walk of the std::set of free nodes (O(edges x nodes) per call: 68 M set
// steps at 4,250 nodes and 16,700 edges) and factorises H + λI with CSparse in
// the nodes' id order; together about 0.5 s per step on the 30-minute drive.
// Here the index is a table, the Jacobians and errors are MRPT's own
// functions (Lie::SE<2>::log, jacob_dDinvP1invP2_de1e2, exp), and H + λI is
// factorised by CHOLMOD (SuiteSparse's supernodal Cholesky, as Ceres and the
// incremental back end use it), its pattern analysed once per call. (Eigen's
// simplicial Cholesky was tried first: half of MRPT's time, still 1 s a step
// at 4,100 nodes, since the laps' closures make the factor dense in places.)
//
// The steps are MRPT's, so the result is its result (test_graph_optimizer:
// the same poses to 1e-9 m on garage graphs, and the same number of accepted
// steps):
//   - error of edge i -> j with mean z: e = log((x_j ⊖ x_i) ⊖ z), Jacobians
//     J_i, J_j at the current poses; g = Σ Jᵀ Λ e, H = Σ Jᵀ Λ J over the
//     edges touching a free node;
//   - stop when |g|∞ ≤ e1 (1e-6);
//   - λ = τ · max diag(H) (τ = 1e-3) at the first step, λ / 10 after each
//     accepted one;
//   - solve (H + λI) δ = g; stop when |δ| < e2 (|x| + e2) (e2 = 1e-6, x: the
//     free poses as [x, y, φ] vectors);
//   - x_k ← x_k ⊕ exp(−δ_k); keep the step when the *unweighted* Σ |e|²
//     falls, else undo it and stop.
// The last rule is MRPT's in effect: after a rejected step its loop builds
// the next H from an empty block map (declared inside the loop), so every
// later factorisation fails and no pose moves again before it gives up.
// `iterations` counts the steps tried (MRPT's num_iters also counts those
// failed factorisations).
#include <mrpt/poses/Lie/SE.h>

#include <suitesparse/cholmod.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "graph_optimizer.h"

namespace radar_slam {
namespace slam {

using mrpt::graphs::TNodeID;
using SE2 = mrpt::poses::Lie::SE<2>;

namespace {

struct Obs {
  const mrpt::poses::CPose2D* mean;
  Eigen::Matrix3d info;
  mrpt::poses::CPose2D *p1, *p2;
  int i1, i2;  // free-node index, -1 when fixed
};

struct Linear {
  std::vector<Eigen::Matrix3d> j1, j2;
  std::vector<Eigen::Vector3d> err;
  double sq = 0.0;  // Σ |e|², unweighted (MRPT's acceptance test)
};

// H + λI (upper triangle) factorised and solved by CHOLMOD; the pattern is
// analysed on the first factorisation and reused (it is the same every step).
class Cholesky {
 public:
  Cholesky() {
    cholmod_start(&c_);
    c_.print = 0;  // a failure is reported by the return value
  }
  ~Cholesky() {
    if (L_) cholmod_free_factor(&L_, &c_);
    cholmod_finish(&c_);
  }
  Cholesky(const Cholesky&) = delete;
  Cholesky& operator=(const Cholesky&) = delete;

  // Entries (row <= col) of an n x n symmetric matrix; false when it is not
  // positive definite (or CHOLMOD fails), else x = A⁻¹ b.
  bool solve(int n, const std::vector<int>& r, const std::vector<int>& col, const std::vector<double>& v,
             const Eigen::VectorXd& b, Eigen::VectorXd* x) {
    cholmod_triplet* T = cholmod_allocate_triplet(n, n, v.size(), 1, CHOLMOD_REAL, &c_);
    if (!T) return false;
    std::copy(r.begin(), r.end(), static_cast<int*>(T->i));
    std::copy(col.begin(), col.end(), static_cast<int*>(T->j));
    std::copy(v.begin(), v.end(), static_cast<double*>(T->x));
    T->nnz = v.size();
    cholmod_sparse* A = cholmod_triplet_to_sparse(T, v.size(), &c_);
    cholmod_free_triplet(&T, &c_);
    if (!A) return false;
    if (!L_) L_ = cholmod_analyze(A, &c_);
    const bool ok = L_ && cholmod_factorize(A, L_, &c_) && c_.status == CHOLMOD_OK && L_->minor == L_->n;
    cholmod_free_sparse(&A, &c_);
    if (!ok) return false;
    cholmod_dense* B = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, &c_);
    if (!B) return false;
    std::copy(b.data(), b.data() + n, static_cast<double*>(B->x));
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, L_, B, &c_);
    cholmod_free_dense(&B, &c_);
    if (!X) return false;
    x->resize(n);
    std::copy(static_cast<double*>(X->x), static_cast<double*>(X->x) + n, x->data());
    cholmod_free_dense(&X, &c_);
    return true;
  }

 private:
  cholmod_common c_;
  cholmod_factor* L_ = nullptr;
};

void linearise(const std::vector<Obs>& obs, Linear* l) {
  l->j1.resize(obs.size());
  l->j2.resize(obs.size());
  l->err.resize(obs.size());
  l->sq = 0.0;
  SE2::matrix_TxT a, b;
  for (size_t k = 0; k < obs.size(); ++k) {
    const Obs& o = obs[k];
    const mrpt::poses::CPose2D d = ((*o.p2) - (*o.p1)) - (*o.mean);
    const auto e = SE2::log(d);
    l->err[k] = Eigen::Vector3d(e[0], e[1], e[2]);
    SE2::jacob_dDinvP1invP2_de1e2(-(*o.mean), *o.p1, *o.p2, a, b);
    l->j1[k] = a.asEigen();
    l->j2[k] = b.asEigen();
  }
  for (const auto& e : l->err) l->sq += e.squaredNorm();
}

}  // namespace

GraphOptimizerResult optimizeGraphLevmarq(Graph2DOpt& g, int max_iterations, const std::set<TNodeID>* free_in) {
  constexpr double kTau = 1e-3, kE1 = 1e-6, kE2 = 1e-6;
  std::vector<TNodeID> free_ids;
  if (free_in)
    free_ids.assign(free_in->begin(), free_in->end());
  else
    for (const auto& n : g.nodes)
      if (n.first != g.root) free_ids.push_back(n.first);
  GraphOptimizerResult r;
  r.free_nodes = free_ids.size();
  if (free_ids.empty() || g.nodes.empty()) return r;
  const TNodeID max_id = std::max(g.nodes.rbegin()->first, free_ids.back());
  std::vector<int> index(size_t(max_id) + 1, -1);
  for (size_t k = 0; k < free_ids.size(); ++k) index[free_ids[k]] = int(k);
  auto indexOf = [&](TNodeID id) { return id <= max_id ? index[id] : -1; };

  std::vector<Obs> obs;
  for (auto& e : g.edges) {
    const int i1 = indexOf(e.first.first), i2 = indexOf(e.first.second);
    if (i1 < 0 && i2 < 0) continue;
    Obs o;
    o.mean = &e.second.mean;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) o.info(a, b) = e.second.cov_inv(a, b);
    o.p1 = &g.nodes.at(e.first.first);
    o.p2 = &g.nodes.at(e.first.second);
    o.i1 = i1, o.i2 = i2;
    obs.push_back(o);
  }
  r.edges = obs.size();
  if (obs.empty()) return r;
  std::vector<mrpt::poses::CPose2D*> pose(free_ids.size());
  for (size_t k = 0; k < free_ids.size(); ++k) pose[k] = &g.nodes.at(free_ids[k]);

  const int n = int(free_ids.size()) * 3;
  Linear lin, trial;
  linearise(obs, &lin);
  auto cost = [&] {
    double c = 0.0;
    for (size_t k = 0; k < obs.size(); ++k) c += lin.err[k].dot(obs[k].info * lin.err[k]);
    return c;
  };
  r.initial_cost = cost();

  // H + λI as entries of its upper triangle, one per scalar of each block
  // (CHOLMOD sums the duplicates), in the same order every step.
  std::vector<int> hr, hc;
  std::vector<double> hv;
  Cholesky chol;
  Eigen::VectorXd grad(n), delta(n);
  std::vector<mrpt::poses::CPose2D> backup(free_ids.size());
  double lambda = 0.0;
  bool first = true;
  for (int iter = 0; iter < max_iterations; ++iter) {
    r.iterations = iter + 1;
    // Every step starts from a new linearisation: a rejected step ends the call.
    grad.setZero();
    hr.clear(), hc.clear(), hv.clear();
    auto block = [&](int bi, int bj, const Eigen::Matrix3d& m) {  // bi <= bj; upper triangle only
      for (int x = 0; x < 3; ++x)
        for (int y = 0; y < 3; ++y)
          if (bi != bj || x <= y) hr.push_back(bi * 3 + x), hc.push_back(bj * 3 + y), hv.push_back(m(x, y));
    };
    for (size_t k = 0; k < obs.size(); ++k) {
      const Obs& o = obs[k];
      const Eigen::Matrix3d a = lin.j1[k].transpose() * o.info, b = lin.j2[k].transpose() * o.info;
      if (o.i1 >= 0) {
        grad.segment<3>(o.i1 * 3) += a * lin.err[k];
        block(o.i1, o.i1, a * lin.j1[k]);
      }
      if (o.i2 >= 0) {
        grad.segment<3>(o.i2 * 3) += b * lin.err[k];
        block(o.i2, o.i2, b * lin.j2[k]);
      }
      if (o.i1 >= 0 && o.i2 >= 0) {
        const Eigen::Matrix3d m = a * lin.j2[k];  // the (i1, i2) block
        if (o.i1 < o.i2)
          block(o.i1, o.i2, m);
        else
          block(o.i2, o.i1, m.transpose());
      }
    }
    if (grad.lpNorm<Eigen::Infinity>() <= kE1) break;
    if (first) {
      std::vector<double> diag(size_t(n), 0.0);
      for (size_t e = 0; e < hv.size(); ++e)
        if (hr[e] == hc[e]) diag[size_t(hr[e])] += hv[e];
      lambda = kTau * *std::max_element(diag.begin(), diag.end());
      first = false;
    } else {
      lambda *= 0.1;
    }
    lambda = std::max(lambda, 1e-200);
    for (int d = 0; d < n; ++d) hr.push_back(d), hc.push_back(d), hv.push_back(lambda);
    if (!chol.solve(n, hr, hc, hv, grad, &delta)) break;  // MRPT: no pose moves after this
    double x_norm = 0.0;
    for (const auto* p : pose) x_norm += p->x() * p->x() + p->y() * p->y() + p->phi() * p->phi();
    x_norm = std::sqrt(x_norm);
    if (!(delta.norm() >= kE2 * (x_norm + kE2))) break;
    for (size_t k = 0; k < pose.size(); ++k) {
      backup[k] = *pose[k];
      SE2::tangent_vector inc;
      for (int d = 0; d < 3; ++d) inc[d] = -delta[int(k) * 3 + d];
      *pose[k] = *pose[k] + SE2::exp(inc);
    }
    linearise(obs, &trial);
    if (trial.sq < lin.sq) {
      std::swap(lin, trial);
    } else {
      for (size_t k = 0; k < pose.size(); ++k) *pose[k] = backup[k];
      break;  // MRPT: no pose moves after a rejected step
    }
  }
  r.final_cost = cost();
  return r;
}

}  // namespace slam
}  // namespace radar_slam
