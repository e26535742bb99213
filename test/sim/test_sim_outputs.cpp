// simulate_garage end to end: determinism (same seed, same bytes), the label
// join with the bag's radar/points, ground truth and floor plan in one frame,
// and the bag validator on the result and on a broken bag.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "radar_slam/ros/conversions.h"

namespace fs = std::filesystem;
using namespace radar_slam;

namespace {
const std::string kScenario = "garage_cars1_reflectors_low";
const char* kExt[] = {".candump", ".bag", ".gt.tum", ".floorplan.pgm", ".floorplan.yaml", ".labels.csv", ".json"};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

int run(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

fs::path tempDir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("radar_slam_sim_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// One lap at 5 m/s (a short run), simulated once for all tests here.
const fs::path& simulated() {
  static const fs::path d = [] {
    const fs::path out = tempDir("a");
    const std::string cmd = std::string(SIMULATE_GARAGE) + " --scenario " + kScenario +
                            " --laps 1 --speed 5 --seed 7 --out " + out.string() + " > /dev/null";
    EXPECT_EQ(run(cmd), 0);
    return out;
  }();
  return d;
}

std::string file(const std::string& ext) { return (simulated() / (kScenario + ext)).string(); }
}  // namespace

TEST(SimOutputs, SameSeedGivesByteIdenticalFiles) {
  const fs::path b = tempDir("b"), c = tempDir("c");
  ASSERT_EQ(run(std::string(SIMULATE_GARAGE) + " --scenario " + kScenario + " --laps 1 --speed 5 --seed 7 --out " +
                b.string() + " > /dev/null"),
            0);
  ASSERT_EQ(run(std::string(SIMULATE_GARAGE) + " --scenario " + kScenario + " --laps 1 --speed 5 --seed 8 --out " +
                c.string() + " > /dev/null"),
            0);
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(simulated())) {
    (void)e;
    ++n;
  }
  EXPECT_EQ(n, 7u);  // and no temporary files left
  for (const char* ext : kExt) {
    const std::string a = slurp(file(ext)), other = slurp(b / (kScenario + ext));
    ASSERT_FALSE(a.empty()) << ext;
    // The bag too: rosbag writes no wall-clock time, and every stamp is ours.
    EXPECT_TRUE(a == other) << ext << " differs between two runs with the same seed";
  }
  EXPECT_NE(slurp(file(".candump")), slurp(c / (kScenario + ".candump")));
  EXPECT_NE(slurp(file(".labels.csv")), slurp(c / (kScenario + ".labels.csv")));
  EXPECT_EQ(slurp(file(".floorplan.pgm")), slurp(c / (kScenario + ".floorplan.pgm")));  // the world is the same
  fs::remove_all(b);
  fs::remove_all(c);
}

// Every point of radar/points has exactly one label: (unit, header.stamp + t)
// names the unit's measurement cycle and its rank among that unit's points the id.
TEST(SimOutputs, LabelsJoinTheBagsRadarPoints) {
  std::map<std::pair<int, int64_t>, std::vector<std::string>> labels;  // (unit, stamp us) -> classes by id
  std::ifstream in(file(".labels.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "stamp,unit,cycle,id,class,object");
  size_t n_labels = 0;
  std::map<std::string, size_t> by_class;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string stamp, unit, cycle, id, cls, obj;
    std::getline(ss, stamp, ',');
    std::getline(ss, unit, ',');
    std::getline(ss, cycle, ',');
    std::getline(ss, id, ',');
    std::getline(ss, cls, ',');
    std::getline(ss, obj, ',');
    const int64_t us = std::llround(std::stod(stamp) * 1e6);
    auto& v = labels[{std::stoi(unit), us}];
    EXPECT_EQ(std::stoul(id), v.size()) << line;  // ids 0..N-1 in order
    v.push_back(cls);
    ++n_labels;
    ++by_class[cls];
  }
  ASSERT_GT(n_labels, 10000u);
  EXPECT_EQ(by_class.size(), 4u);

  rosbag::Bag bag(file(".bag"));
  size_t points = 0, unmatched = 0;
  std::map<std::pair<int, int64_t>, size_t> seen;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("radar/points"))) {
    const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    ASSERT_TRUE(msg);
    Cloud c;
    ros_conv::CloudReadStats st;
    ASSERT_TRUE(ros_conv::fromPointCloud2(*msg, c, st, nullptr));
    std::map<std::pair<int, int64_t>, size_t> rank;
    for (const RadarPoint& p : c.points) {
      const int64_t us = std::llround((msg->header.stamp.toSec() + p.t) * 1e6);
      const std::pair<int, int64_t> key{p.unit, us};
      const size_t id = rank[key]++;
      const auto it = labels.find(key);
      if (it == labels.end() || id >= it->second.size()) {
        ++unmatched;
        continue;
      }
      ++points;
    }
    for (const auto& kv : rank) seen[kv.first] += kv.second;
  }
  EXPECT_EQ(unmatched, 0u);
  EXPECT_EQ(points, n_labels);
  for (const auto& kv : labels) EXPECT_EQ(seen[kv.first], kv.second.size());
}

TEST(SimOutputs, GroundTruthStartsAtTheOdomOriginAndLapsClose) {
  std::ifstream tum(file(".gt.tum"));
  std::string first, line, last;
  std::getline(tum, first);
  while (std::getline(tum, line)) last = line;
  double t, x, y, z, qx, qy, qz, qw;
  std::istringstream(first) >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
  EXPECT_DOUBLE_EQ(t, 1700000000.0);
  EXPECT_EQ(x, 0.0);
  EXPECT_EQ(y, 0.0);
  EXPECT_EQ(qz, 0.0);
  EXPECT_EQ(qw, 1.0);
  std::istringstream(last) >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
  EXPECT_LT(std::hypot(x, y), 0.05);  // one closed lap
  // The bag's ground truth is the same trajectory.
  rosbag::Bag bag(file(".bag"));
  size_t n = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/ground_truth/odom"))) {
    const auto o = m.instantiate<nav_msgs::Odometry>();
    ASSERT_TRUE(o);
    EXPECT_EQ(o->header.frame_id, "map");  // the world frame the SLAM map starts on
    EXPECT_EQ(o->child_frame_id, "base_link");
    if (n++ == 0) {
      EXPECT_NEAR(std::hypot(o->pose.pose.position.x, o->pose.pose.position.y), 0.0, 1e-9);
    }
  }
  EXPECT_GT(n, 1000u);
}

// The floor plan is in the ground-truth frame: the start pose (origin) is
// free, the corrugated north wall 23 m to its left (y = 32 - 9) is occupied.
TEST(SimOutputs, FloorplanIsInTheGroundTruthFrame) {
  const std::string yaml = slurp(file(".floorplan.yaml"));
  double res = 0, ox = 0, oy = 0;
  ASSERT_EQ(std::sscanf(yaml.substr(yaml.find("\nresolution:") + 1).c_str(), "resolution: %lf", &res), 1);
  ASSERT_EQ(std::sscanf(yaml.substr(yaml.find("\norigin:") + 1).c_str(), "origin: [%lf, %lf", &ox, &oy), 2);
  EXPECT_NE(yaml.find("image: " + kScenario + ".floorplan.pgm"), std::string::npos);
  const std::string pgm = slurp(file(".floorplan.pgm"));
  int w = 0, h = 0, maxv = 0, off = 0;
  ASSERT_EQ(std::sscanf(pgm.c_str(), "P5\n%d %d\n%d\n%n", &w, &h, &maxv, &off), 3);
  ASSERT_EQ(pgm.size(), static_cast<size_t>(off) + static_cast<size_t>(w) * h);
  auto cell = [&](double x, double y) {
    const int i = static_cast<int>(std::floor((x - ox) / res)), j = static_cast<int>(std::floor((y - oy) / res));
    return static_cast<unsigned char>(pgm[static_cast<size_t>(off) + static_cast<size_t>(h - 1 - j) * w + i]);
  };
  EXPECT_EQ(cell(0.0, 0.0), 254);
  EXPECT_EQ(cell(5.0, 23.0), 0);   // north wall
  EXPECT_EQ(cell(5.0, 21.0), 254);
  EXPECT_EQ(cell(-12.0 + 0.05, 3.0), 0);  // west wall (x = 0 in the world)
}

TEST(SimOutputs, ValidatorAcceptsTheSimulatedBag) {
  const std::string cmd = std::string(SCRIPTS_DIR) + "/validate_bag " + file(".bag") + " > /dev/null";
  EXPECT_EQ(run(cmd), 0);
}

// A bag with a cloud stamp going backwards, a gap, NaN points and a frame with no tf.
TEST(SimOutputs, ValidatorReportsABrokenBag) {
  const fs::path d = tempDir("broken");
  const std::string path = (d / "broken.bag").string();
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    Cloud c;
    c.points.resize(3);
    for (int i = 0; i < 40; ++i) {
      double t = 100.0 + 0.05 * i;
      if (i == 20) t -= 0.2;  // backwards
      if (i > 30) t += 3.0;   // a gap
      c.stamp = t;
      c.points[1].x = (i == 10) ? std::numeric_limits<float>::quiet_NaN() : 1.0f;
      bag.write("radar/points", ros_conv::toRos(100.0 + 0.05 * i + (i > 30 ? 3.0 : 0.0)),
                ros_conv::toPointCloud2(c, i == 5 ? "radar_nowhere" : "base_link"));
      tf2_msgs::TFMessage tf;
      tf.transforms.push_back(ros_conv::toTransform({0, 0, 0}, t, "odom", "base_link"));
      bag.write("/tf", ros_conv::toRos(100.0 + 0.05 * i + (i > 30 ? 3.0 : 0.0)), tf);
    }
  }
  const std::string out = (d / "report.txt").string();
  EXPECT_EQ(run(std::string(SCRIPTS_DIR) + "/validate_bag " + path + " > " + out), 1);
  const std::string rep = slurp(out);
  for (const char* kind : {"time_backwards", "gap", "nan_points", "missing_tf"})
    EXPECT_NE(rep.find(std::string("PROBLEM ") + kind), std::string::npos) << kind << "\n" << rep;
  EXPECT_EQ(run(std::string(SCRIPTS_DIR) + "/validate_bag --help > /dev/null"), 0);
  EXPECT_EQ(run(std::string(SCRIPTS_DIR) + "/validate_bag " + (d / "missing.bag").string() + " > /dev/null 2>&1"), 2);
  fs::remove_all(d);
}

// The figure script joins every point with its label and writes a PNG.
TEST(SimOutputs, PlotDetectionsLabelsEveryPoint) {
  const fs::path d = tempDir("plot");
  const std::string png = (d / "p.png").string(), err = (d / "err.txt").string();
  const std::string prefix = (simulated() / kScenario).string();
  ASSERT_EQ(run(std::string(SCRIPTS_DIR) + "/plot_detections " + prefix + " --out " + png + " > /dev/null 2> " + err), 0);
  EXPECT_GT(fs::file_size(png), 10000u);
  EXPECT_EQ(slurp(err).find("without a label"), std::string::npos) << slurp(err);
  fs::remove_all(d);
}
