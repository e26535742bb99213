// IncrementalGraphOptimizer (graph_optimizer.h): the whole graph, root fixed,
// with the sparse Cholesky factor of its Gauss-Newton matrix kept between
// calls.
//
//   * First call, or when an edge went away or changed, the root changed, or
//     a step failed: Ceres from the current poses (optimizeGraphCeres), then
//     the factor M = L Lᵀ of Jᵀ J at its optimum (CHOLMOD: fill-reducing
//     ordering, supernodal), sized for spare nodes (a unit diagonal there).
//   * Later calls, when the graph only grew: the new edges' Jacobians at the
//     current poses, stacked as C, make M + Cᵀ C, applied by the
//     Sherman-Morrison-Woodbury identity with W = M⁻¹ Cᵀ (the factor itself is
//     not touched); a new node takes a spare slot. Then Gauss-Newton, each
//     step solved by conjugate gradients on the exact normal equations at the
//     current poses, preconditioned by M + Cᵀ C. The kept factor only steers
//     the iteration; the gradient and the matrix products are exact, so it
//     stops where Ceres does (∇ = 0 of the same cost), only sooner.
//   * When the new edges since the factor exceed max_pending_edges (W grows
//     with them), new nodes run out of spare slots, or the factor has gone
//     stale (conjugate gradients needing many iterations), a new factor is
//     taken at the current poses.
#include <suitesparse/cholmod.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "graph_optimizer.h"
#include "graph_optimizer_edge.h"

namespace radar_slam {
namespace slam {

using mrpt::graphs::TNodeID;

namespace {

constexpr size_t kMaxPendingEdges = 24;  // 72 columns of W: beyond, a new factor is cheaper

// An edge as the last call saw it (plain numbers, to compare), and its slots.
struct KeptEdge {
  std::pair<TNodeID, TNodeID> ends;
  double z[3], info[9];
  int sa = -1, sb = -1;
};

KeptEdge kept(const Graph2DOpt::edges_map_t::value_type& e) {
  KeptEdge k;
  k.ends = e.first;
  k.z[0] = e.second.mean.x();
  k.z[1] = e.second.mean.y();
  k.z[2] = e.second.mean.phi();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) k.info[3 * r + c] = e.second.cov_inv(r, c);
  return k;
}

bool sameEdge(const KeptEdge& a, const Graph2DOpt::edges_map_t::value_type& b) {
  if (a.ends != b.first) return false;
  const auto& q = b.second;
  if (a.z[0] != q.mean.x() || a.z[1] != q.mean.y() || a.z[2] != q.mean.phi()) return false;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (a.info[3 * r + c] != q.cov_inv(r, c)) return false;
  return true;
}

// Whether `now` holds every edge of `before` unchanged (multimaps in key
// order; insertEdge appends within a key); then, per edge of `now`, its
// index in `before` or -1 (new, also listed in `added`).
bool onlyGrew(const std::vector<KeptEdge>& before, const Graph2DOpt::edges_map_t& now, std::vector<long>& from,
              std::vector<const Graph2DOpt::edges_map_t::value_type*>& added) {
  added.clear();
  from.clear();
  from.reserve(now.size());
  size_t i = 0;
  for (auto j = now.begin(); j != now.end(); ++j) {
    if (i < before.size() && sameEdge(before[i], *j)) {
      from.push_back(long(i++));
      continue;
    }
    if (i < before.size() && before[i].ends < j->first) return false;  // an edge of before is gone
    from.push_back(-1);
    added.push_back(&*j);
  }
  return i == before.size();
}

struct Lin {  // one edge linearised: whitened residual, Jacobians (row-major), slots (-1: the root)
  int a, b;
  double r[3], Ja[9], Jb[9];
};

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

struct IncrementalGraphOptimizer::Impl {
  cholmod_common c;
  cholmod_factor* L = nullptr;
  std::unordered_map<TNodeID, int> slot;  // node (not the root) -> slot
  std::vector<TNodeID> slot_node;         // slot -> node
  int capacity = 0;                       // slots in the factor
  TNodeID root = mrpt::graphs::INVALID_NODEID;
  std::vector<KeptEdge> edges;            // as the last call left them, in g.edges's order
  std::vector<EdgeResidual> residuals;    // per edge of `edges`
  // The low-rank part: edges added since the factor, linearised when added.
  std::vector<Lin> pending;
  Eigen::MatrixXd W;                      // M⁻¹ Cᵀ, n x 3·pending
  Eigen::LDLT<Eigen::MatrixXd> S;         // I + C W
  IncrementalStats stats;

  Impl() { start(); }
  Impl(const Impl& o)
      : slot(o.slot), slot_node(o.slot_node), capacity(o.capacity), root(o.root), edges(o.edges),
        residuals(o.residuals), pending(o.pending), W(o.W), stats(o.stats) {
    start();
    // S is computed only with edges pending; a default-constructed LDLT leaves
    // its status uninitialised, so copying it is a load of an invalid enum (UBSan).
    if (!o.pending.empty()) S = o.S;
    if (o.L) L = cholmod_copy_factor(o.L, &c);
  }
  ~Impl() {
    drop();
    cholmod_finish(&c);
  }
  void start() {
    cholmod_start(&c);
    c.print = 0;  // failures are reported by status, not printed
  }
  void drop() {
    if (L) cholmod_free_factor(&L, &c);
    L = nullptr;
    pending.clear();
    W.resize(0, 0);
  }
  int n() const { return 3 * capacity; }
  int slotOf(TNodeID id) const { return id == root ? -1 : slot.at(id); }

  // The kept edges from g, with their slots (every node has one).
  void keepEdges(const Graph2DOpt& g) {
    edges.clear();
    residuals.clear();
    edges.reserve(g.edges.size());
    residuals.reserve(g.edges.size());
    for (const auto& e : g.edges) {
      edges.push_back(kept(e));
      edges.back().sa = slotOf(e.first.first);
      edges.back().sb = slotOf(e.first.second);
      residuals.emplace_back(e.second);
    }
  }

  // The same after onlyGrew(): the old edges' entries reused, the new ones made.
  void regrowEdges(const Graph2DOpt& g, const std::vector<long>& from) {
    std::vector<KeptEdge> e2;
    std::vector<EdgeResidual> r2;
    e2.reserve(g.edges.size());
    r2.reserve(g.edges.size());
    size_t k = 0;
    for (const auto& e : g.edges) {
      const long i = from[k++];
      if (i >= 0) {
        e2.push_back(edges[size_t(i)]);
        r2.push_back(residuals[size_t(i)]);
        continue;
      }
      e2.push_back(kept(e));
      e2.back().sa = slotOf(e.first.first);
      e2.back().sb = slotOf(e.first.second);
      r2.emplace_back(e.second);
    }
    edges.swap(e2);
    residuals.swap(r2);
  }

  // Every edge linearised at the poses x (3 per slot) and the root's; the cost Σ rᵀr.
  double linearise(const std::vector<double>& x, const double* root_pose, std::vector<Lin>& lin,
                   std::vector<double>& grad) const {
    lin.resize(residuals.size());
    grad.assign(x.size(), 0.0);
    double cost = 0.0;
    for (size_t k = 0; k < residuals.size(); ++k) {
      Lin& l = lin[k];
      l.a = edges[k].sa;
      l.b = edges[k].sb;
      residuals[k].evaluate(l.a < 0 ? root_pose : &x[3 * l.a], l.b < 0 ? root_pose : &x[3 * l.b], l.r, l.Ja, l.Jb);
      cost += l.r[0] * l.r[0] + l.r[1] * l.r[1] + l.r[2] * l.r[2];
      for (int j = 0; j < 3; ++j) {
        if (l.a >= 0) grad[3 * l.a + j] += l.Ja[j] * l.r[0] + l.Ja[3 + j] * l.r[1] + l.Ja[6 + j] * l.r[2];
        if (l.b >= 0) grad[3 * l.b + j] += l.Jb[j] * l.r[0] + l.Jb[3 + j] * l.r[1] + l.Jb[6 + j] * l.r[2];
      }
    }
    return cost;
  }

  static void applyJ(const Lin& l, const double* v, double* u) {  // u = [Ja Jb] v
    for (int i = 0; i < 3; ++i) {
      u[i] = 0;
      for (int j = 0; j < 3; ++j) {
        if (l.a >= 0) u[i] += l.Ja[3 * i + j] * v[3 * l.a + j];
        if (l.b >= 0) u[i] += l.Jb[3 * i + j] * v[3 * l.b + j];
      }
    }
  }
  static void applyJt(const Lin& l, const double* u, double* y) {  // y += [Ja Jb]ᵀ u
    for (int j = 0; j < 3; ++j) {
      if (l.a >= 0) y[3 * l.a + j] += l.Ja[j] * u[0] + l.Ja[3 + j] * u[1] + l.Ja[6 + j] * u[2];
      if (l.b >= 0) y[3 * l.b + j] += l.Jb[j] * u[0] + l.Jb[3 + j] * u[1] + l.Jb[6 + j] * u[2];
    }
  }

  // y = Jᵀ J v, the Gauss-Newton matrix of the linearisation, never formed.
  static void multiply(const std::vector<Lin>& lin, const std::vector<double>& v, std::vector<double>& y) {
    y.assign(v.size(), 0.0);
    for (const Lin& l : lin) {
      double u[3];
      applyJ(l, v.data(), u);
      applyJt(l, u, y.data());
    }
  }

  // X = M⁻¹ B for k right-hand sides (column-major n x k).
  bool solveFactor(const double* B, int k, double* X) {
    cholmod_dense* b = cholmod_allocate_dense(n(), k, n(), CHOLMOD_REAL, &c);
    if (!b) return false;
    std::copy(B, B + size_t(n()) * k, static_cast<double*>(b->x));
    cholmod_dense* x = cholmod_solve(CHOLMOD_A, L, b, &c);
    cholmod_free_dense(&b, &c);
    if (!x) return false;
    const double* xs = static_cast<const double*>(x->x);
    std::copy(xs, xs + size_t(n()) * k, X);
    cholmod_free_dense(&x, &c);
    return true;
  }

  // z = (M + Cᵀ C)⁻¹ r = y − W S⁻¹ C y, y = M⁻¹ r; slots without a node stay 0.
  // solved: M⁻¹ r when already at hand.
  bool precondition(const std::vector<double>& r, std::vector<double>& z, const std::vector<double>* solved = nullptr) {
    z.resize(r.size());
    if (solved)
      z = *solved;
    else if (!solveFactor(r.data(), 1, z.data()))
      return false;
    if (!pending.empty()) {
      Eigen::VectorXd t(3 * pending.size());
      for (size_t e = 0; e < pending.size(); ++e) applyJ(pending[e], z.data(), &t[3 * e]);
      const Eigen::VectorXd u = S.solve(t);
      Eigen::Map<Eigen::VectorXd>(z.data(), z.size()) -= W * u;
    }
    std::fill(z.begin() + 3 * long(slot_node.size()), z.end(), 0.0);
    return std::all_of(z.begin(), z.end(), [](double v) { return std::isfinite(v); });
  }

  // Appends edges to the low-rank part: W's new columns, S again. With them,
  // in the same solve (one pass over the factor for all right-hand sides),
  // extra_solved = M⁻¹ extra; left empty when there is no edge to add.
  bool addPending(const std::vector<Lin>& add, const std::vector<double>& extra, std::vector<double>& extra_solved) {
    extra_solved.clear();
    if (add.empty()) return true;
    const int k0 = int(W.cols()), k = 3 * int(add.size());
    Eigen::MatrixXd Ct = Eigen::MatrixXd::Zero(n(), k + 1);  // the new columns of Cᵀ, then extra
    for (size_t e = 0; e < add.size(); ++e)
      for (int i = 0; i < 3; ++i) {
        const Lin& l = add[e];
        for (int j = 0; j < 3; ++j) {
          if (l.a >= 0) Ct(3 * l.a + j, 3 * e + i) = l.Ja[3 * i + j];
          if (l.b >= 0) Ct(3 * l.b + j, 3 * e + i) = l.Jb[3 * i + j];
        }
      }
    Ct.col(k) = Eigen::Map<const Eigen::VectorXd>(extra.data(), n());
    Eigen::MatrixXd Wn(n(), k + 1);
    if (!solveFactor(Ct.data(), k + 1, Wn.data()) || !Wn.allFinite()) return false;
    extra_solved.assign(Wn.col(k).data(), Wn.col(k).data() + n());
    W.conservativeResize(n(), k0 + k);
    W.rightCols(k) = Wn.leftCols(k);
    pending.insert(pending.end(), add.begin(), add.end());
    Eigen::MatrixXd CW(3 * pending.size(), W.cols());
    for (long col = 0; col < W.cols(); ++col)
      for (size_t e = 0; e < pending.size(); ++e) applyJ(pending[e], W.col(col).data(), &CW(3 * e, col));
    S.compute(Eigen::MatrixXd::Identity(CW.rows(), CW.cols()) + CW);
    return S.info() == Eigen::Success;
  }

  void gather(const Graph2DOpt& g, std::vector<double>& x, double* root_pose) const {
    x.assign(n(), 0.0);
    for (size_t s = 0; s < slot_node.size(); ++s) {
      const auto& p = g.nodes.at(slot_node[s]);
      x[3 * s] = p.x();
      x[3 * s + 1] = p.y();
      x[3 * s + 2] = p.phi();
    }
    const auto& rp = g.nodes.at(root);
    root_pose[0] = rp.x();
    root_pose[1] = rp.y();
    root_pose[2] = rp.phi();
  }

  // Slots for every node, the factor of Jᵀ J at g's poses. False if CHOLMOD fails.
  bool factorise(const Graph2DOpt& g) {
    drop();
    ++stats.factorisations;
    root = g.root;
    slot.clear();
    slot_node.clear();
    for (const auto& nd : g.nodes)
      if (nd.first != root) {
        slot.emplace(nd.first, int(slot_node.size()));
        slot_node.push_back(nd.first);
      }
    const int used = int(slot_node.size());
    capacity = used + std::max(64, used / 10);
    keepEdges(g);
    std::vector<double> x, grad;
    double root_pose[3];
    gather(g, x, root_pose);
    std::vector<Lin> lin;
    linearise(x, root_pose, lin, grad);

    cholmod_triplet* T = cholmod_allocate_triplet(n(), n(), lin.size() * 21 + size_t(n()), 1, CHOLMOD_REAL, &c);
    if (!T) return false;
    int* ti = static_cast<int*>(T->i);
    int* tj = static_cast<int*>(T->j);
    double* tx = static_cast<double*>(T->x);
    const auto put = [&](int r, int col, double v) {
      if (r > col) std::swap(r, col);  // upper triangle (stype 1)
      ti[T->nnz] = r;
      tj[T->nnz] = col;
      tx[T->nnz] = v;
      ++T->nnz;
    };
    const auto block = [&](int sr, const double* A, int sc, const double* B, bool diag) {
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          if (diag && j < i) continue;
          double v = 0;
          for (int k = 0; k < 3; ++k) v += A[3 * k + i] * B[3 * k + j];  // (Aᵀ B)(i, j)
          put(3 * sr + i, 3 * sc + j, v);
        }
    };
    for (const Lin& l : lin) {
      if (l.a == l.b) continue;
      if (l.a >= 0) block(l.a, l.Ja, l.a, l.Ja, true);
      if (l.b >= 0) block(l.b, l.Jb, l.b, l.Jb, true);
      if (l.a >= 0 && l.b >= 0) {
        if (l.a < l.b)
          block(l.a, l.Ja, l.b, l.Jb, false);
        else
          block(l.b, l.Jb, l.a, l.Ja, false);
      }
    }
    for (int s = 3 * used; s < n(); ++s) put(s, s, 1.0);  // spare slots
    cholmod_sparse* H = cholmod_triplet_to_sparse(T, 0, &c);
    cholmod_free_triplet(&T, &c);
    if (!H) return false;
    L = cholmod_analyze(H, &c);
    const bool ok = L && cholmod_factorize(H, L, &c) && c.status == CHOLMOD_OK && L->minor == L->n;
    cholmod_free_sparse(&H, &c);
    if (!ok) drop();
    return ok;
  }
};

IncrementalGraphOptimizer::IncrementalGraphOptimizer(int max_iterations)
    : max_iterations_(max_iterations), impl_(new Impl) {}
IncrementalGraphOptimizer::IncrementalGraphOptimizer(const IncrementalGraphOptimizer& o)
    : max_iterations_(o.max_iterations_), impl_(new Impl(*o.impl_)) {}
IncrementalGraphOptimizer& IncrementalGraphOptimizer::operator=(const IncrementalGraphOptimizer& o) {
  if (this != &o) {
    max_iterations_ = o.max_iterations_;
    impl_.reset(new Impl(*o.impl_));
  }
  return *this;
}
IncrementalGraphOptimizer::~IncrementalGraphOptimizer() = default;

const IncrementalStats& IncrementalGraphOptimizer::stats() const { return impl_->stats; }

GraphOptimizerResult IncrementalGraphOptimizer::full(Graph2DOpt& g) {
  Impl& m = *impl_;
  ++m.stats.full;
  GraphOptimizerResult r = optimizeGraphCeres(g, max_iterations_, nullptr);
  if (!m.factorise(g)) ++m.stats.factorisation_failures;  // the next call starts over
  return r;
}

GraphOptimizerResult IncrementalGraphOptimizer::optimize(Graph2DOpt& g) {
  Impl& m = *impl_;
  std::vector<const Graph2DOpt::edges_map_t::value_type*> added;
  std::vector<long> from;
  if (!m.L || g.root != m.root || !g.nodes.count(m.root) || !onlyGrew(m.edges, g.edges, from, added)) {
    checkGraph(g);
    return full(g);
  }
  // checkGraph's verdict on what is new: the kept edges passed it unchanged.
  for (const auto& nd : g.nodes)
    if (!std::isfinite(nd.second.x()) || !std::isfinite(nd.second.y()) || !std::isfinite(nd.second.phi()))
      checkGraph(g);  // throws non_finite_pose, naming the node
  for (const auto* e : added) {
    auto pa = g.nodes.find(e->first.first), pb = g.nodes.find(e->first.second);
    if (pa == g.nodes.end() || pb == g.nodes.end()) checkGraph(g);  // throws missing_node
    checkEdge(*e, pa->second, pb->second);
  }
  // Every node the factor knows must still be there; the others are new.
  std::vector<TNodeID> fresh;
  size_t known = 0;
  for (const auto& nd : g.nodes) {
    if (nd.first == m.root) continue;
    if (m.slot.count(nd.first))
      ++known;
    else
      fresh.push_back(nd.first);
  }
  if (known != m.slot_node.size()) {
    checkGraph(g);
    return full(g);
  }

  GraphOptimizerResult res;
  res.free_nodes = g.nodes.size() - 1;
  res.edges = g.edges.size();
  res.incremental = true;
  if (m.slot_node.size() + fresh.size() > size_t(m.capacity) || m.pending.size() + added.size() > kMaxPendingEdges) {
    // A new factor at the current poses is cheaper than the low-rank part.
    if (!m.factorise(g)) {
      ++m.stats.factorisation_failures;
      return full(g);
    }
    res.factorised = true;
    added.clear();
  } else {
    for (TNodeID id : fresh) {
      m.slot.emplace(id, int(m.slot_node.size()));
      m.slot_node.push_back(id);
    }
  }
  std::vector<double> x;
  double root_pose[3];
  m.gather(g, x, root_pose);
  // The new edges, linearised at the current poses, into the low-rank part.
  std::vector<Lin> add;
  for (const auto* e : added) {
    Lin l;
    l.a = m.slotOf(e->first.first);
    l.b = m.slotOf(e->first.second);
    if (l.a == l.b) continue;
    EdgeResidual(e->second)
        .evaluate(l.a < 0 ? root_pose : &x[3 * l.a], l.b < 0 ? root_pose : &x[3 * l.b], l.r, l.Ja, l.Jb);
    add.push_back(l);
  }
  if (!res.factorised) m.regrowEdges(g, from);

  // Gauss-Newton, each step by preconditioned conjugate gradients to a tenth
  // of the gradient (an inexact Newton step, the usual forcing term; the
  // preconditioner is nearly the matrix, so mostly one iteration: after a new
  // closure the first step is exact to 1e-15, the second to 2 %), a step halved
  // while it raises the cost.
  std::vector<Lin> lin, lin_try;
  std::vector<double> grad, grad_try, delta, x_try, r, z, p, Ap;
  double cost = m.linearise(x, root_pose, lin, grad);
  res.initial_cost = cost;
  const double grad0 = std::sqrt(dot(grad, grad));
  // The first step's M⁻¹ (−∇) in the same solve as W's new columns.
  std::vector<double> first(grad.size()), first_solved;
  for (size_t i = 0; i < grad.size(); ++i) first[i] = -grad[i];
  if (!m.addPending(add, first, first_solved)) {
    ++m.stats.factorisation_failures;
    m.drop();
    return full(g);
  }
  m.stats.updates += add.size();
  bool failed = false;
  for (int it = 0; it < max_iterations_ && !failed; ++it) {
    // (Jᵀ J) Δ = −∇
    r.resize(grad.size());
    for (size_t i = 0; i < grad.size(); ++i) r[i] = -grad[i];
    delta.assign(grad.size(), 0.0);
    const double b_norm = std::sqrt(dot(r, r));
    if (b_norm == 0.0) break;
    if (!m.precondition(r, z, it == 0 && !first_solved.empty() ? &first_solved : nullptr)) {
      failed = true;
      break;
    }
    p = z;
    double rz = dot(r, z);
    for (int k = 1; k <= 50; ++k) {
      ++res.linear_iterations;
      m.multiply(lin, p, Ap);
      const double pAp = dot(p, Ap);
      if (!(pAp > 0.0)) {
        failed = k == 1;
        break;
      }
      const double alpha = rz / pAp;
      for (size_t i = 0; i < r.size(); ++i) {
        delta[i] += alpha * p[i];
        r[i] -= alpha * Ap[i];
      }
      if (std::sqrt(dot(r, r)) <= 0.1 * b_norm) break;
      if (!m.precondition(r, z)) {
        failed = true;
        break;
      }
      const double rz_new = dot(r, z);
      const double beta = rz_new / rz;
      rz = rz_new;
      for (size_t i = 0; i < r.size(); ++i) p[i] = z[i] + beta * p[i];
    }
    if (failed) break;
    double step = 1.0, cost_try = 0.0;
    bool accepted = false;
    for (int h = 0; h < 10 && !accepted; ++h) {
      x_try = x;
      for (size_t i = 0; i < x.size(); ++i) x_try[i] += step * delta[i];
      cost_try = m.linearise(x_try, root_pose, lin_try, grad_try);
      accepted = std::isfinite(cost_try) && cost_try <= cost;
      if (!accepted) step *= 0.5;
    }
    ++res.iterations;
    if (!accepted) break;  // no step lowers the cost: at the minimum to rounding
    double moved = 0;
    for (size_t i = 0; i < x.size(); ++i) moved = std::max(moved, std::fabs(step * delta[i]));
    const double gain = (cost - cost_try) / std::max(cost, 1e-300);
    x.swap(x_try);
    lin.swap(lin_try);
    grad.swap(grad_try);
    cost = cost_try;
    // Stop at a hundredth of Ceres's function tolerance, or once the
    // gradient is down to 1e-4 of where it started (what is left of the
    // cost to gain is then 1e-8 of the step's gain: Ceres's own minimum).
    if (gain < 1e-8 || moved < 1e-9 || std::sqrt(dot(grad, grad)) <= 1e-6 * grad0) break;
  }
  if (failed) {
    ++m.stats.factorisation_failures;
    m.drop();
    return full(g);  // the poses are still g's: nothing was written
  }
  for (size_t s = 0; s < m.slot_node.size(); ++s)
    g.nodes[m.slot_node[s]] = mrpt::poses::CPose2D(x[3 * s], x[3 * s + 1], mrpt::math::wrapToPi(x[3 * s + 2]));
  res.final_cost = cost;  // Σ rᵀr = Σ eᵀ Λ e, graphCost() to rounding
  ++m.stats.incremental;
  m.stats.linear_iterations += size_t(res.linear_iterations);
  // A stale factor (the poses moved far from where it was taken) makes the
  // next call slow: take a new one now.
  if (res.iterations > 0 && res.linear_iterations > 4 * res.iterations) {
    if (m.factorise(g))
      res.factorised = true;
    else
      ++m.stats.factorisation_failures;
  }
  return res;
}

}  // namespace slam
}  // namespace radar_slam
