// simulate_garage --scenario NAME --laps N --speed V --seed S --out DIR  (and --list)
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <vector>

#include "radar_slam/cli.h"
#include "radar_slam/package_paths.h"
#include "radar_slam/offline/bag_merge.h"
#include "radar_slam/offline/candump_to_bag.h"
#include "radar_slam/ros/conversions.h"
#include "radar_slam/sim/outputs.h"
#include "radar_slam/sim/scenario.h"
#include "radar_slam/sim/simulator.h"

namespace {
const char* kHelp =
    "usage: simulate_garage --scenario NAME [--laps N] [--speed V] [--seed S] [--set sim.KEY=VALUE ...] --out DIR\n"
    "       simulate_garage --list\n"
    "\n"
    "Simulates the tuk-tuk's four corner radars and its wheel-speed and yaw-rate\n"
    "sensors in a world from config/worlds/ and writes, in DIR:\n"
    "  NAME.candump          the whole bus (candump -l), encoded with the DBC\n"
    "  NAME.bag              candump_to_bag's output on that log plus /ground_truth/odom (in map)\n"
    "  NAME.gt.tum           ground-truth base_link poses (t x y z qx qy qz qw), odom frame\n"
    "  NAME.floorplan.pgm/.yaml  the true occupied geometry (map_server), same frame\n"
    "  NAME.labels.csv       stamp,unit,cycle,id,class,object per detection\n"
    "  NAME.json             counts by class and unit, lap times, distance, objects\n"
    "The same seed gives byte-identical files.\n"
    "\n"
    "  --scenario NAME   a scenario of config/worlds/scenarios.yaml (see --list)\n"
    "  --laps N          as --set sim.laps=N\n"
    "  --speed V         as --set sim.speed=V\n"
    "  --seed S          as --set sim.seed=S\n"
    "  --start-time T    as --set sim.start_time=T\n"
    "  --set sim.KEY=VALUE  a simulator option (keys below; applied after the options above)\n"
    "  --out DIR         output directory (created if missing)\n"
    "  --worlds DIR      world files (default: the package's config/worlds)\n"
    "  --config FILE     vehicle configuration (default: the package's config/tuktuk.yaml)\n"
    "  --no-detections   leave radar/detections out of the bag (smaller bags)\n"
    "  --list            list the scenarios and exit\n"
    "  -h, --help        this text\n"
    "\n"
    "On bad input (unknown scenario, a bad world file) it prints one line naming\n"
    "the file and field, exits with status 1 and leaves no output files.\n";

// Output files are written under temporary names and renamed at the end, so a
// failed run leaves nothing behind.
class Outputs {
 public:
  Outputs(const std::string& dir, const std::string& name) : dir_(dir), name_(name) {}
  ~Outputs() {
    if (!committed_)
      for (const auto& f : files_) std::remove(temp(f).c_str());
  }
  std::string temp(const std::string& ext) const { return dir_ + "/." + name_ + ext + ".part"; }
  std::string final(const std::string& ext) const { return dir_ + "/" + name_ + ext; }
  std::string add(const std::string& ext) {
    files_.push_back(ext);
    return temp(ext);
  }
  void commit() {
    for (const auto& f : files_)
      if (std::rename(temp(f).c_str(), final(f).c_str()) != 0)
        throw std::runtime_error(final(f) + ": cannot write (" + std::strerror(errno) + ")");
    committed_ = true;
  }

 private:
  std::string dir_, name_;
  std::vector<std::string> files_;
  bool committed_ = false;
};

void makeDirs(const std::string& d) {
  std::string cur;
  for (size_t i = 0; i <= d.size(); ++i) {
    if (i == d.size() || d[i] == '/') {
      if (!cur.empty() && ::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST)
        throw std::runtime_error(cur + ": cannot create the output directory (" + std::strerror(errno) + ")");
    }
    if (i < d.size()) cur += d[i];
  }
}

std::ofstream openOut(const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
  return f;
}

using namespace radar_slam;

// What the command line asks for.
struct Request {
  std::string worlds, scenario, out_dir, config;
  bool list = false, detections = true;
  sim::SimulatorOptions sim;
};

// One simulator option through its key table (parsing, bounds and the error
// text in one place); a refusal names the option as it was given.
void setOption(sim::SimulatorOptions& o, const std::string& key, const std::string& value, const std::string& given_as) {
  const std::string lead = "--set sim." + key;
  try {
    sim::SimulatorOptions::table().set(o, key, value, "--set sim.");
  } catch (const OptionError& e) {
    std::string m = e.what();  // "--set sim.KEY: ..."
    if (m.compare(0, lead.size(), lead) == 0) m = given_as + m.substr(lead.size());
    throw CliError(m);
  }
}

Request parseRequest(const Cli& cli) {
  if (!cli.positional().empty()) throw CliError("unexpected argument '" + cli.positional()[0] + "' (see --help)");
  Request r;
  r.worlds = cli.get("worlds", sim::defaultWorldsDir());
  r.list = cli.flag("list");
  if (r.list) return r;
  r.scenario = cli.require("scenario");
  r.out_dir = cli.require("out");
  r.config = cli.get("config", configDir() + "/tuktuk.yaml");
  r.detections = !cli.flag("no-detections");
  const std::pair<const char*, const char*> shorthand[] = {
      {"laps", "laps"}, {"speed", "speed"}, {"seed", "seed"}, {"start-time", "start_time"}};
  for (const auto& f : shorthand)
    if (cli.has(f.first)) setOption(r.sim, f.second, cli.get(f.first), std::string("option --") + f.first);
  for (const std::string& kv : cli.all("set")) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw CliError("--set needs sim.KEY=VALUE, got '" + kv + "'");
    const std::string key = kv.substr(0, eq);
    if (key.rfind("sim.", 0) != 0) throw CliError("--set " + key + ": unknown prefix (sim.)");
    setOption(r.sim, key.substr(4), kv.substr(eq + 1), "--set " + key);
  }
  return r;
}

// The progress line on a terminal.
struct Progress {
  bool tty = ::isatty(STDERR_FILENO);
  void operator()(const char* what, double f) const {
    if (tty) std::fprintf(stderr, "\rsimulate_garage: %-12s %5.1f %%", what, 100.0 * f);
  }
};

// 1. The bus log and the labels; the odometry samples for the ground truth.
sim::SimulationSummary writeBusAndLabels(sim::Simulator& simulator, Outputs& files, const std::string& candump_path,
                                         std::vector<sim::OdometrySample>* odometry, const Progress& progress) {
  std::ofstream can_out = openOut(candump_path);
  std::ofstream labels = openOut(files.add(".labels.csv"));
  labels << "stamp,unit,cycle,id,class,object\n";
  const sim::SimulationSummary sum =
      simulator.run(&can_out, &labels, odometry, [&](double f) { progress("simulating", f); });
  if (!can_out || !labels) throw std::runtime_error(candump_path + ": write failed");
  return sum;
}

// 2. Ground truth and floor plan.
void writeGroundTruthFiles(const sim::SimSetup& setup, const sim::Trajectory& traj, const Request& r, Outputs& files) {
  std::ofstream tum = openOut(files.add(".gt.tum"));
  sim::writeTum(traj, r.sim.start_time, 100.0, tum);
  std::ofstream pgm = openOut(files.add(".floorplan.pgm"));
  const std::string yaml =
      sim::writeFloorplan(setup.world, traj, sim::FloorplanOptions(), pgm, r.scenario + ".floorplan.pgm");
  std::ofstream y = openOut(files.add(".floorplan.yaml"));
  y << yaml;
}

// /ground_truth/odom: in the world frame, which the SLAM map frame (and odom)
// start on: shown in rviz against the map, not moved by the map -> odom correction.
std::vector<nav_msgs::Odometry> groundTruthMessages(const std::vector<sim::GroundTruthSample>& gt,
                                                    const VehicleConfig& vehicle) {
  std::vector<nav_msgs::Odometry> out;
  out.reserve(gt.size());
  for (const sim::GroundTruthSample& g : gt) {
    nav_msgs::Odometry msg;
    msg.header.stamp = ros_conv::toRos(g.t);
    msg.header.frame_id = vehicle.map_frame;
    msg.child_frame_id = vehicle.base_frame;
    msg.pose.pose.position.x = g.pose.x;
    msg.pose.pose.position.y = g.pose.y;
    msg.pose.pose.orientation.z = std::sin(0.5 * g.pose.yaw);
    msg.pose.pose.orientation.w = std::cos(0.5 * g.pose.yaw);
    msg.twist.twist.linear.x = g.speed;
    msg.twist.twist.angular.z = g.yaw_rate;
    out.push_back(msg);
  }
  return out;
}

// 3. The bag: candump_to_bag's engine on our own log into a scratch bag, then
// copied in time order together with /ground_truth/odom.
void writeBag(const Request& r, const std::string& candump_path, const std::vector<nav_msgs::Odometry>& gt,
              Outputs& files, const Progress& progress) {
  const std::string scratch = files.temp(".scratch.bag");
  struct Remove {
    std::string p;
    ~Remove() { std::remove(p.c_str()); }
  } remove_scratch{scratch};
  {
    rosbag::Bag bag;
    bag.open(scratch, rosbag::bagmode::Write);
    bag.setCompression(rosbag::compression::Uncompressed);
    CandumpToBagOptions co;
    co.config = r.config;
    co.write_detections = r.detections;
    co.progress = [&](double f) { progress("bag", f); };
    const CandumpToBagReport rep = candumpToBag(candump_path, bag, co);
    if (rep.bad_lines || !rep.first_errors.empty())
      throw std::runtime_error(candump_path + ": the aggregator rejected frames of the simulated log: " +
                               (rep.first_errors.empty() ? std::string("bad lines") : rep.first_errors.front()));
    bag.close();
  }
  rosbag::Bag in;
  in.open(scratch, rosbag::bagmode::Read);
  rosbag::Bag bag;
  bag.open(files.add(".bag"), rosbag::bagmode::Write);
  bag.setCompression(rosbag::compression::LZ4);
  copyWithOdometry(in, bag, "/ground_truth/odom", gt);
  bag.close();
  in.close();
}

void printOutcome(const Request& r, const sim::SimulationSummary& sum) {
  std::printf("simulate_garage: %s: %d lap(s), %.1f m in %.1f s; %llu detections (direct %llu, multibounce %llu, "
              "mirror %llu, clutter %llu), %.1f per unit cycle; wrote %s/%s.*\n",
              r.scenario.c_str(), r.sim.laps, sum.distance, sum.end - sum.start,
              static_cast<unsigned long long>(sum.detections), static_cast<unsigned long long>(sum.by_class[0]),
              static_cast<unsigned long long>(sum.by_class[1]), static_cast<unsigned long long>(sum.by_class[2]),
              static_cast<unsigned long long>(sum.by_class[3]),
              sum.unit_cycles ? static_cast<double>(sum.detections) / sum.unit_cycles : 0.0, r.out_dir.c_str(),
              r.scenario.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  try {
    Cli cli(argc, argv, {"scenario", "laps", "speed", "seed", "out", "worlds", "config", "start-time"},
            {"list", "no-detections"}, {"set"});
    if (cli.help()) {
      std::cout << kHelp << "\n--set keys (default, unit):\n";
      printKeys(std::cout, "sim.", sim::SimulatorOptions::table().docs(false));
      return 0;
    }
    const Request r = parseRequest(cli);
    if (r.list) {
      for (const auto& s : sim::loadScenarios(r.worlds)) std::printf("%-32s %s\n", s.name.c_str(), s.description.c_str());
      return 0;
    }
    const VehicleConfig vehicle = loadVehicleConfig(r.config);
    const can::RadarProtocol protocol = can::RadarProtocol::load(vehicle.dbc_file, vehicle.mapping_file);
    const sim::SimSetup setup = sim::loadSetup(r.worlds, r.scenario, vehicle, static_cast<uint64_t>(r.sim.seed));
    sim::Simulator simulator(setup, vehicle, protocol, r.sim);

    makeDirs(r.out_dir);
    Outputs files(r.out_dir, r.scenario);
    const Progress progress;
    const std::string candump_path = files.add(".candump");
    std::vector<sim::OdometrySample> odometry;
    const sim::SimulationSummary sum = writeBusAndLabels(simulator, files, candump_path, &odometry, progress);
    const sim::Trajectory& traj = simulator.trajectory();
    writeGroundTruthFiles(setup, traj, r, files);
    writeBag(r, candump_path, groundTruthMessages(sim::groundTruthAt(traj, odometry, r.sim.start_time), vehicle), files,
             progress);
    {  // 4. The summary.
      std::ofstream js = openOut(files.add(".json"));
      sim::writeSummaryJson(setup, vehicle, r.sim, sum, js);
    }
    files.commit();
    if (progress.tty) std::fprintf(stderr, "\n");
    printOutcome(r, sum);
    // Moving objects (a scenario with movers, e.g. garage_cars1_moving): their detections are class "moving".
    if (!setup.world.movers.empty())
      std::printf("simulate_garage: %zu moving object(s): %llu detections of class moving\n", setup.world.movers.size(),
                  static_cast<unsigned long long>(sum.by_class[static_cast<int>(sim::DetectionClass::kMoving)]));
    return 0;
  } catch (const std::exception& e) {
    if (::isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "simulate_garage: %s\n", e.what());
    return 1;
  }
}
