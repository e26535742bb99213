// CLoopCloserERD only. CMakeLists.txt compiles this file with
// -fno-tree-slp-vectorize (MRPT 2.5.8's CLoopCloserERD headers compiled at -O2
// gave a segfault here);
// test_slam_engine runs it.
// MRPT's graphslam headers are not self-contained: CGraphSlamEngine.h first
// brings in what CLoopCloserERD's headers use.
#include <mrpt/config/CConfigFile.h>
#include <mrpt/graphslam/CGraphSlamEngine.h>
#include <mrpt/opengl/CPlanarLaserScan.h>
#include <mrpt/opengl/CSphere.h>
#include <mrpt/graphslam/ERD/CLoopCloserERD.h>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "deciders.h"

namespace radar_slam {
namespace slam {

namespace {

using LoopCloser = mrpt::graphslam::deciders::CLoopCloserERD<Graph2D>;
using RangeScanErd = mrpt::graphslam::deciders::CRangeScanEdgeRegistrationDecider<Graph2D>;
using DeciderBase = mrpt::graphslam::CRegistrationDeciderOrOptimizer<Graph2D>;

// Why not CLoopCloserERD itself: its bases are all virtual (CLoopCloserERD ->
// CRangeScanEdgeRegistrationDecider -> CEdgeRegistrationDecider ->
// CRegistrationDeciderOrOptimizer), and the Itanium C++ ABI places a virtual
// base at the alignment of its non-virtual part only. CEdgeRegistrationDecider's
// non-virtual part needs 8 bytes, but the type's alignof is 16 (its virtual base
// holds Eigen fixed-size members), and code compiled for it assumes 16. MRPT
// 2.5.8's layout, with GCC 12: CRangeScanEdgeRegistrationDecider at 2016,
// CEdgeRegistrationDecider at 2584 (8 mod 16), CRegistrationDeciderOrOptimizer
// at 2608, in a complete object that operator new aligns to 32 as it must. So
// the allocation is right and the layout is not: UBSan's "constructor call on
// misaligned address for type CEdgeRegistrationDecider". (Aligned vector
// stores into that base would explain the segfault seen at -O2; this
// build runs the lap without -fno-tree-slp-vectorize either way, so the flag
// stays.)
//
// The most-derived class decides where virtual bases go, in the order its
// inheritance graph lists them. Listing CEdgeRegistrationDecider and
// CRegistrationDeciderOrOptimizer first, then 8 bytes of padding, puts every
// base at a multiple of its alignment (E 2016, B 2032, CRangeScanEdge...
// 617136). loopCloserLayoutAligned() checks that on every object made, and
// test_slam_engine holds it, so an MRPT whose layout differs is refused with a
// message instead of running misaligned.
struct LayoutPad {
  void* unused = nullptr;
};
struct AlignedLoopCloserERD final : virtual EdgeDecider, virtual DeciderBase, virtual LayoutPad, LoopCloser {};

template <class T>
bool alignedAs(const T* p) {
  return reinterpret_cast<std::uintptr_t>(p) % alignof(T) == 0;
}

}  // namespace

bool loopCloserLayoutAligned(const EdgeDecider* erd) {
  const auto* p = dynamic_cast<const AlignedLoopCloserERD*>(erd);
  return p != nullptr && alignedAs(p) && alignedAs(static_cast<const LoopCloser*>(p)) &&
         alignedAs(static_cast<const RangeScanErd*>(p)) && alignedAs(static_cast<const EdgeDecider*>(p)) &&
         alignedAs(static_cast<const DeciderBase*>(p));
}

EdgeDecider* createLoopCloserERD() {
  std::unique_ptr<EdgeDecider> erd(new AlignedLoopCloserERD);
  if (!loopCloserLayoutAligned(erd.get()))
    throw std::logic_error(
        "CLoopCloserERD: this MRPT build places a base class of the decider off its alignment "
        "(src/slam/loop_closer_erd.cpp); use another slam.erd");
  return erd.release();
}

}  // namespace slam
}  // namespace radar_slam
