// The Ceres back end of optimizeGraph (graph_optimizer.h): one 3-vector
// (x, y, φ) per node, one residual block per edge with MRPT's error
// pseudo-log(z⁻¹ ⊕ (x_a⁻¹ ⊕ x_b)) whitened by the upper Cholesky factor of the
// edge's information (rᵀr = eᵀ Λ e), no robust loss; nodes outside the free
// set are constant. Levenberg-Marquardt, SPARSE_NORMAL_CHOLESKY on
// SuiteSparse (CHOLMOD), one thread. The current poses are the initial guess.
#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <unordered_map>

#include "graph_optimizer.h"

namespace radar_slam {
namespace slam {

using mrpt::graphs::TNodeID;

namespace {

template <typename T>
T wrapAngle(const T& a) {
  const T two_pi(2.0 * M_PI);
  return a - two_pi * ceres::floor((a + T(M_PI)) / two_pi);
}

class EdgeError {
 public:
  EdgeError(const mrpt::poses::CPose2D& z, const Eigen::Matrix3d& sqrt_info)
      : zx_(z.x()), zy_(z.y()), zphi_(z.phi()), c_(std::cos(z.phi())), s_(std::sin(z.phi())), U_(sqrt_info) {}

  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const T ca = ceres::cos(a[2]), sa = ceres::sin(a[2]);
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    // x_a⁻¹ ⊕ x_b, then z⁻¹ ⊕ that: R(z_φ)ᵀ (R(φ_a)ᵀ Δp − z_xy), φ_b − φ_a − z_φ
    const T lx = ca * dx + sa * dy - T(zx_), ly = -sa * dx + ca * dy - T(zy_);
    const T e[3] = {T(c_) * lx + T(s_) * ly, -T(s_) * lx + T(c_) * ly, wrapAngle(b[2] - a[2] - T(zphi_))};
    for (int i = 0; i < 3; ++i) r[i] = T(U_(i, 0)) * e[0] + T(U_(i, 1)) * e[1] + T(U_(i, 2)) * e[2];
    return true;
  }

 private:
  double zx_, zy_, zphi_, c_, s_;
  Eigen::Matrix3d U_;
};

}  // namespace

GraphOptimizerResult optimizeGraphCeres(Graph2DOpt& g, int max_iterations, const std::set<TNodeID>* free_in) {
  std::set<TNodeID> own;
  if (!free_in)
    for (const auto& n : g.nodes)
      if (n.first != g.root) own.insert(own.end(), n.first);
  const std::set<TNodeID>& free = free_in ? *free_in : own;

  GraphOptimizerResult res;
  res.free_nodes = free.size();
  res.initial_cost = graphCost(g, &free);

  // Parameter blocks at stable addresses (reserved: push_back never moves them).
  std::unordered_map<TNodeID, size_t> index;
  std::vector<std::array<double, 3>> x;
  std::vector<TNodeID> ids;
  index.reserve(g.nodes.size());
  x.reserve(g.nodes.size());
  const auto block = [&](TNodeID id) -> double* {
    auto it = index.find(id);
    if (it != index.end()) return x[it->second].data();
    const auto& p = g.nodes.at(id);
    index.emplace(id, x.size());
    x.push_back({p.x(), p.y(), p.phi()});
    ids.push_back(id);
    return x.back().data();
  };

  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  ceres::Problem problem(po);
  for (const auto& e : g.edges) {
    const TNodeID a = e.first.first, b = e.first.second;
    if (!free.count(a) && !free.count(b)) continue;
    if (a == b) continue;  // constant error, no gradient: nothing to optimise
    Eigen::Matrix3d info;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) info(r, c) = e.second.cov_inv(r, c);
    const Eigen::Matrix3d U = Eigen::LLT<Eigen::Matrix3d>(info).matrixU();  // checkGraph: positive definite
    auto* cost = new ceres::AutoDiffCostFunction<EdgeError, 3, 3, 3>(new EdgeError(e.second.mean, U));
    problem.AddResidualBlock(cost, nullptr, block(a), block(b));
    ++res.edges;
  }
  for (size_t i = 0; i < ids.size(); ++i)
    if (!free.count(ids[i])) problem.SetParameterBlockConstant(x[i].data());

  if (res.edges > 0) {
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.max_num_iterations = max_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    // Ceres's default stopping rules (relative cost change 1e-6, gradient
    // 1e-10, relative step 1e-8): tighter than levmarq's (a step below 1e-6
    // of the whole state's norm), and two iterations after a new closure.
    so.function_tolerance = 1e-6;
    so.gradient_tolerance = 1e-10;
    so.parameter_tolerance = 1e-8;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    res.iterations = int(summary.num_successful_steps + summary.num_unsuccessful_steps);
    for (size_t i = 0; i < ids.size(); ++i)
      if (free.count(ids[i]))
        g.nodes[ids[i]] = mrpt::poses::CPose2D(x[i][0], x[i][1], mrpt::math::wrapToPi(x[i][2]));
  }
  res.final_cost = graphCost(g, &free);
  return res;
}

}  // namespace slam
}  // namespace radar_slam
