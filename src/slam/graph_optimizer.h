// Whole-graph (or free-subset) optimisation of a 2D pose graph, by one of
// three back ends chosen by name:
//   levmarq       MRPT 2.5.8's sparse levmarq (optimize_graph_spa_levmarq),
//                 its steps on a scalable solver (graph_optimizer_levmarq.cpp:
//                 the same result, tested against MRPT's function);
//   mrpt_levmarq  MRPT's function itself;
//   ceres         Ceres (Levenberg-Marquardt trust region,
//                 SPARSE_NORMAL_CHOLESKY on SuiteSparse/CHOLMOD).
// Internal to src/slam.
//
// All minimise the same cost, MRPT's: for every edge i -> j with mean z and
// information Λ,  e = pseudo-log(z⁻¹ ⊕ (x_i⁻¹ ⊕ x_j)) = [x, y, wrap(φ)],
// cost = Σ eᵀ Λ e, the root (or every node outside `free`) held fixed. No
// robust kernel: levmarq has none, so they agree on the same minimum and
// a closure the deciders accepted pulls with its full information in either.
//
// Before any runs, the graph is checked; a degenerate one is refused with
// a GraphOptimizerError naming the reason and the node or edge, and the
// graph is left untouched.
#pragma once

#include <mrpt/graphs/CNetworkOfPoses.h>

#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace radar_slam {
namespace slam {

using Graph2DOpt = mrpt::graphs::CNetworkOfPoses2DInf;

class GraphOptimizerError : public std::runtime_error {
 public:
  // reason: too_few_nodes, no_free_node, missing_node, non_finite_pose,
  // non_finite_edge, non_finite_information, information_not_positive_definite,
  // unknown_backend
  GraphOptimizerError(const std::string& reason, const std::string& what)
      : std::runtime_error(reason + ": " + what), reason_(reason) {}
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

struct GraphOptimizerOptions {
  std::string backend = "levmarq";  // "levmarq", "mrpt_levmarq" or "ceres"
  int max_iterations = 100;         // levmarq's default
};

struct GraphOptimizerResult {
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;  // Σ eᵀ Λ e
  size_t edges = 0;                             // in the problem (touching a free node)
  size_t free_nodes = 0;
  bool incremental = false;    // IncrementalGraphOptimizer: solved with the kept factor
  int linear_iterations = 0;   // its conjugate-gradient iterations, all steps
  bool factorised = false;     // it took a new factor during the call
};

const std::vector<std::string>& graphOptimizerBackends();  // {"levmarq", "mrpt_levmarq", "ceres"}

// Throws GraphOptimizerError when the graph cannot be optimised.
void checkGraph(const Graph2DOpt& g, const std::set<mrpt::graphs::TNodeID>* free = nullptr);

// One edge of checkGraph(): finite poses at its ends, finite mean, symmetric
// positive definite information. Throws GraphOptimizerError.
void checkEdge(const Graph2DOpt::edges_map_t::value_type& e, const mrpt::poses::CPose2D& from,
               const mrpt::poses::CPose2D& to);

// Σ eᵀ Λ e over the edges touching a free node (every node but the root when
// free is null).
double graphCost(const Graph2DOpt& g, const std::set<mrpt::graphs::TNodeID>* free = nullptr);

// Optimises g in place (warm start: the current poses are the initial guess).
// free: the nodes to move (null: every node but g.root). Throws
// GraphOptimizerError before touching the graph.
GraphOptimizerResult optimizeGraph(Graph2DOpt& g, const GraphOptimizerOptions& o,
                                   const std::set<mrpt::graphs::TNodeID>* free = nullptr);

// The levmarq back end alone (graph_optimizer_levmarq.cpp): MRPT's steps on
// CHOLMOD's sparse Cholesky; optimizeGraph checks the graph first (here an edge
// to a node without a pose throws std::out_of_range).
GraphOptimizerResult optimizeGraphLevmarq(Graph2DOpt& g, int max_iterations,
                                          const std::set<mrpt::graphs::TNodeID>* free);

// The Ceres back end alone (graph_optimizer_ceres.cpp); optimizeGraph checks first.
// function_tolerance: Ceres's (relative cost change to stop at).
GraphOptimizerResult optimizeGraphCeres(Graph2DOpt& g, int max_iterations,
                                        const std::set<mrpt::graphs::TNodeID>* free,
                                        double function_tolerance = 1e-6);

// The whole graph (root fixed) by Ceres's cost, keeping the sparse Cholesky
// factor of the Gauss-Newton matrix between calls
// (graph_optimizer_incremental.cpp): a graph that only grew since the last
// call (new nodes and edges, poses moved) is solved by Gauss-Newton with
// conjugate gradients preconditioned by that factor plus the new edges
// (a low-rank correction); anything else (an edge removed or changed, a new root, a failed
// step) by optimizeGraphCeres and a new factor. Same minimum as
// optimizeGraphCeres (test_graph_optimizer); the live engine's back end for
// full_optimizer: ceres.
struct IncrementalStats {
  size_t full = 0;                    // calls solved by Ceres from scratch
  size_t incremental = 0;             // calls solved with the kept factor
  size_t factorisations = 0;          // factors computed (analyse + factorise)
  size_t factorisation_failures = 0;  // CHOLMOD refused (then Ceres, next call from scratch)
  size_t updates = 0;                 // new edges taken into the low-rank part
  size_t linear_iterations = 0;       // conjugate-gradient iterations
};

class IncrementalGraphOptimizer {
 public:
  explicit IncrementalGraphOptimizer(int max_iterations = 100);
  IncrementalGraphOptimizer(const IncrementalGraphOptimizer& o);  // copies the factor
  IncrementalGraphOptimizer& operator=(const IncrementalGraphOptimizer& o);
  ~IncrementalGraphOptimizer();

  // Optimises g in place; throws GraphOptimizerError (checkGraph) before touching it.
  GraphOptimizerResult optimize(Graph2DOpt& g);
  const IncrementalStats& stats() const;

 private:
  GraphOptimizerResult full(Graph2DOpt& g);
  int max_iterations_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace slam
}  // namespace radar_slam
