// The Ceres back end of optimizeGraph (graph_optimizer.h): one 3-vector
// (x, y, φ) per node, one residual block per edge with MRPT's error
// pseudo-log(z⁻¹ ⊕ (x_a⁻¹ ⊕ x_b)) whitened by the upper Cholesky factor of the
// edge's information (rᵀr = eᵀ Λ e), analytic Jacobians, no robust loss;
// nodes outside the free set are constant. Levenberg-Marquardt,
// SPARSE_NORMAL_CHOLESKY on SuiteSparse (CHOLMOD), two threads. The current
// poses are the initial guess. Stateless: every call builds its problem and
// factorises from scratch (IncrementalGraphOptimizer keeps the factor).
#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <unordered_map>

#include "graph_optimizer.h"
#include "graph_optimizer_edge.h"

namespace radar_slam {
namespace slam {

using mrpt::graphs::TNodeID;

namespace {

// The residual with its analytic Jacobians (graph_optimizer_edge.h): no
// automatic differentiation, whose dual numbers cost 3x the evaluation.
class EdgeCost : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  explicit EdgeCost(const mrpt::poses::CPosePDFGaussianInf& e) : r_(e) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    r_.evaluate(p[0], p[1], residuals, jacobians ? jacobians[0] : nullptr, jacobians ? jacobians[1] : nullptr);
    return true;
  }

 private:
  EdgeResidual r_;
};

ceres::SparseLinearAlgebraLibraryType sparseLibrary() {
  // Debian's libceres is built with SuiteSparse; Eigen's own sparse Cholesky
  // (slower, same result) where a build is not.
  return ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ? ceres::SUITE_SPARSE
                                                                              : ceres::EIGEN_SPARSE;
}

}  // namespace

GraphOptimizerResult optimizeGraphCeres(Graph2DOpt& g, int max_iterations, const std::set<TNodeID>* free_in,
                                        double function_tolerance) {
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
    problem.AddResidualBlock(new EdgeCost(e.second), nullptr, block(a), block(b));  // checkGraph: Λ positive definite
    ++res.edges;
  }
  for (size_t i = 0; i < ids.size(); ++i)
    if (!free.count(ids[i])) problem.SetParameterBlockConstant(x[i].data());

  if (res.edges > 0) {
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.sparse_linear_algebra_library_type = sparseLibrary();
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.max_num_iterations = max_iterations;
    so.num_threads = 2;  // the Jacobians' evaluation; CHOLMOD's BLAS threads on its own
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    // Ceres's default stopping rules (relative cost change 1e-6, gradient
    // 1e-10, relative step 1e-8): tighter than levmarq's (a step below 1e-6
    // of the whole state's norm), and two iterations after a new closure.
    so.function_tolerance = function_tolerance;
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
