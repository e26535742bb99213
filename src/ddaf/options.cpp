#include "radar_slam/ddaf/options.h"

#include <cmath>

namespace radar_slam {

const OptionTable<ConverterOptions>& ConverterOptions::table() {
  using O = ConverterOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.choice<ConverterKind>("converter", [](O& o) -> ConverterKind& { return o.kind; },
                            {{"ddaf", ConverterKind::kDdaf}, {"closest", ConverterKind::kClosest}}, "ddaf or closest");
    t.integer("buffer_size", [](O& o) -> int& { return o.buffer_size; }, 1, 200, "clouds",
              "DDAF buffer (1.44 s at the ARS408's ~14 Hz); dynamic_reconfigure", true);
    t.real("angular_resolution", [](O& o) -> double& { return o.angular_resolution; }, 0.25, 45.0, "deg",
           "sector width; must divide 360; dynamic_reconfigure", true);
    t.real("bin_length", [](O& o) -> double& { return o.bin_length; }, 0.05, 250.0, "m",
           "radial bin length; dynamic_reconfigure", true);
    t.real("max_range", [](O& o) -> double& { return o.max_range; }, 0.5, 250.0, "m",
           "farthest binned detection, range_max; dynamic_reconfigure", true);
    t.real("min_range", [](O& o) -> double& { return o.min_range; }, 0.0, 250.0, "m",
           "nearest binned detection, range_min");
    t.integer("lnib", [](O& o) -> int& { return o.lnib; }, 1, 10000, "detections",
              "least number of detections in the chosen bin; dynamic_reconfigure", true);
    t.real("min_rcs", [](O& o) -> double& { return o.min_rcs; }, -64.0, 64.0, "dBsm",
           "weaker detections are not binned (-64, the ARS408's lowest RCS: every detection is)");
    t.choice<ScanTiming>("scan_timing", [](O& o) -> ScanTiming& { return o.scan_timing; },
                         {{"sweep", ScanTiming::kSweep}, {"instant", ScanTiming::kInstant}}, "sweep or instant");
    t.real("scan_time", [](O& o) -> double& { return o.scan_time; }, 0.0, 1.0, "s",
           "scan period (publish period); unset: 1 / aggregation.rate of the vehicle configuration", false,
           /*min_open=*/true);
    return t;
  }();
  return t;
}

void ConverterOptions::validate() const {
  table().checkBounds(*this);
  auto bad = [](const std::string& name, const std::string& why) {
    throw OptionError("parameter '" + name + "' " + why);
  };
  const double n = 360.0 / angular_resolution;
  if (std::fabs(n - std::round(n)) > 1e-6) bad("angular_resolution", "must divide 360 deg evenly");
  if (!(min_range < max_range)) bad("min_range", "must be below max_range");
  if (!(bin_length <= max_range)) bad("bin_length", "must not exceed max_range");
  if (std::ceil(max_range / bin_length - 1e-9) > 32) bad("bin_length", "gives more than 32 bins up to max_range");
}

}  // namespace radar_slam
