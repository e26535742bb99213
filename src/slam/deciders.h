// Deciders and optimisers by name (internal to src/slam). Names are MRPT's
// class names, as mrpt_graphslam_2d's deciders_optimizers/* parameters take
// them, plus ours (CRadarNRD, CRadarERD). Unknown names give nullptr.
#pragma once

#include <mrpt/graphslam/interfaces/CEdgeRegistrationDecider.h>
#include <mrpt/graphslam/interfaces/CGraphSlamOptimizer.h>
#include <mrpt/graphslam/interfaces/CNodeRegistrationDecider.h>

#include <string>
#include <vector>

namespace radar_slam {
namespace slam {

using Graph2D = mrpt::graphs::CNetworkOfPoses2DInf;
using NodeId = mrpt::graphs::TNodeID;
using NodeDecider = mrpt::graphslam::deciders::CNodeRegistrationDecider<Graph2D>;
using EdgeDecider = mrpt::graphslam::deciders::CEdgeRegistrationDecider<Graph2D>;
using Optimizer = mrpt::graphslam::optimizers::CGraphSlamOptimizer<Graph2D>;

NodeDecider* createNodeDecider(const std::string& name);
// MRPT's deciders and optimisers time themselves and print the table when
// destroyed (CLevMarqGSO does); this switches that timing off.
void disableTiming(mrpt::graphslam::CRegistrationDeciderOrOptimizer<Graph2D>* p);
EdgeDecider* createEdgeDecider(const std::string& name);
Optimizer* createOptimizer(const std::string& name);

// In its own translation unit (loop_closer_erd.cpp), compiled with
// -fno-tree-slp-vectorize: CLoopCloserERD's headers crash when compiled with
// GCC's SLP vectoriser (on at -O2 and above).
// Its bases are laid out so that each sits at its alignment (see there).
EdgeDecider* createLoopCloserERD();
// True if erd came from createLoopCloserERD() and every base class of it sits
// at a multiple of its type's alignment.
bool loopCloserLayoutAligned(const EdgeDecider* erd);

extern const std::vector<std::string> kNodeDeciders, kEdgeDeciders, kOptimizers;

}  // namespace slam
}  // namespace radar_slam
