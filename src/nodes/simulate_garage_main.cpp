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
#include "radar_slam/offline/candump_to_bag.h"
#include "radar_slam/ros/conversions.h"
#include "radar_slam/sim/outputs.h"
#include "radar_slam/sim/scenario.h"
#include "radar_slam/sim/simulator.h"

namespace {
const char* kHelp =
    "usage: simulate_garage --scenario NAME [--laps N] [--speed V] [--seed S] --out DIR\n"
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
    "  --laps N          laps of the route (default 1)\n"
    "  --speed V         cruise speed in m/s, 0.2 to 8 (default: the route's, 2.5)\n"
    "  --seed S          random seed (default 1)\n"
    "  --out DIR         output directory (created if missing)\n"
    "  --worlds DIR      world files (default: the package's config/worlds)\n"
    "  --config FILE     vehicle configuration (default: the package's config/tuktuk.yaml)\n"
    "  --start-time T    time of the first sample, s since the epoch (default 1700000000)\n"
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
}  // namespace

int main(int argc, char** argv) {
  using namespace radar_slam;
  try {
    Cli cli(argc, argv, {"scenario", "laps", "speed", "seed", "out", "worlds", "config", "start-time"},
            {"list", "no-detections"});
    if (cli.help()) {
      std::cout << kHelp;
      return 0;
    }
    if (!cli.positional().empty()) throw CliError("unexpected argument '" + cli.positional()[0] + "' (see --help)");
    const std::string worlds = cli.get("worlds", sim::defaultWorldsDir());
    if (cli.flag("list")) {
      for (const auto& s : sim::loadScenarios(worlds)) std::printf("%-32s %s\n", s.name.c_str(), s.description.c_str());
      return 0;
    }
    const std::string name = cli.require("scenario");
    const std::string out_dir = cli.require("out");
    sim::SimulatorOptions so;
    so.laps = static_cast<int>(cli.getInt("laps", 1));
    so.speed = cli.getDouble("speed", 0.0);
    const long seed = cli.getInt("seed", 1);
    if (seed < 0) throw CliError("option --seed needs a non-negative integer");
    so.seed = static_cast<uint64_t>(seed);
    so.start_time = cli.getDouble("start-time", so.start_time);
    if (so.laps < 1 || so.laps > 1000) throw CliError("option --laps must be 1..1000");
    // --speed 0.001 once wrote ~33 h of data without a word.
    if (cli.has("speed") && !(so.speed >= 0.2 && so.speed <= so.max_speed))
      throw CliError("option --speed must be in [0.2, 8] m/s");
    if (!(std::isfinite(so.start_time) && so.start_time >= 1.0 && so.start_time <= 4e9))
      throw CliError("option --start-time must be in [1, 4e9] s since the epoch");

    const std::string config = cli.get("config", configDir() + "/tuktuk.yaml");
    const VehicleConfig vehicle = loadVehicleConfig(config);
    const can::RadarProtocol protocol = can::RadarProtocol::load(vehicle.dbc_file, vehicle.mapping_file);
    const sim::SimSetup setup = sim::loadSetup(worlds, name, vehicle, so.seed);
    sim::Simulator simulator(setup, vehicle, protocol, so);

    makeDirs(out_dir);
    Outputs files(out_dir, name);
    const bool tty = ::isatty(STDERR_FILENO);
    auto progress = [tty](const char* what, double f) {
      if (tty) std::fprintf(stderr, "\rsimulate_garage: %-12s %5.1f %%", what, 100.0 * f);
    };

    // 1. The bus log and the labels.
    sim::SimulationSummary sum;
    std::vector<sim::OdometrySample> odo;
    const std::string candump_path = files.add(".candump");
    {
      std::ofstream can_out = openOut(candump_path);
      std::ofstream labels = openOut(files.add(".labels.csv"));
      labels << "stamp,unit,cycle,id,class,object\n";
      sum = simulator.run(&can_out, &labels, &odo, [&](double f) { progress("simulating", f); });
      if (!can_out || !labels) throw std::runtime_error(candump_path + ": write failed");
    }
    const sim::Trajectory& traj = simulator.trajectory();
    // 2. Ground truth and floor plan.
    {
      std::ofstream tum = openOut(files.add(".gt.tum"));
      sim::writeTum(traj, so.start_time, 100.0, tum);
      std::ofstream pgm = openOut(files.add(".floorplan.pgm"));
      const std::string yaml = sim::writeFloorplan(setup.world, traj, sim::FloorplanOptions(), pgm, name + ".floorplan.pgm");
      std::ofstream y = openOut(files.add(".floorplan.yaml"));
      y << yaml;
    }
    // 3. The bag: candump_to_bag's engine on our own log into a scratch bag,
    // then copied in time order together with /ground_truth/odom, so that a
    // time-ordered reader (rosbag play, our offline tools) reads every chunk once.
    {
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
        co.config = config;
        co.write_detections = !cli.flag("no-detections");
        co.progress = [&](double f) { progress("bag", f); };
        const CandumpToBagReport rep = candumpToBag(candump_path, bag, co);
        if (rep.bad_lines || !rep.first_errors.empty())
          throw std::runtime_error(candump_path + ": the aggregator rejected frames of the simulated log: " +
                                   (rep.first_errors.empty() ? std::string("bad lines") : rep.first_errors.front()));
        bag.close();
      }
      std::vector<nav_msgs::Odometry> gt;
      for (const sim::OdometrySample& s : odo) {
        const sim::MotionState m = traj.at(s.t - so.start_time);
        const Pose2D p = sim::toGroundTruthFrame(traj, m.pose);
        nav_msgs::Odometry msg;
        msg.header.stamp = ros_conv::toRos(s.t);
        // The world frame, which the SLAM map frame (and odom) start on: shown
        // in rviz against the map, not moved by the map -> odom correction.
        msg.header.frame_id = vehicle.map_frame;
        msg.child_frame_id = vehicle.base_frame;
        msg.pose.pose.position.x = p.x;
        msg.pose.pose.position.y = p.y;
        msg.pose.pose.orientation.z = std::sin(0.5 * p.yaw);
        msg.pose.pose.orientation.w = std::cos(0.5 * p.yaw);
        msg.twist.twist.linear.x = m.speed;
        msg.twist.twist.angular.z = m.yaw_rate;
        gt.push_back(msg);
      }
      rosbag::Bag in;
      in.open(scratch, rosbag::bagmode::Read);
      rosbag::Bag bag;
      bag.open(files.add(".bag"), rosbag::bagmode::Write);
      bag.setCompression(rosbag::compression::LZ4);
      size_t g = 0;
      for (const rosbag::MessageInstance& m : rosbag::View(in)) {
        for (; g < gt.size() && gt[g].header.stamp < m.getTime(); ++g)
          bag.write("/ground_truth/odom", gt[g].header.stamp, gt[g]);
        bag.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
      }
      for (; g < gt.size(); ++g) bag.write("/ground_truth/odom", gt[g].header.stamp, gt[g]);
      bag.close();
      in.close();
    }
    // 4. The summary.
    {
      std::ofstream js = openOut(files.add(".json"));
      sim::writeSummaryJson(setup, vehicle, so, sum, js);
    }
    files.commit();
    if (tty) std::fprintf(stderr, "\n");
    std::printf("simulate_garage: %s: %d lap(s), %.1f m in %.1f s; %llu detections (direct %llu, multibounce %llu, "
                "mirror %llu, clutter %llu), %.1f per unit cycle; wrote %s/%s.*\n",
                name.c_str(), so.laps, sum.distance, sum.end - sum.start, static_cast<unsigned long long>(sum.detections),
                static_cast<unsigned long long>(sum.by_class[0]), static_cast<unsigned long long>(sum.by_class[1]),
                static_cast<unsigned long long>(sum.by_class[2]), static_cast<unsigned long long>(sum.by_class[3]),
                sum.unit_cycles ? static_cast<double>(sum.detections) / sum.unit_cycles : 0.0, out_dir.c_str(),
                name.c_str());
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
