// candump_to_bag [--config FILE] IN.candump OUT.bag
#include "radar_slam/package_paths.h"
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "radar_slam/aggregator/options.h"
#include "radar_slam/cli.h"
#include "radar_slam/output_file.h"
#include "radar_slam/offline/candump_to_bag.h"

namespace {
const char* kHelp =
    "usage: candump_to_bag [--config FILE] [--no-detections] [--ego-motion [--fuse-radar-velocity\n"
    "                      [--no-wheel-speed] [--no-gyro]] [--nonholonomic-x X] [--ego-filter]] IN.candump OUT.bag\n"
    "\n"
    "Runs the CAN aggregator and the odometry EKF offline (no ROS master) on a\n"
    "candump -l log and writes a bag with radar/points, radar/detections,\n"
    "vehicle/twist, odometry, /tf (odom->base_link) and /tf_static.\n"
    "\n"
    "  --config FILE     vehicle configuration (default: the package's config/tuktuk.yaml)\n"
    "  --no-detections   leave out radar/detections (smaller bags)\n"
    "  --ego-motion      estimate the Doppler ego-motion of every cloud, write radar/ego_twist\n"
    "  --fuse-radar-velocity  odometry fuses radar/ego_twist with the wheel speed and gyro\n"
    "                    (and estimates their scale errors and the gyro bias)\n"
    "  --no-wheel-speed  with --fuse-radar-velocity: leave the wheel speed out (radar instead)\n"
    "  --no-gyro         with --fuse-radar-velocity: leave the gyro out\n"
    "  --nonholonomic-x X  ego-motion: no lateral velocity at x = X m on base_link's axis\n"
    "                    (the rear axle; 0 for the simulator's vehicle)\n"
    "  --ego-filter      with --ego-motion: also radar/ego_twist_filtered, a Kalman filter over the\n"
    "                    cycles (constant acceleration, white jerk 1.0 m/s^3 and 0.55 rad/s^3)\n"
    "  --set aggregation.KEY=VALUE  over the configuration's aggregation: section (keys below)\n"
    "  --set odometry.KEY=VALUE     odometry EKF option, as odometry_ekf's ~KEY (keys below)\n"
    "  --set ego.KEY=VALUE          ego-motion option, as radar_ego_motion's ~KEY (keys below)\n"
    "  -h, --help        this text\n"
    "\n"
    "Malformed log lines and rejected frames are counted by reason and reported.\n"
    "The exit status is non-zero, and OUT.bag is not written, when the input cannot\n"
    "be read (missing, a truncated or corrupt .gz) or OUT.bag is the input itself.\n";
}

int main(int argc, char** argv) {
  try {
    radar_slam::Cli cli(argc, argv, {"config", "nonholonomic-x"},
                         {"no-detections", "ego-motion", "fuse-radar-velocity", "no-wheel-speed", "no-gyro", "ego-filter"},
                         {"set"});
    if (cli.help()) {
      std::cout << kHelp << "\n--set keys (default, unit):\n";
      radar_slam::printKeys(std::cout, "aggregation.", radar_slam::AggregatorOptions::table().docs(false));
      radar_slam::printKeys(std::cout, "odometry.", radar_slam::VelocityFusionOptions::table().docs(false));
      radar_slam::printKeys(std::cout, "ego.", radar_slam::EgoMotionOptions::table().docs(false));
      return 0;
    }
    if (cli.positional().size() != 2) throw radar_slam::CliError("expected IN.candump and OUT.bag (see --help)");
    radar_slam::CandumpToBagOptions o;
    o.config = cli.get("config", radar_slam::configDir() + "/tuktuk.yaml");
    o.write_detections = !cli.flag("no-detections");
    o.ego_motion = cli.flag("ego-motion");
    if (cli.has("nonholonomic-x")) {
      if (!o.ego_motion) throw radar_slam::CliError("--nonholonomic-x goes with --ego-motion");
      o.ego.nonholonomic = true;
      o.ego.nonholonomic_x = cli.getDouble("nonholonomic-x", 0.0);
    }
    o.ego_filter = cli.flag("ego-filter");
    if (o.ego_filter && !o.ego_motion) throw radar_slam::CliError("--ego-filter goes with --ego-motion");
    o.fusion.use_radar_velocity = cli.flag("fuse-radar-velocity");
    o.fusion.use_wheel_speed = !cli.flag("no-wheel-speed");
    o.fusion.use_gyro = !cli.flag("no-gyro");
    for (const auto& kv : cli.all("set")) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw radar_slam::CliError("--set needs key=value, got '" + kv + "'");
      const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
      if (key.rfind("aggregation.", 0) == 0) {
        radar_slam::AggregatorOptions check;  // refused here, by name; applied over the config's section
        radar_slam::AggregatorOptions::table().set(check, key.substr(12), value, "--set aggregation.");
        o.aggregation_settings.push_back({key.substr(12), value});
      } else if (key.rfind("odometry.", 0) == 0) {
        radar_slam::VelocityFusionOptions::table().set(o.fusion, key.substr(9), value, "--set odometry.");
      } else if (key.rfind("ego.", 0) == 0) {
        if (!o.ego_motion) throw radar_slam::CliError("--set " + key + " goes with --ego-motion");
        radar_slam::EgoMotionOptions::table().set(o.ego, key.substr(4), value, "--set ego.");
      } else {
        throw radar_slam::CliError("--set " + key + ": unknown prefix (aggregation., odometry. or ego.)");
      }
    }
    if (o.fusion.use_radar_velocity && !o.ego_motion)
      throw radar_slam::CliError("--fuse-radar-velocity needs --ego-motion");
    if (!o.fusion.use_radar_velocity && (cli.flag("no-wheel-speed") || cli.flag("no-gyro")))
      throw radar_slam::CliError("--no-wheel-speed and --no-gyro go with --fuse-radar-velocity");
    const bool tty = ::isatty(STDERR_FILENO);
    o.progress = [tty](double f) {
      if (tty) std::fprintf(stderr, "\rcandump_to_bag: %5.1f %%", 100.0 * f);
    };
    const std::string in = cli.positional()[0], out = cli.positional()[1];
    // The output never replaces an input; it is written under a temporary
    // name and renamed when complete (a failed run leaves any old OUT.bag).
    radar_slam::refuseOutputOverInput(out, {in, o.config});
    radar_slam::AtomicOutput file(out);
    rosbag::Bag bag;
    try {
      bag.open(file.tempPath(), rosbag::bagmode::Write);
    } catch (const rosbag::BagException& e) {
      throw std::runtime_error(out + ": cannot write (" + e.what() + ")");
    }
    bag.setCompression(rosbag::compression::LZ4);
    radar_slam::CandumpToBagReport r;
    try {
      r = radar_slam::candumpToBag(in, bag, o);
    } catch (...) {
      bag.close();
      throw;
    }
    bag.close();
    file.commit();
    if (tty) std::fprintf(stderr, "\n");
    std::printf("candump_to_bag: %lu frames, %lu clouds (%lu points), %lu unit cycles (%lu short), %lu twists, %.1f s\n",
                (unsigned long)r.frames, (unsigned long)r.clouds, (unsigned long)r.points, (unsigned long)r.cycles,
                (unsigned long)r.short_cycles, (unsigned long)r.twists, r.end - r.start);
    if (o.ego_motion) {
      std::printf("  radar/ego_twist: %lu of %lu clouds\n", (unsigned long)r.ego_twists, (unsigned long)r.clouds);
      if (o.fusion.use_radar_velocity)
        std::printf("  odometry fused %lu radar estimates (%lu put in time order, %lu too late, %lu gated)\n",
                    (unsigned long)r.fusion.radar, (unsigned long)r.fusion.reordered, (unsigned long)r.fusion.too_late,
                    (unsigned long)r.fusion.gated);
      for (const auto& kv : r.ego_refused) std::printf("  ego-motion refused %-24s %lu\n", kv.first.c_str(), (unsigned long)kv.second);
    }
    // The books: every log line is a frame used, or rejected by a named reason.
    uint64_t rejected = 0;
    for (const auto& kv : r.rejected)
      if (kv.first != "time_backwards") rejected += kv.second;
    std::printf("books: %lu lines = %lu frames used (%lu padded beyond the DBC length) + %lu rejected by reason "
                "(%lu of them ignored by design)%s\n",
                (unsigned long)(r.frames + r.bad_lines), (unsigned long)r.used, (unsigned long)r.padded,
                (unsigned long)rejected, (unsigned long)r.ignored,
                r.used + rejected == r.frames + r.bad_lines ? "" : "  -- DO NOT BALANCE");
    for (const auto& kv : r.rejected) std::printf("  rejected %-32s %lu\n", kv.first.c_str(), (unsigned long)kv.second);
    for (const auto& e : r.first_errors) std::printf("  %s\n", e.c_str());
    for (const auto& w : r.warnings) std::fprintf(stderr, "candump_to_bag: warning: %s\n", w.c_str());
    std::printf("wrote %s\n", out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "candump_to_bag: %s\n", e.what());
    return 1;
  }
}
