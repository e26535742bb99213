// CLoopCloserERD only. CMakeLists.txt compiles this file with
// -fno-tree-slp-vectorize (DESIGN.md: its headers segfault at -O2);
// test_slam_engine runs it.
// MRPT's graphslam headers are not self-contained: CGraphSlamEngine.h first
// brings in what CLoopCloserERD's headers use.
#include <mrpt/config/CConfigFile.h>
#include <mrpt/graphslam/CGraphSlamEngine.h>
#include <mrpt/opengl/CPlanarLaserScan.h>
#include <mrpt/opengl/CSphere.h>
#include <mrpt/graphslam/ERD/CLoopCloserERD.h>

#include "deciders.h"

namespace radar_slam {
namespace slam {

EdgeDecider* createLoopCloserERD() { return new mrpt::graphslam::deciders::CLoopCloserERD<Graph2D>; }

}  // namespace slam
}  // namespace radar_slam
