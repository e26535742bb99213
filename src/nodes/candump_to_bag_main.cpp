// candump_to_bag [--config FILE] IN.candump OUT.bag
#include <ros/package.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "radar_slam/cli.h"
#include "radar_slam/output_file.h"
#include "radar_slam/offline/candump_to_bag.h"

namespace {
const char* kHelp =
    "usage: candump_to_bag [--config FILE] [--no-detections] IN.candump OUT.bag\n"
    "\n"
    "Runs the CAN aggregator and the odometry EKF offline (no ROS master) on a\n"
    "candump -l log and writes a bag with radar/points, radar/detections,\n"
    "vehicle/twist, odometry, /tf (odom->base_link) and /tf_static.\n"
    "\n"
    "  --config FILE     vehicle configuration (default: the package's config/tuktuk.yaml)\n"
    "  --no-detections   leave out radar/detections (smaller bags)\n"
    "  -h, --help        this text\n"
    "\n"
    "Malformed log lines and rejected frames are counted by reason and reported.\n"
    "The exit status is non-zero, and OUT.bag is not written, when the input cannot\n"
    "be read (missing, a truncated or corrupt .gz) or OUT.bag is the input itself.\n";
}

int main(int argc, char** argv) {
  try {
    radar_slam::Cli cli(argc, argv, {"config"}, {"no-detections"});
    if (cli.help()) {
      std::cout << kHelp;
      return 0;
    }
    if (cli.positional().size() != 2) throw radar_slam::CliError("expected IN.candump and OUT.bag (see --help)");
    radar_slam::CandumpToBagOptions o;
    o.config = cli.get("config", ros::package::getPath("radar_slam") + "/config/tuktuk.yaml");
    o.write_detections = !cli.flag("no-detections");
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
