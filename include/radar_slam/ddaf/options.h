// Options of the radar-to-LaserScan converters (DDAF and the standard
// closest-point converter), one struct, validated in one place. The four
// thesis hyperparameters (§4.4.2) are max_range, buffer_size,
// angular_resolution and lnib; bin_length is the radial bin size.
#pragma once

#include <string>

#include "radar_slam/options_table.h"

namespace radar_slam {

// Which converter: DDAF (density) or the standard closest-point converter (thesis Algorithm 1).
enum class ConverterKind { kDdaf, kClosest };
// LaserScan timing: "sweep" (time_increment = scan_time / N) or "instant" (0).
enum class ScanTiming { kSweep, kInstant };

struct ConverterOptions {
  ConverterKind kind = ConverterKind::kDdaf;  // key "converter": ddaf or closest
  int buffer_size = 20;             // clouds kept (20 = 1.44 s at the ARS408's 72 ms cycle); closest uses only the latest
  double angular_resolution = 2.0;  // deg, sector width; 360 / it beams (must divide 360)
  double bin_length = 0.5;          // m, radial bin length
  double max_range = 12.0;          // m, detections beyond are not binned; LaserScan range_max
  double min_range = 0.1;           // m, detections closer are not binned; LaserScan range_min
  int lnib = 2;                     // least number of detections in the chosen bin
  double min_rcs = -64.0;           // dBsm, weaker detections are not binned (-64, the lowest RCS the ARS408
                                    // reports: every detection is binned)
  ScanTiming scan_timing = ScanTiming::kSweep;  // key "scan_timing": sweep or instant
  double scan_time = 0.072;         // s, the publish period; the nodes and tools set 1 / aggregation.rate of the
                                    // vehicle configuration unless it is given
  bool require_full_buffer = true;  // DDAF publishes once buffer_size clouds are in

  // Every key with its bounds, unit and meaning (src/ddaf/options.cpp); the
  // defaults are the initialisers above. Keys marked reconfigurable are the
  // fields of cfg/Ddaf.cfg, with the same bounds (test_ddaf checks).
  static const OptionTable<ConverterOptions>& table();

  // Throws OptionError (a std::invalid_argument) naming the parameter that is
  // out of range: the table's bounds, then the checks across options.
  void validate() const;
  int beams() const;
  bool sweep() const { return scan_timing == ScanTiming::kSweep; }
  bool ddaf() const { return kind == ConverterKind::kDdaf; }
  // The keys' names of the values in use ("ddaf", "sweep"), for logs and summaries.
  std::string converterName() const { return ddaf() ? "ddaf" : "closest"; }
  std::string timingName() const { return sweep() ? "sweep" : "instant"; }
};

}  // namespace radar_slam
