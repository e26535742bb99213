// The aggregator's timing options: the `aggregation:` section of the vehicle
// configuration (config/tuktuk.yaml), one struct whose member initialisers are
// the only defaults, and one key table (names, bounds, units, meanings) read
// by the configuration loader, `candump_to_bag --set aggregation.KEY=VALUE`,
// can_aggregator's --help and the README test. ROS-free, below config.h.
#pragma once

#include "radar_slam/options_table.h"

namespace radar_slam {

struct AggregatorOptions {
  double rate = 20.0;                  // Hz, aggregation period = 1 / rate
  double cycle_timeout = 0.060;        // s, a unit cycle still open this long after its status frame is closed
  double silent_after = 0.5;           // s without a cycle before a unit is reported silent (diagnostics)
  double vehicle_speed_timeout = 0.2;  // s, a yaw-rate frame pairs with a speed frame at most this old
  double backwards_tolerance = 0.5;    // s; a larger step back resets assembly
  int vehicle_sensor_id = -1;          // the vehicle-frame copy to read; -1 ("auto"): the first seen
  double quality_wait = 0.010;         // s, wait for a first quality frame while not known whether a unit sends them

  // Every key (src/aggregator/options.cpp).
  static const OptionTable<AggregatorOptions>& table();
  // Throws OptionError naming the first option out of bounds, or quality_wait
  // not below cycle_timeout.
  void validate() const;
};

}  // namespace radar_slam
