// rostest: faults at the level of the running nodes. One binary,
// three launch files, each running one test (--gtest_filter in the .test):
//  - node_fault_silent_radar.test: can_aggregator, started here on the first
//    6 s of the bundled lap's CAN log with FR silent from 2 s on.
//  - node_fault_tf.test: the ddaf node; this test is its tf and its clouds,
//    and stops tf for a while.
//  - node_fault_can_down.test: can_aggregator, started here on a SocketCAN
//    interface that cannot be opened.
//  - node_fault_landmarks_tf.test: radar_landmarks in map; this test is its
//    tf map -> odom and its ddaf/points, and stops tf for a while.
//  - node_fault_landmarks_path.test: radar_landmarks placing its landmarks by
//    a trajectory this test publishes, and moves as a loop closure would.
//  - node_fault_loop.test: rosbag play -l of the bundled bag's first seconds,
//    looping, through ddaf, radar_landmarks and mrpt_graphslam.
// Waits have generous limits; nothing here asserts a speed.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nav_msgs/Path.h>
#include <radar_slam/RadarDetectionArray.h>
#include <radar_slam/RadarLandmarkArray.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <signal.h>
#include <sys/wait.h>
#include <tf2_ros/transform_broadcaster.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/can/candump.h"
#include "radar_slam/can/candump_source.h"
#include "radar_slam/ros/conversions.h"

#include "diagnostics.h"
#include "wait_for.h"

using namespace radar_slam;
using diagnostic_msgs::DiagnosticStatus;

namespace {

// A child process, interrupted (SIGINT, as roslaunch does) and reaped on destruction.
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv) {
    pid_ = fork();
    if (pid_ == 0) {
      std::vector<char*> a;
      for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
      a.push_back(nullptr);
      execv(a[0], a.data());
      std::perror(a[0]);
      _exit(127);
    }
  }
  ~Child() {
    if (pid_ <= 0) return;
    kill(pid_, SIGINT);
    int st = 0;
    for (int i = 0; i < 500 && waitpid(pid_, &st, WNOHANG) == 0; ++i) usleep(10000);
    if (waitpid(pid_, &st, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &st, 0);
    }
  }
  bool started() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

const std::string kConfig = std::string(CONFIG_DIR) + "/tuktuk.yaml";
const std::string kLog = std::string(CONFIG_DIR) + "/../bags/garage_cars1_reflectors_low.candump.gz";

// A radar unit's own output (RadarState, cluster and object frames, VersionID;
// ARS408 ids are the sensor-0 id + 0x10 * sensor id), not the vehicle's frames
// to it (SpeedInformation 0x300, YawRateInformation 0x301, RadarCfg 0x200).
bool fromSensor(const can::Received& r, int sensor) {
  const uint32_t id = r.frame.id;
  if (id < 0x200 || id > 0x7FF || int((id >> 4) & 0x7) != sensor) return false;
  const uint32_t base = id & ~0x70u;
  return base != 0x300 && base != 0x301 && base != 0x200;
}

}  // namespace

// One radar of four stops: /diagnostics names it at ERROR ("silent"), the
// other three stay OK and keep publishing their cycles, and the node's counts
// at the end are exactly those of the log it read.
TEST(NodeFaults, SilentRadarIsNamedAndTheOthersGoOn) {
  const int fr = 1;  // units[1] is FR, sensor id 1
  const double span = 6.0, silent_from = 2.0;
  std::vector<can::Received> frames;
  {
    can::CandumpSource src({kLog, false, 1.0});
    can::Received r;
    int64_t t0 = -1;
    size_t dropped = 0;
    while (src.read(r, 0.0) == can::FrameSource::Result::kFrame) {
      if (t0 < 0) t0 = r.stamp_us;
      const double t = (r.stamp_us - t0) * 1e-6;
      if (t >= span) break;
      if (t >= silent_from && fromSensor(r, fr)) {
        ++dropped;
        continue;
      }
      frames.push_back(r);
    }
    ASSERT_GT(dropped, 500u);
  }
  const std::string path = ::testing::TempDir() + "/silent_fr_" + std::to_string(getpid()) + ".candump";
  {
    std::ofstream f(path);
    for (const auto& r : frames) f << can::formatLogLine(r) << "\n";
    ASSERT_TRUE(f.good());
  }
  // The oracles: Cluster_0_Status frames per unit (one per cycle) in the log
  // the node reads, and the ROS-free aggregator on the same frames.
  VehicleConfig config = loadVehicleConfig(kConfig);
  can::RadarProtocol protocol = can::RadarProtocol::load(config.dbc_file, config.mapping_file);
  Aggregator agg(config, protocol, config.aggregation);
  Aggregator::Output out;
  std::vector<uint64_t> status_frames(config.units.size(), 0);
  for (const auto& r : frames) {
    agg.push(r, out);
    out.clear();
    for (size_t u = 0; u < config.units.size(); ++u)
      status_frames[u] += r.frame.id == 0x600u + 0x10u * uint32_t(config.units[u].sensor_id);
  }
  agg.finish(out);
  const AggregatorStats core = agg.stats();

  ros::NodeHandle nh;
  Diagnostics diag(nh);
  std::mutex m;
  std::map<std::string, size_t> detections_after_silence;  // by frame_id
  std::atomic<bool> silent_seen{false};
  auto det_sub = nh.subscribe<radar_slam::RadarDetectionArray>(
      "radar/detections", 200, [&](const radar_slam::RadarDetectionArray::ConstPtr& a) {
        std::lock_guard<std::mutex> l(m);
        if (silent_seen) ++detections_after_silence[a->header.frame_id];
      });
  Child node({AGGREGATOR_BIN, "__name:=can_aggregator", "_candump_file:=" + path, "_realtime:=true",
              "_config:=" + kConfig});
  ASSERT_TRUE(node.started());

  // While it replays: FR at ERROR, "silent", the others OK.
  ASSERT_TRUE(waitFor(
      [&] {
        return diag.has("Radar FR") && diag.get("Radar FR").level == DiagnosticStatus::ERROR &&
               diag.get("Radar FR").message.find("silent") != std::string::npos;
      },
      30.0))
      << diag.get("Radar FR").message;
  const auto fr_silent = diag.get("Radar FR");
  EXPECT_EQ(Diagnostics::count(fr_silent, "cycles"), status_frames[fr]);
  silent_seen = true;
  const std::string names[] = {"Radar FL", "Radar FR", "Radar RL", "Radar RR"};
  for (int u : {0, 2, 3}) {
    const auto s = diag.get(names[u]);
    EXPECT_EQ(s.level, DiagnosticStatus::OK) << names[u] << ": " << s.message;
  }
  // Until the end of the log: the three keep publishing their cycles, FR none.
  ASSERT_TRUE(waitFor([&] { return diag.get("CAN aggregator").message == "replay finished"; }, 30.0))
      << diag.get("CAN aggregator").message;
  {
    std::lock_guard<std::mutex> l(m);
    for (int u : {0, 2, 3}) EXPECT_GT(detections_after_silence[config.units[u].frame_id], 5u) << names[u];
    EXPECT_EQ(detections_after_silence[config.units[fr].frame_id], 0u);
  }
  // The books: every frame of the log, every cycle of every unit.
  const auto agg_diag = diag.get("CAN aggregator");
  EXPECT_EQ(Diagnostics::count(agg_diag, "frames"), frames.size());
  EXPECT_EQ(Diagnostics::count(agg_diag, "clouds"), core.clouds);
  for (size_t u = 0; u < config.units.size(); ++u) {
    const auto s = diag.get(names[u]);
    EXPECT_EQ(Diagnostics::count(s, "cycles"), status_frames[u]) << names[u];
    EXPECT_EQ(Diagnostics::count(s, "cycles"), core.units[u].cycles) << names[u];
    EXPECT_EQ(Diagnostics::count(s, "clouds without this unit"), core.units[u].missing_in_cloud) << names[u];
  }
  EXPECT_GT(core.units[fr].missing_in_cloud, 40u);  // ~20 Hz clouds over the 4 s without FR
  EXPECT_EQ(core.units[0].missing_in_cloud, 0u);
}

// The live CAN source down: can_aggregator on a SocketCAN interface that
// cannot be opened (this kernel has no AF_CAN; a kernel with it has no such
// interface). The node does not die or block: /diagnostics goes on at 1 Hz,
// the aggregator's status is ERROR naming the interface, how long it has been
// down and the next retry, and it stays so while the node retries with its
// back-off. (Recovery, with frames resuming and the books, is
// test_source_failure's, over socketpairs with the same source and loop.)
TEST(NodeFaults, CanInterfaceDownIsAnErrorNamingItAndTheNodeRetries) {
  ros::NodeHandle nh;
  Diagnostics diag(nh);
  const std::string iface = "rs_test_can0";
  Child node({AGGREGATOR_BIN, "__name:=can_aggregator", "_config:=" + kConfig, "_interfaces:=[" + iface + "]",
              "_reconnect_min:=0.2", "_reconnect_max:=1.0"});
  ASSERT_TRUE(node.started());
  const std::string named = "CAN interface '" + iface + "' down";
  ASSERT_TRUE(waitFor(
      [&] {
        return diag.has("CAN aggregator") && diag.get("CAN aggregator").level == DiagnosticStatus::ERROR &&
               diag.get("CAN aggregator").message.find(named) != std::string::npos;
      },
      30.0))
      << diag.get("CAN aggregator").message;
  const auto first = diag.get("CAN aggregator");
  EXPECT_NE(first.message.find("next retry in"), std::string::npos) << first.message;
  EXPECT_NE(Diagnostics::value(first, "source down").find(named), std::string::npos);
  EXPECT_EQ(Diagnostics::count(first, "frames"), 0u);
  // Three more diagnostics later: still ERROR, still named, down for longer.
  const size_t arrays = diag.arrays();
  ASSERT_TRUE(waitFor([&] { return diag.arrays() >= arrays + 3; }, 30.0)) << "no /diagnostics: the node blocked";
  const auto later = diag.get("CAN aggregator");
  EXPECT_EQ(later.level, DiagnosticStatus::ERROR) << later.message;
  EXPECT_NE(later.message.find(named), std::string::npos) << later.message;
  auto downFor = [](const std::string& m) {
    const size_t at = m.find(" for ");
    return at == std::string::npos ? -1.0 : std::atof(m.c_str() + at + 5);
  };
  EXPECT_GT(downFor(later.message), downFor(first.message) + 1.0) << first.message << " / " << later.message;
  EXPECT_EQ(Diagnostics::value(later, "source"), "SocketCAN " + iface + "(down)");
}

namespace {

// A cloud of a few points ahead of the vehicle, all measured at the stamp.
sensor_msgs::PointCloud2 smallCloud(const ros::Time& stamp) {
  Cloud c;
  c.stamp = ros_conv::fromRos(stamp);
  for (int i = 0; i < 8; ++i) {
    RadarPoint p;
    p.x = 3.0f + 0.5f * i;
    p.y = -1.0f + 0.25f * i;
    p.rcs = 5.0f;
    p.unit = uint8_t(i % 4);
    c.points.push_back(p);
  }
  c.units = {0, 1, 2, 3};
  c.unit_times = {c.stamp, c.stamp, c.stamp, c.stamp};
  return ros_conv::toPointCloud2(c, "base_link");
}

}  // namespace

namespace {
// Broadcasts make(now) on tf every 10 ms while `on`, from construction to destruction (an ASSERT's way
// out too).
class TfLoop {
 public:
  explicit TfLoop(std::function<geometry_msgs::TransformStamped(const ros::Time&)> make)
      : make_(std::move(make)), thread_([this] {
          tf2_ros::TransformBroadcaster br;
          while (!stop_) {
            if (on) br.sendTransform(make_(ros::Time::now()));
            ros::WallDuration(0.01).sleep();
          }
        }) {}
  ~TfLoop() {
    stop_ = true;
    thread_.join();
  }
  std::atomic<bool> on{true};

 private:
  std::function<geometry_msgs::TransformStamped(const ros::Time&)> make_;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: starts once the members above are made
};

// parent -> child at `stamp`: x metres along the parent's x, turned by yaw.
geometry_msgs::TransformStamped transformAt(const ros::Time& stamp, const std::string& parent, const std::string& child,
                                            double x, double yaw) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.rotation.z = std::sin(yaw / 2);
  t.transform.rotation.w = std::cos(yaw / 2);
  return t;
}

// The newest radar/landmark_array, under its mutex.
struct LandmarkArrays {
  explicit LandmarkArrays(ros::NodeHandle& nh)
      : sub(nh.subscribe<radar_slam::RadarLandmarkArray>("radar/landmark_array", 100,
                                                         [this](const radar_slam::RadarLandmarkArray::ConstPtr& m) {
                                                           std::lock_guard<std::mutex> l(mu);
                                                           last = *m;
                                                         })) {}
  std::mutex mu;
  radar_slam::RadarLandmarkArray last;
  ros::Subscriber sub;  // last: subscribes once the members above are made
};
}  // namespace

// tf odom -> base_link stops for a while: the clouds that wait longer than
// ~tf_tolerance (0.1 s here) are dropped and counted by name ("clouds dropped:
// no tf"), the node says so at WARN, and scans resume when tf returns.
TEST(NodeFaults, DdafCountsTfFailuresAndResumes) {
  ros::NodeHandle nh;
  Diagnostics diag(nh);
  std::atomic<size_t> scans{0};
  auto scan_sub = nh.subscribe<sensor_msgs::LaserScan>("scan", 100,
                                                       [&](const sensor_msgs::LaserScan::ConstPtr&) { ++scans; });
  auto cloud_pub = nh.advertise<sensor_msgs::PointCloud2>("radar/points", 100);
  TfLoop tf([](const ros::Time& now) {
    return transformAt(now, "odom", "base_link", 0.5 * (now.toSec() - std::floor(now.toSec() / 100) * 100), 0.0);
  });
  std::atomic<bool>& tf_on = tf.on;
  ASSERT_TRUE(waitFor([&] { return cloud_pub.getNumSubscribers() > 0 && scan_sub.getNumPublishers() > 0; }, 20.0));
  ros::WallDuration(1.0).sleep();  // tf history before the first cloud
  auto publish = [&](int n, double every) {
    for (int i = 0; i < n; ++i) {
      cloud_pub.publish(smallCloud(ros::Time::now() - ros::Duration(0.03)));
      ros::WallDuration(every).sleep();
    }
  };
  const int before = 10, during = 5, after = 10;
  publish(before, 0.1);
  ASSERT_TRUE(waitFor([&] { return scans == size_t(before); }, 10.0)) << scans;

  tf_on = false;
  ros::WallDuration(0.2).sleep();
  // 0.5 s apart, tf still off 0.5 s after the last: the node retries every
  // 10 ms, so each cloud is dropped once it has waited 0.1 s, before tf returns.
  publish(during, 0.5);
  ASSERT_TRUE(waitFor(
      [&] { return Diagnostics::count(diag.byPrefix("Radar to LaserScan"), "clouds dropped: no tf") == size_t(during); },
      10.0))
      << Diagnostics::value(diag.byPrefix("Radar to LaserScan"), "clouds dropped: no tf");
  const auto in_gap = diag.byPrefix("Radar to LaserScan");
  EXPECT_EQ(in_gap.level, DiagnosticStatus::WARN);
  EXPECT_NE(in_gap.message.find(std::to_string(during) + " clouds dropped"), std::string::npos) << in_gap.message;
  EXPECT_NE(Diagnostics::value(in_gap, "last problem").find("no tf odom -> base_link"), std::string::npos)
      << Diagnostics::value(in_gap, "last problem");
  EXPECT_EQ(scans, size_t(before));

  tf_on = true;
  ros::WallDuration(0.2).sleep();
  publish(after, 0.1);
  // Every cloud after tf is back.
  ASSERT_TRUE(waitFor([&] { return scans == size_t(before + after); }, 10.0)) << scans;
  ASSERT_TRUE(waitFor(
      [&] { return Diagnostics::count(diag.byPrefix("Radar to LaserScan"), "scans published") == size_t(before + after); },
      10.0));
  const auto end = diag.byPrefix("Radar to LaserScan");
  EXPECT_EQ(Diagnostics::count(end, "clouds received"), size_t(before + during + after));
  EXPECT_EQ(Diagnostics::count(end, "clouds dropped: no tf"), size_t(during));
  EXPECT_EQ(Diagnostics::count(end, "clouds waiting for tf"), 0u);
  ros::WallDuration(0.3).sleep();
  EXPECT_EQ(scans, size_t(before + after));
}

// ddaf/points as the ddaf node writes them (x y z rcs t), in odom: three beams on one reflector at (1, 2).
sensor_msgs::PointCloud2 beamCloud(ros::Time stamp) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp = stamp;
  c.header.frame_id = "odom";
  sensor_msgs::PointCloud2Modifier m(c);
  m.setPointCloud2Fields(5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
                         sensor_msgs::PointField::FLOAT32, "rcs", 1, sensor_msgs::PointField::FLOAT32, "t", 1,
                         sensor_msgs::PointField::FLOAT32);
  m.resize(3);
  sensor_msgs::PointCloud2Iterator<float> x(c, "x"), y(c, "y"), z(c, "z"), rcs(c, "rcs"), t(c, "t");
  for (int i = 0; i < 3; ++i, ++x, ++y, ++z, ++rcs, ++t) {
    *x = 1.0f + 0.01f * i;
    *y = 2.0f - 0.01f * i;
    *z = 0.5f;
    *rcs = 20.0f;
    *t = 0.0f;
  }
  return c;
}

// ~fixed_frame map: the landmarks come out in map, moved by tf map -> odom at each cloud's stamp. Without
// tf the clouds wait (tf_queue 5); those pushed out of the queue are counted and named; when tf is back the
// waiting ones are used, so every cloud is either used or counted.
TEST(NodeFaults, LandmarksInMapWaitForTfAndCountWhatItDrops) {
  ros::NodeHandle nh;
  Diagnostics diag(nh);
  LandmarkArrays arrays(nh);
  std::mutex& mu = arrays.mu;
  radar_slam::RadarLandmarkArray& last = arrays.last;
  const ros::Subscriber& sub = arrays.sub;
  auto cloud_pub = nh.advertise<sensor_msgs::PointCloud2>("ddaf/points", 100);
  TfLoop tf([](const ros::Time& now) { return transformAt(now, "map", "odom", 10.0, M_PI / 2); });  // 90 degrees, (10, 0)
  std::atomic<bool>& tf_on = tf.on;
  ASSERT_TRUE(waitFor([&] { return cloud_pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 20.0));
  ros::WallDuration(1.0).sleep();  // tf history before the first cloud
  auto publish = [&](int n, double every) {
    for (int i = 0; i < n; ++i) {
      cloud_pub.publish(beamCloud(ros::Time::now() - ros::Duration(0.03)));
      ros::WallDuration(every).sleep();
    }
  };
  const int before = 8, during = 9, queue = 5;
  publish(before, 0.1);
  ASSERT_TRUE(waitFor([&] { return Diagnostics::count(diag.byPrefix("Radar landmarks"), "clouds") == size_t(before); },
                      10.0));
  ASSERT_TRUE(waitFor([&] {
    std::lock_guard<std::mutex> l(mu);
    return !last.landmarks.empty();
  }, 10.0));
  {
    std::lock_guard<std::mutex> l(mu);
    EXPECT_EQ(last.header.frame_id, "map");
    ASSERT_EQ(last.landmarks.size(), 1u);
    // (1, 2) in odom, turned 90 degrees and moved by (10, 0): (8, 1) in map.
    EXPECT_NEAR(last.landmarks[0].position.x, 8.0, 0.05);
    EXPECT_NEAR(last.landmarks[0].position.y, 1.01, 0.05);
  }
  EXPECT_EQ(Diagnostics::value(diag.byPrefix("Radar landmarks"), "fixed frame"), "map");

  tf_on = false;
  ros::WallDuration(0.3).sleep();
  publish(during, 0.1);
  ASSERT_TRUE(waitFor(
      [&] {
        return Diagnostics::count(diag.byPrefix("Radar landmarks"), "clouds dropped by tf") == size_t(during - queue);
      },
      10.0))
      << Diagnostics::value(diag.byPrefix("Radar landmarks"), "clouds dropped by tf");
  const auto gap = diag.byPrefix("Radar landmarks");
  EXPECT_NE(Diagnostics::value(gap, "last problem").find("no tf into 'map'"), std::string::npos)
      << Diagnostics::value(gap, "last problem");
  EXPECT_NE(Diagnostics::value(gap, "last problem").find("pushed out of the queue"), std::string::npos)
      << Diagnostics::value(gap, "last problem");

  tf_on = true;
  // The 5 that waited are used once tf after their stamps is known: every cloud used or counted.
  ASSERT_TRUE(waitFor(
      [&] { return Diagnostics::count(diag.byPrefix("Radar landmarks"), "clouds") == size_t(before + during); }, 10.0))
      << Diagnostics::value(diag.byPrefix("Radar landmarks"), "clouds");
  const auto end = diag.byPrefix("Radar landmarks");
  EXPECT_EQ(Diagnostics::count(end, "clouds dropped by tf"), size_t(during - queue));
  EXPECT_EQ(Diagnostics::count(end, "tf lookups failed"), 0u);
  EXPECT_EQ(Diagnostics::count(end, "bad clouds"), 0u);
  // Released in the order their transforms came, the waiting clouds are not taken for a replay's time reset.
  EXPECT_EQ(Diagnostics::count(end, "time resets"), 0u);
  EXPECT_LE(Diagnostics::count(end, "clouds out of order after waiting for tf"), size_t(queue));
  std::lock_guard<std::mutex> l(mu);
  ASSERT_EQ(last.landmarks.size(), 1u);  // the landmark of before the gap, still there
  EXPECT_NEAR(last.landmarks[0].position.x, 8.0, 0.05);
}

// ~trajectory_topic: the landmarks are clustered in odom and each observation placed by the newest trajectory
// (base_link in map) against base_link in odom at its time; a new trajectory moves them, a bad one is refused.
TEST(NodeFaults, LandmarksFollowTheTrajectory) {
  ros::NodeHandle nh;
  Diagnostics diag(nh);
  LandmarkArrays arrays(nh);
  std::mutex& mu = arrays.mu;
  radar_slam::RadarLandmarkArray& last = arrays.last;
  const ros::Subscriber& sub = arrays.sub;
  auto cloud_pub = nh.advertise<sensor_msgs::PointCloud2>("ddaf/points", 100);
  auto path_pub = nh.advertise<nav_msgs::Path>("robot_trajectory", 2, true);
  TfLoop tf([](const ros::Time& now) { return transformAt(now, "odom", "base_link", 1.0, 0.0); });  // the vehicle at (1, 0)
  ASSERT_TRUE(waitFor([&] { return cloud_pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0 &&
                                   path_pub.getNumSubscribers() > 0; }, 20.0));
  ros::WallDuration(1.0).sleep();
  const ros::Time start = ros::Time::now();
  for (int i = 0; i < 8; ++i) {
    cloud_pub.publish(beamCloud(ros::Time::now() - ros::Duration(0.03)));
    ros::WallDuration(0.1).sleep();
  }
  ASSERT_TRUE(waitFor([&] { return Diagnostics::count(diag.byPrefix("Radar landmarks"), "clouds") == 8u; }, 10.0));
  {  // no trajectory yet: in odom, as without the option
    std::lock_guard<std::mutex> l(mu);
    ASSERT_EQ(last.landmarks.size(), 1u);
    EXPECT_EQ(last.header.frame_id, "odom");
    EXPECT_NEAR(last.landmarks[0].position.x, 1.01, 0.05);
  }
  // base_link in map over the clouds' times: at (x0, 0), turned 90 degrees.
  auto path = [&](double x0, double bad_at = -1) {
    nav_msgs::Path p;
    p.header.frame_id = "map";
    p.header.stamp = ros::Time::now();
    for (int k = 0; k < 40; ++k) {
      geometry_msgs::PoseStamped q;
      q.header.stamp = start - ros::Duration(0.5) + ros::Duration(0.05 * k);
      q.header.frame_id = "map";
      q.pose.position.x = k == bad_at ? std::nan("") : x0;
      q.pose.orientation.z = std::sin(M_PI / 4);
      q.pose.orientation.w = std::cos(M_PI / 4);
      p.poses.push_back(q);
    }
    return p;
  };
  auto landmark_at = [&](double x, double y) {
    return waitFor([&] {
      std::lock_guard<std::mutex> l(mu);
      return last.header.frame_id == "map" && last.landmarks.size() == 1u &&
             std::hypot(last.landmarks[0].position.x - x, last.landmarks[0].position.y - y) < 0.05;
    }, 10.0);
  };
  // (1.01, 1.99) in odom is (0.01, 1.99) from base_link; base_link at (10, 0) turned 90 degrees: (8.01, 0.01).
  path_pub.publish(path(10.0));
  EXPECT_TRUE(landmark_at(8.01, 0.01)) << last;
  // A loop closure moves the trajectory by 5 m: the landmark follows.
  path_pub.publish(path(15.0));
  EXPECT_TRUE(landmark_at(13.01, 0.01)) << last;
  // A trajectory with a NaN is refused by name; the landmark stays where the last good one put it.
  path_pub.publish(path(30.0, 7));
  ASSERT_TRUE(waitFor([&] { return Diagnostics::count(diag.byPrefix("Radar landmarks"), "trajectories refused") == 1u; },
                      10.0));
  EXPECT_NE(Diagnostics::value(diag.byPrefix("Radar landmarks"), "last problem").find("robot_trajectory: a pose at"),
            std::string::npos);
  EXPECT_TRUE(landmark_at(13.01, 0.01)) << last;
  EXPECT_EQ(Diagnostics::count(diag.byPrefix("Radar landmarks"), "trajectories received"), 3u);
}

namespace {
// ddaf/points in odom: a reflector at (5, 2), its mirror image at (5, 14) behind a wall along y = 8
// (2 dBsm points every 0.25 m).
sensor_msgs::PointCloud2 mirrorCloud(ros::Time stamp) {
  std::vector<std::array<float, 3>> pts;
  for (int i = 0; i < 3; ++i) {
    pts.push_back({5.0f + 0.01f * i, 2.0f - 0.01f * i, 20.0f});
    pts.push_back({5.0f + 0.01f * i, 14.0f - 0.01f * i, 20.0f});
  }
  for (float x = -10.0f; x <= 20.0f; x += 0.25f) pts.push_back({x, 8.0f, 2.0f});
  sensor_msgs::PointCloud2 c;
  c.header.stamp = stamp;
  c.header.frame_id = "odom";
  sensor_msgs::PointCloud2Modifier m(c);
  m.setPointCloud2Fields(5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
                         sensor_msgs::PointField::FLOAT32, "rcs", 1, sensor_msgs::PointField::FLOAT32, "t", 1,
                         sensor_msgs::PointField::FLOAT32);
  m.resize(pts.size());
  sensor_msgs::PointCloud2Iterator<float> x(c, "x"), y(c, "y"), z(c, "z"), rcs(c, "rcs"), t(c, "t");
  for (const auto& p : pts) {
    *x = p[0];
    *y = p[1];
    *z = 0.5f;
    *rcs = p[2];
    *t = 0.0f;
    ++x, ++y, ++z, ++rcs, ++t;
  }
  return c;
}
}  // namespace

// The sight gate (on by default): with tf odom -> base_link (the vehicle at the origin) the mirror image
// behind the wall is refused as behind a surface and only the reflector is a landmark; with tf stopped
// the clouds are still clustered, counted as without a viewpoint and named.
TEST(NodeFaults, LandmarksRefuseAMirrorBehindAWall) {
  ros::NodeHandle nh;
  Diagnostics diag(nh);
  LandmarkArrays arrays(nh);
  std::mutex& mu = arrays.mu;
  radar_slam::RadarLandmarkArray& last = arrays.last;
  const ros::Subscriber& sub = arrays.sub;
  auto cloud_pub = nh.advertise<sensor_msgs::PointCloud2>("ddaf/points", 100);
  TfLoop tf([](const ros::Time& now) { return transformAt(now, "odom", "base_link", 0.0, 0.0); });  // the identity
  std::atomic<bool>& tf_on = tf.on;
  ASSERT_TRUE(waitFor([&] { return cloud_pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 20.0));
  ros::WallDuration(1.0).sleep();  // tf history before the first cloud
  auto publish = [&](int n) {
    for (int i = 0; i < n; ++i) {
      cloud_pub.publish(mirrorCloud(ros::Time::now() - ros::Duration(0.03)));
      ros::WallDuration(0.1).sleep();
    }
  };
  publish(8);
  ASSERT_TRUE(waitFor([&] { return Diagnostics::count(diag.byPrefix("Radar landmarks"), "clouds") == 8u; }, 10.0));
  ASSERT_TRUE(waitFor([&] {
    std::lock_guard<std::mutex> l(mu);
    return !last.landmarks.empty();
  }, 10.0));
  ASSERT_TRUE(waitFor(
      [&] { return Diagnostics::count(diag.byPrefix("Radar landmarks"), "refused behind a surface") > 0u; }, 10.0));
  {
    std::lock_guard<std::mutex> l(mu);
    ASSERT_EQ(last.landmarks.size(), 1u);
    EXPECT_NEAR(last.landmarks[0].position.x, 5.0, 0.05);
    EXPECT_NEAR(last.landmarks[0].position.y, 2.0, 0.05);
  }
  EXPECT_EQ(Diagnostics::count(diag.byPrefix("Radar landmarks"), "clouds without a viewpoint (sight gate)"), 0u);
  ASSERT_TRUE(waitFor(
      [&] { return Diagnostics::count(diag.byPrefix("Radar landmarks"), "landmarks published") == 1u; }, 10.0))
      << Diagnostics::value(diag.byPrefix("Radar landmarks"), "landmarks published");

  tf_on = false;
  ros::WallDuration(0.5).sleep();  // the newest transform older than the 0.2 s a viewpoint may be
  publish(6);
  ASSERT_TRUE(waitFor([&] { return Diagnostics::count(diag.byPrefix("Radar landmarks"), "clouds") == 14u; }, 10.0));
  ASSERT_TRUE(waitFor(
      [&] {
        return Diagnostics::count(diag.byPrefix("Radar landmarks"), "clouds without a viewpoint (sight gate)") == 6u;
      },
      10.0))
      << Diagnostics::value(diag.byPrefix("Radar landmarks"), "clouds without a viewpoint (sight gate)");
  const auto end = diag.byPrefix("Radar landmarks");
  EXPECT_NE(Diagnostics::value(end, "last problem").find("no tf of 'base_link' in 'odom'"), std::string::npos)
      << Diagnostics::value(end, "last problem");
  EXPECT_GT(Diagnostics::count(end, "sight not judged (no viewpoint, too near)"), 0u);
  EXPECT_EQ(Diagnostics::count(end, "tf lookups failed"), 0u);
}


// rosbag play -l: sim time jumps back at every wrap. ddaf and the SLAM each
// count exactly one reset per wrap this test saw on radar/points, both
// publish again after the last wrap, and the SLAM keeps one segment a wrap.
TEST(NodeFaults, LoopingBagResetsTheChainOncePerWrap) {
  ros::NodeHandle nh;
  Diagnostics diag(nh);
  std::mutex m;
  std::vector<double> cloud_stamps;
  size_t wraps = 0, scans_after_last_wrap = 0, paths_after_last_wrap = 0;
  double last_cloud = -1.0;
  auto cloud_sub = nh.subscribe<sensor_msgs::PointCloud2>("radar/points", 1000,
                                                          [&](const sensor_msgs::PointCloud2::ConstPtr& c) {
                                                            std::lock_guard<std::mutex> l(m);
                                                            const double t = c->header.stamp.toSec();
                                                            if (last_cloud >= 0.0 && t < last_cloud) {
                                                              ++wraps;
                                                              scans_after_last_wrap = paths_after_last_wrap = 0;
                                                            }
                                                            last_cloud = t;
                                                          });
  auto scan_sub = nh.subscribe<sensor_msgs::LaserScan>("scan", 1000, [&](const sensor_msgs::LaserScan::ConstPtr&) {
    std::lock_guard<std::mutex> l(m);
    ++scans_after_last_wrap;
  });
  auto path_sub = nh.subscribe<nav_msgs::Path>("robot_trajectory", 100, [&](const nav_msgs::Path::ConstPtr&) {
    std::lock_guard<std::mutex> l(m);
    ++paths_after_last_wrap;
  });
  int want = 3;
  ros::param::param("~wraps", want, want);
  // Wraps, then scans and a trajectory again after the last one.
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> l(m);
        return wraps >= size_t(want) && scans_after_last_wrap > 10 && paths_after_last_wrap > 0;
      },
      150.0))
      << wraps << " wraps, " << scans_after_last_wrap << " scans and " << paths_after_last_wrap
      << " trajectories since the last";
  // Stop the player, then let every count settle.
  ASSERT_EQ(std::system("rosnode kill /player > /dev/null 2>&1"), 0);
  ros::WallDuration(3.0).sleep();
  const size_t seen = [&] { std::lock_guard<std::mutex> l(m); return wraps; }();
  const size_t arrays = diag.arrays();
  ASSERT_TRUE(waitFor([&] { return diag.arrays() >= arrays + 2; }, 20.0));  // diagnostics after the last cloud
  const auto ddaf = diag.byPrefix("Radar to LaserScan");
  const auto slam = diag.byPrefix("SLAM");
  EXPECT_EQ(Diagnostics::count(ddaf, "time resets"), seen) << ddaf.name;
  EXPECT_EQ(Diagnostics::count(slam, "resets (time went backwards)"), seen) << slam.name;
  const auto landmarks = diag.byPrefix("Radar landmarks");
  EXPECT_EQ(Diagnostics::count(landmarks, "time resets"), seen) << landmarks.name;
  EXPECT_GT(Diagnostics::count(landmarks, "clouds"), 0u) << landmarks.name;
  EXPECT_EQ(Diagnostics::count(ddaf, "clouds dropped: no tf"), 0u);
  // The SLAM kept what it had built before each wrap: exactly one segment a wrap.
  std::string dir;
  ASSERT_TRUE(ros::param::get("~output_dir", dir));
  auto lines = [](const std::string& path) {
    std::ifstream f(path);
    size_t n = 0;
    for (std::string l; std::getline(f, l);) n += !l.empty() && l[0] != '#';
    return f.eof() ? n : 0;
  };
  for (size_t k = 0; k < seen; ++k) {
    const std::string base = dir + "/segment_" + std::to_string(k);
    EXPECT_GT(lines(base + ".trajectory.tum"), 10u) << base;
    EXPECT_EQ(access((base + ".map.pgm").c_str(), R_OK), 0) << base;
    EXPECT_EQ(access((base + ".graph").c_str(), R_OK), 0) << base;
  }
  EXPECT_NE(access((dir + "/segment_" + std::to_string(seen) + ".trajectory.tum").c_str(), F_OK), 0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_node_faults");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  ros::shutdown();
  return r;
}
