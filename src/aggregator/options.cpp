#include "radar_slam/aggregator/options.h"

namespace radar_slam {

const OptionTable<AggregatorOptions>& AggregatorOptions::table() {
  using O = AggregatorOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    const bool open = true;  // the lower bound itself excluded
    t.real("rate", [](O& o) -> double& { return o.rate; }, 0.0, 1000.0, "Hz",
           "one radar/points cloud per cycle of all units", false, open);
    t.real("cycle_timeout", [](O& o) -> double& { return o.cycle_timeout; }, 0.0, 1.0, "s",
           "a unit cycle still open this long after its status frame is closed (short)", false, open);
    t.real("silent_after", [](O& o) -> double& { return o.silent_after; }, 0.0, 3600.0, "s",
           "without a cycle this long a unit is reported silent", false, open);
    t.real("vehicle_speed_timeout", [](O& o) -> double& { return o.vehicle_speed_timeout; }, 0.0, 60.0, "s",
           "a yaw-rate frame pairs with a speed frame at most this old", false, open);
    t.real("backwards_tolerance", [](O& o) -> double& { return o.backwards_tolerance; }, 0.0, 3600.0, "s",
           "a larger step back in time resets assembly");
    t.integer("vehicle_sensor_id", [](O& o) -> int& { return o.vehicle_sensor_id; }, -1, 7, "",
              "the copy of the per-sensor vehicle frames to read: auto (the first seen) or 0..7")
        .word("auto", -1);
    t.real("quality_wait", [](O& o) -> double& { return o.quality_wait; }, 0.0, 1.0, "s",
           "while not known whether a unit sends quality, a complete cycle waits this long for it", false, open);
    return t;
  }();
  return t;
}

void AggregatorOptions::validate() const {
  table().checkBounds(*this, "aggregation.");
  if (!(quality_wait < cycle_timeout)) throw OptionError("aggregation.quality_wait: must be below cycle_timeout");
}

}  // namespace radar_slam
