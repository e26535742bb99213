// Which cell of a scan's polar grid each buffered detection falls in: the hot
// loop of the converters, free of ROS and of the converter's bookkeeping.
//
// In sweep mode beam i has its own pose, and a detection belongs to sector s
// when, expressed in base_link as it was at beam s's time, it lies in sector
// s: a fixed point. It is solved by guess and verify. The guess comes from
// one transform with the mid-scan frame, a polynomial atan2 and a linear model
// of how the detection's bearing moves over the sweep (the vehicle's yaw
// step and translation per beam); the verification is exact (the frame of
// the guessed beam, two cross products with that sector's edges), so the
// guess only decides the speed. Verified points never take the slow path;
// the few that fail (within ~1e-4 rad of a sector edge, or very near the
// vehicle) do the lookup-and-retry of the scalar path. The vector kernel
// (src/ddaf/locate_kernel.h) does four detections at a time with SSE2 (the
// x86-64 baseline) or eight with AVX2 where the CPU has it (chosen at run
// time); other targets use the same arithmetic one at a time. All paths give
// the same cells and ranges, bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>

#include "radar_slam/ddaf/sector_lookup.h"

namespace radar_slam {

// odom -> base_link at one beam's time: b = R(-yaw) (q - t) = (c qx + s qy + e, -s qx + c qy + f).
struct BeamFrame {
  float c, s, e, f;
  float toX(float x, float y) const { return c * x + s * y + e; }
  float toY(float x, float y) const { return -s * x + c * y + f; }
};

// One beam as the locator reads it: its frame at its time and its sector's
// edges (cos, sin of the lower, then of the upper boundary), 32 bytes: one
// record, one load per lane in the vector kernel.
struct alignas(32) BeamRecord {
  BeamFrame frame;
  float edge[4];
};

// The edges of every sector, once (they do not move): records[i].edge for i < sectors.
void copyEdges(const SectorLookup& sectors, BeamRecord* records);

// One scan's grid and how its beam frames move.
struct CellGrid {
  int beams = 0;
  int bins = 0;        // radial bins per sector
  int row_stride = 0;  // cells per sector row (>= bins): cell = sector * row_stride + bin
  float min_r2 = 0, max_r2 = 0, inv_bin = 0;
  bool sweep = true;                    // false: every beam has records[0].frame
  const BeamRecord* records = nullptr;  // one per beam
  // Bearing model for the guess: at beam i a detection's bearing is about
  // theta_mid + (i - mid) * (-yaw_step + (by vx - bx vy) / r^2), with (bx, by)
  // its coordinates at beam `mid` and (vx, vy) the translation per beam there.
  int mid = 0;
  float yaw_step = 0, vx = 0, vy = 0;

  // The cell of detections outside [min_range, max_range): one past the grid.
  int32_t outside() const { return beams * row_stride; }
};

// Implementations, all giving the same results bit for bit (tested):
// scalar (the reference, and where SSE2 is missing), SSE2 (4 lanes, the
// x86-64 baseline), AVX2 (8 lanes, chosen at run time where the CPU has it).
enum class LocatorPath { kFastest, kScalar, kSse2, kAvx2 };
bool locatorPathAvailable(LocatorPath path);

// For each of n detections (odom x, y): its cell and its range at its beam's
// time. x and y must be readable, and cell and range writable, up to n
// rounded up to a multiple of 8.
void locateCells(const CellGrid& g, const SectorLookup& sectors, const float* x, const float* y, size_t n,
                 int32_t* cell, float* range, LocatorPath path = LocatorPath::kFastest);

// DDAF's choice in each of `rows` sector rows of `row_stride` counts (a
// multiple of 8, at most 32): the bin of highest density, count / (2j + 1)
// (the annulus-sector area), ties to the nearer bin, and its count; -1 and 0
// for an empty row. Float densities (relative error < 2^-22) leave as
// candidates the bins within 2^-20 of the largest, which always include the
// best; integer cross products decide among those, exactly. The counts are
// left zero (read once, cleared while in cache, for the next scan).
void densestBins(uint32_t* counts, size_t rows, int row_stride, int* best, uint32_t* best_count,
                 LocatorPath path = LocatorPath::kFastest);

}  // namespace radar_slam
