// radar_slam_offline --bag IN.bag --out DIR [--config FILE] [--set key=value ...]
//                    [--converter ddaf|closest] [--no-deskew] [--scans-bag FILE] [--labels CSV]
#include "radar_slam/package_paths.h"
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <iostream>

#include "radar_slam/cli.h"
#include "radar_slam/output_file.h"
#include "radar_slam/offline/queued_sink.h"
#include "radar_slam/offline/run_offline.h"
#include "radar_slam/offline/slam_sink.h"
#include "radar_slam/slam/slam_options.h"

namespace {
const char* kHelp =
    "usage: radar_slam_offline --bag IN.bag --out DIR [options]\n"
    "\n"
    "Runs the radar-to-LaserScan converter (and the SLAM stage) on a recorded bag as\n"
    "fast as the CPU allows, with the same code as the nodes. A bag with no radar/points\n"
    "but sensor_msgs/LaserScan on `scan` (any 2-D scanner; range and field of view from\n"
    "the messages, the scan frame placed by /tf_static from base_link) and\n"
    "nav_msgs/Odometry on `odometry` (or /tf odom -> base_link) skips the converter\n"
    "stage (e.g. from scripts/carmen_to_bag). Writes into DIR:\n"
    "  trajectory.tum    base_link in map from SLAM at every scan (TUM: t x y z qx qy qz qw)\n"
    "  odometry.tum      base_link in odom from the bag's odometry\n"
    "  map.pgm, map.yaml the SLAM occupancy map (map_server format)\n"
    "  graph.graph       the pose graph (MRPT's VERTEX2/EDGE2 text format)\n"
    "  summary.json      detection counts (raw, standard, DDAF), SLAM figures, wall time,\n"
    "                    real-time factor; per decider the candidate constraints tried,\n"
    "                    accepted and rejected by which gate (also printed), and the\n"
    "                    odometry noise in use\n"
    "  decisions.log     one line per decision of the deciders (what, the figures, the gates)\n"
    "\n"
    "options:\n"
    "  --config FILE            vehicle configuration (default: config/tuktuk.yaml)\n"
    "  --converter ddaf|closest the converter that feeds SLAM and --scans-bag (default ddaf)\n"
    "  --set ddaf.KEY=VALUE     converter option (keys below)\n"
    "  --set slam.KEY=VALUE     SLAM option (keys below)\n"
    "  --set doppler.KEY=VALUE  Doppler ghost rejection before the converters (keys below)\n"
    "  --set ghost.KEY=VALUE    behind-a-surface ghost rejection after it, on the DDAF map (keys below)\n"
    "  --no-slam                the converter stage only\n"
    "  --scans-bag FILE         also write scan, ddaf/points, radar/points, odometry and tf to a bag\n"
    "  --labels CSV             the simulator's detection labels: adds ghost survival to summary.json\n"
    "  --no-deskew              SLAM stage: timing-blind conversion (as mrpt ros1bridge)\n"
    "  --stage-queue N          scans the converter stage may run ahead of the SLAM stage,\n"
    "                           which then runs on a thread of its own (default 64, 0..100000;\n"
    "                           0: both stages on one thread); the results are the same\n"
    "  -h, --help               this text\n";
}

int main(int argc, char** argv) {
  try {
    radar_slam::Cli cli(argc, argv, {"bag", "out", "config", "converter", "scans-bag", "labels", "stage-queue"},
                        {"no-deskew", "no-slam"}, {"set"});
    if (cli.help()) {
      std::cout << kHelp << "\n--set keys (default, unit):\n";
      radar_slam::printKeys(std::cout, "ddaf.", radar_slam::ConverterOptions::table().docs(false));
      radar_slam::printKeys(std::cout, "slam.", radar_slam::slam::slamOptionsTable().docs(false));
      radar_slam::printKeys(std::cout, "doppler.", radar_slam::DopplerFilterOptions::table().docs(false));
      radar_slam::printKeys(std::cout, "ghost.", radar_slam::BehindSurfaceOptions::table().docs(false));
      return 0;
    }
    radar_slam::OfflineOptions o;
    o.bag = cli.require("bag");
    o.out_dir = cli.require("out");
    o.config = cli.get("config", radar_slam::configDir() + "/tuktuk.yaml");
    radar_slam::ConverterOptions::table().set(o.converter, "converter", cli.get("converter", "ddaf"), "--");
    o.scans_bag = cli.get("scans-bag");
    o.labels = cli.get("labels");
    const long stage_queue = cli.getInt("stage-queue", 64);
    if (stage_queue < 0 || stage_queue > 100000)
      throw radar_slam::CliError("--stage-queue " + cli.get("stage-queue") + ": must be a whole number in [0, 100000]");
    radar_slam::slam::SlamOptions slam_options;
    slam_options.engine.ini_file = radar_slam::configDir() + "/graphslam.ini";
    if (cli.flag("no-deskew")) slam_options.deskew.deskew = false;
    for (const auto& kv : cli.all("set")) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw radar_slam::CliError("--set needs key=value, got '" + kv + "'");
      const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
      if (key.rfind("ddaf.", 0) == 0) {
        radar_slam::applyConverterSetting(o.converter, key.substr(5), value);
        if (key == "ddaf.scan_time") o.scan_time_set = true;
      } else if (key.rfind("slam.", 0) == 0) {
        radar_slam::applySlamSetting(slam_options, key.substr(5), value);
      } else if (key.rfind("doppler.", 0) == 0) {
        radar_slam::applyDopplerSetting(o.doppler, key.substr(8), value);
      } else if (key.rfind("ghost.", 0) == 0) {
        radar_slam::applyGhostSetting(o.ghost, key.substr(6), value);
      } else {
        throw radar_slam::CliError("--set " + key + ": unknown prefix (ddaf., slam., doppler. or ghost.)");
      }
    }
    try {
      o.converter.validate();
    } catch (const std::invalid_argument& e) {
      throw radar_slam::CliError(std::string("--set ddaf.* / --converter: ") + e.what());
    }
    try {
      radar_slam::slam::validateSlamOptions(slam_options);
    } catch (const radar_slam::slam::SlamConfigError& e) {
      throw radar_slam::CliError(std::string("--set slam.") + e.what());
    }
    // No output may replace an input (through a symlink or hard link either).
    // Nor may two outputs be one file (--scans-bag D/map.pgm and the map would replace each other).
    const std::vector<std::string> inputs{o.bag, o.labels, o.config};
    std::vector<std::pair<std::string, std::string>> outputs;
    for (const char* name : {"trajectory.tum", "odometry.tum", "map.pgm", "map.yaml", "graph.graph", "summary.json",
                             "decisions.log"})
      outputs.emplace_back("out", o.out_dir + "/" + name);
    outputs.emplace_back("scans-bag", o.scans_bag);
    for (const auto& out : outputs)
      if (!out.second.empty()) radar_slam::refuseOutputOverInput(out.second, inputs);
    radar_slam::refuseSharedOutputs(outputs);
    ::mkdir(o.out_dir.c_str(), 0755);
    struct stat sb;
    if (::stat(o.out_dir.c_str(), &sb) != 0 || !S_ISDIR(sb.st_mode))
      throw std::runtime_error(o.out_dir + ": cannot create the output directory");
    const bool tty = ::isatty(STDERR_FILENO);
    o.progress = [tty](double f) {
      if (!tty) return;
      const int w = 40, n = static_cast<int>(f * w + 0.5);
      std::fprintf(stderr, "\r[%.*s%*s] %5.1f %%", n, "========================================", w - n, "", 100 * f);
    };
    std::unique_ptr<radar_slam::SlamSink> slam;
    if (!cli.flag("no-slam")) {
      slam = std::make_unique<radar_slam::SlamSink>(slam_options, o.out_dir);
      slam->setDecisionLog(o.out_dir + "/decisions.log");
    }
    // The SLAM stage on its own thread, up to --stage-queue scans behind the
    // converter stage (declared after `slam`: stopped before it goes).
    std::unique_ptr<radar_slam::QueuedSink> queued;
    if (slam && stage_queue > 0) queued = std::make_unique<radar_slam::QueuedSink>(slam.get(), size_t(stage_queue));
    radar_slam::ScanSink* sink = queued ? static_cast<radar_slam::ScanSink*>(queued.get()) : slam.get();
    radar_slam::OfflineReport r = radar_slam::runOffline(o, sink);
    if (tty) std::fprintf(stderr, "\n");
    for (const auto& w : r.warnings) std::fprintf(stderr, "radar_slam_offline: warning: %s\n", w.c_str());
    if (r.bad_clouds || r.t_out_of_range || r.odometry_non_finite || r.odometry_refused || r.resets)
      std::fprintf(stderr,
                   "radar_slam_offline: refused %lu clouds, %lu points with t out of range, %lu odometry poses with "
                   "NaN/Inf, %lu other odometry poses; converter time resets %lu (summary.json \"dropped\")\n",
                   (unsigned long)r.bad_clouds, (unsigned long)r.t_out_of_range, (unsigned long)r.odometry_non_finite,
                   (unsigned long)r.odometry_refused, (unsigned long)r.resets);
    std::map<std::string, std::string> extra;
    const auto t_slam0 = std::chrono::steady_clock::now();
    if (sink) sink->finish(o.out_dir, extra);  // the queue's: the rest of the scans first
    r.wall_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_slam0).count();
    radar_slam::writeSummary(o.out_dir + "/summary.json", o, r, extra);
    if (r.input == "laser_scan")
      std::printf("radar_slam_offline: LaserScan bag: %lu scans, %lu valid beams (no converter stage); "
                  "%.1f s of data in %.2f s (%.0fx real time)\n",
                  (unsigned long)r.scans, (unsigned long)r.beams_valid, r.data_time, r.wall_time,
                  r.wall_time > 0 ? r.data_time / r.wall_time : 0.0);
    else
    std::printf("radar_slam_offline: %lu clouds, %lu raw detections -> standard %lu, DDAF %lu beams; %lu scans; "
                "%.1f s of data in %.2f s (%.0fx real time)\n",
                (unsigned long)r.clouds, (unsigned long)r.raw_detections, (unsigned long)r.beams_closest,
                (unsigned long)r.beams_ddaf, (unsigned long)r.scans, r.data_time, r.wall_time,
                r.wall_time > 0 ? r.data_time / r.wall_time : 0.0);
    if (slam) std::printf("%s", slam->decisionSummary().c_str());
    std::printf("wrote %s/{summary.json, odometry.tum%s}%s%s\n", o.out_dir.c_str(),
                slam ? ", trajectory.tum, map.pgm, map.yaml, graph.graph, decisions.log" : "", o.scans_bag.empty() ? "" : ", ",
                o.scans_bag.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "radar_slam_offline: %s\n", e.what());
    return 1;
  }
}
