// evaluate_landmarks --bag IN.bag --scenario NAME [options]: reflector
// landmarks from the DDAF points of a simulated bag, scored against the
// simulator's true reflector positions, beside an RCS threshold alone.
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "radar_slam/cli.h"
#include "radar_slam/config.h"
#include "radar_slam/ddaf/scan_converter.h"
#include "radar_slam/ego/ego_motion.h"
#include "radar_slam/ghost/behind_surface_filter.h"
#include "radar_slam/landmarks/landmark_detector.h"
#include "radar_slam/landmarks/landmark_eval.h"
#include "radar_slam/output_file.h"
#include "radar_slam/package_paths.h"
#include "radar_slam/param_doc.h"
#include "radar_slam/ros/conversions.h"
#include "radar_slam/sim/scenario.h"

namespace {
const char* kHelp =
    "usage: evaluate_landmarks --bag IN.bag --scenario NAME [options]\n"
    "\n"
    "Runs the DDAF converter on the bag's radar/points, placed with the bag's poses,\n"
    "and the corner-reflector landmark clustering (the radar_landmarks node's core) on\n"
    "its points. Scores the landmarks against the true reflector positions of the\n"
    "simulator's scenario NAME (config/worlds, in the ground-truth frame: the route's\n"
    "start pose), one-to-one within --radius, and beside them every DDAF point at or\n"
    "above each RCS threshold alone (a point within --radius of a reflector is a true\n"
    "positive; a reflector is found when any point lies within --radius of it).\n"
    "Prints a table; precision = true positives / detections, recall = found / reflectors.\n"
    "\n"
    "options:\n"
    "  --scenario NAME          simulator scenario (simulate_garage --list); reflectors from it\n"
    "  --worlds DIR             world files (default: config/worlds)\n"
    "  --config FILE            vehicle configuration (default: config/tuktuk.yaml)\n"
    "  --poses ground_truth|odometry  place the points with /ground_truth/odom (default:\n"
    "                           the clustering alone, no localisation error) or with odometry\n"
    "                           (drifting odom frame, what the node sees without SLAM)\n"
    "  --poses-tum FILE         place the points with these poses instead (TUM: t x y z qx qy qz qw,\n"
    "                           e.g. radar_slam_offline's trajectory.tum: SLAM's map frame)\n"
    "  --relocate-tum FILE      cluster with --poses (e.g. odometry, the live node's odom frame), then place\n"
    "                           each landmark observation again with these poses at its time (SLAM's final\n"
    "                           trajectory.tum: what radar_landmarks ~trajectory_topic does live)\n"
    "  --radius M               match radius (default 0.3)\n"
    "  --rcs-thresholds LIST    comma-separated dBsm (default 0,5,10,15,20)\n"
    "  --set landmarks.KEY=V    landmark option (keys below)\n"
    "  --set ddaf.KEY=V         converter option (radar_slam_offline --help)\n"
    "  --set ghost.KEY=V        behind-a-surface ghost rejection before DDAF (radar_slam_offline --help),\n"
    "                           e.g. --set ghost.enabled=true\n"
    "  --json FILE              also write the figures as JSON, with the true reflectors (name, x, y,\n"
    "                           nearest_landmark) and the landmarks (id, x, y, rcs, observations,\n"
    "                           within_radius, nearest_object: name, kind, distance of the nearest\n"
    "                           mapped object); clustering.false_by_nearest_object counts the false\n"
    "                           landmarks by that object's kind; with_poles scores the landmarks\n"
    "                           against the reflectors and the poles (point targets too; the\n"
    "                           reflector figures stay the goal's): scripts/plot_landmarks draws them\n"
    "  --landmarks-csv FILE     write the landmarks: id,x,y,var_x,cov_xy,var_y,rcs,observations,points,matched\n"
    "  --clusters-csv FILE      write every clustering's clusters of min_points or more:\n"
    "                           stamp,x,y,points,cycles,extent,rcs,rcs_sd,ring,ring_rcs,views,blocked,\n"
    "                           verdict,truth_distance,range (views, blocked: the sight gate's lines of\n"
    "                           sight from the vehicle's --poses position, judged and blocked; range: m,\n"
    "                           the mean distance from it over the cluster's scans)\n"
    "  -h, --help               this text\n";

std::vector<double> parseList(const std::string& s) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* e = nullptr;
    const double x = std::strtod(item.c_str(), &e);
    if (item.empty() || *e || !std::isfinite(x))
      throw radar_slam::CliError("--rcs-thresholds: '" + item + "' is not a number");
    v.push_back(x);
  }
  if (v.empty()) throw radar_slam::CliError("--rcs-thresholds: empty list");
  return v;
}

std::string fmt(double v, int prec = 3) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.*f", prec, v);
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace radar_slam;
  try {
    Cli cli(argc, argv,
            {"bag", "scenario", "worlds", "config", "poses", "radius", "rcs-thresholds", "json", "landmarks-csv", "clusters-csv", "poses-tum", "relocate-tum"}, {},
            {"set"});
    if (cli.help()) {
      std::cout << kHelp << "\n--set keys (default, unit):\n";
      printKeys(std::cout, "landmarks.", LandmarkOptions::table().docs(false));
      return 0;
    }
    const std::string bag_path = cli.require("bag"), scenario = cli.require("scenario");
    const std::string config = cli.get("config", configDir() + "/tuktuk.yaml");
    const std::string worlds = cli.get("worlds", sim::defaultWorldsDir());
    const std::string poses = cli.get("poses", "ground_truth");
    if (poses != "ground_truth" && poses != "odometry")
      throw CliError("--poses: '" + poses + "' is not ground_truth or odometry");
    const double radius = cli.getDouble("radius", 0.3);
    if (!(radius > 0.0 && std::isfinite(radius))) throw CliError("--radius: must be > 0");
    const std::vector<double> thresholds = parseList(cli.get("rcs-thresholds", "0,5,10,15,20"));
    LandmarkOptions lo;
    BehindSurfaceOptions go;
    const VehicleConfig vc = loadVehicleConfig(config);
    ConverterOptions co;
    co.scan_time = 1.0 / vc.aggregation.rate;
    for (const auto& kv : cli.all("set")) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw CliError("--set needs key=value, got '" + kv + "'");
      const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
      if (key.rfind("landmarks.", 0) == 0) LandmarkOptions::table().set(lo, key.substr(10), value, "--set landmarks.");
      else if (key.rfind("ddaf.", 0) == 0) ConverterOptions::table().set(co, key.substr(5), value, "--set ddaf.");
      else if (key.rfind("ghost.", 0) == 0) BehindSurfaceOptions::table().set(go, key.substr(6), value, "--set ghost.");
      else throw CliError("--set " + key + ": unknown section (landmarks., ddaf., ghost.)");
    }
    co.kind = ConverterKind::kDdaf;
    co.validate();
    // Outputs are checked before the run (never over an input, never after minutes of work).
    std::vector<std::pair<std::string, std::string>> outputs;
    for (const char* opt : {"json", "landmarks-csv", "clusters-csv"})
      if (cli.has(opt)) {
        refuseOutputOverInput(cli.get(opt), {bag_path, config, cli.get("poses-tum"), cli.get("relocate-tum")});
        outputs.emplace_back(opt, cli.get(opt));
      }
    refuseSharedOutputs(outputs);
    if (cli.has("relocate-tum") && cli.has("poses-tum"))
      throw CliError("--relocate-tum: give the clustering's poses with --poses, not --poses-tum");
    LandmarkDetector det(lo);

    // The true reflectors, in the ground-truth frame (origin: the route's start pose).
    const sim::SimSetup setup = sim::loadSetup(worlds, scenario, vc, 1);
    const Pose2D to_gt = inverse(setup.world.route.start);
    std::vector<Point2D> truth;
    std::vector<std::string> truth_names;
    for (const auto& ob : setup.world.objects)
      if (ob.kind == sim::ObjectKind::kReflector && !ob.outline.empty()) {
        truth.push_back(transform(to_gt, ob.outline[0].x, ob.outline[0].y));
        truth_names.push_back(ob.name);
      }
    // The other mapped objects (a false landmark is named by the nearest of them), and the poles: point
    // targets like the reflectors, scored beside them.
    std::vector<NamedOutline> objects;
    std::vector<Point2D> poles;
    for (const auto& ob : setup.world.objects) {
      if (ob.kind == sim::ObjectKind::kReflector || ob.kind == sim::ObjectKind::kNone || ob.moving ||
          ob.outline.empty())
        continue;
      NamedOutline o{ob.name, sim::objectKindName(ob.kind), {}, ob.closed};
      for (const auto& q : ob.outline) o.outline.push_back(transform(to_gt, q.x, q.y));
      if (ob.kind == sim::ObjectKind::kPole) {
        Point2D c{0, 0};
        for (const auto& q : o.outline) c = {c.x + q.x / o.outline.size(), c.y + q.y / o.outline.size()};
        poles.push_back(c);
      }
      objects.push_back(std::move(o));
    }

    rosbag::Bag bag;
    try {
      bag.open(bag_path, rosbag::bagmode::Read);
    } catch (const rosbag::BagException& e) {
      throw std::runtime_error(bag_path + ": cannot read bag (" + e.what() + ")");
    }
    const std::string pose_topic = cli.has("poses-tum") ? cli.get("poses-tum")
                                   : poses == "ground_truth" ? "/ground_truth/odom" : "odometry";
    PoseHistory hist(1e12);
    auto readTum = [](const std::string& path, PoseHistory& h) {
      std::ifstream f(path);
      if (!f) throw std::runtime_error(path + ": cannot open");
      std::string line;
      size_t n = 0;
      while (std::getline(f, line)) {
        ++n;
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ls(line);
        double t, x, y, z, qx, qy, qz, qw;
        if (!(ls >> t >> x >> y >> z >> qx >> qy >> qz >> qw) || !std::isfinite(t + x + y + qz + qw))
          throw std::runtime_error(path + ":" + std::to_string(n) + ": not a TUM pose line");
        h.add(t, {x, y, wrapAngle(2.0 * std::atan2(qz, qw))});
      }
      if (h.empty()) throw std::runtime_error(path + ": no poses");
    };
    PoseHistory relocate(1e12);
    if (cli.has("relocate-tum")) readTum(cli.get("relocate-tum"), relocate);
    if (cli.has("poses-tum")) {
      readTum(cli.get("poses-tum"), hist);
    } else {
      rosbag::View v(bag, rosbag::TopicQuery(pose_topic));
      for (const auto& m : v) {
        const auto od = m.instantiate<nav_msgs::Odometry>();
        if (!od) continue;
        const Pose2D q{od->pose.pose.position.x, od->pose.pose.position.y, ros_conv::yawOf(od->pose.pose.orientation)};
        if (std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.yaw)) hist.add(ros_conv::fromRos(od->header.stamp), q);
      }
    }
    if (hist.empty()) throw std::runtime_error(bag_path + ": no poses on '" + pose_topic + "'");

    std::unique_ptr<AtomicOutput> clusters_file;
    std::ofstream clusters_out;
    if (cli.has("clusters-csv")) {
      clusters_file = std::make_unique<AtomicOutput>(cli.get("clusters-csv"));
      clusters_out.open(clusters_file->tempPath());
      if (!clusters_out) throw std::runtime_error(cli.get("clusters-csv") + ": cannot write");
      clusters_out << "stamp,x,y,points,cycles,extent,rcs,rcs_sd,ring,ring_rcs,views,blocked,verdict,truth_distance,range\n";
    }
    uint64_t clusterings = 0;
    auto dumpClusters = [&](Time stamp) {
      if (!clusters_file || det.stats().clusterings == clusterings) return;
      clusterings = det.stats().clusterings;
      for (const auto& c : det.lastClusters()) {
        double best = 1e9;
        for (const auto& t : truth) best = std::min(best, std::hypot(c.x - t.x, c.y - t.y));
        clusters_out << fmt(stamp, 3) << "," << fmt(c.x, 3) << "," << fmt(c.y, 3) << "," << c.points << "," << c.cycles
                     << "," << fmt(c.extent, 4) << "," << fmt(c.rcs, 2) << "," << fmt(c.rcs_sd, 2) << "," << c.ring
                     << "," << fmt(c.ring_rcs, 2) << "," << c.views << "," << c.blocked << ","
                     << clusterVerdictName(c.verdict) << "," << fmt(best, 3) << ","
                     << (std::isfinite(c.range) ? fmt(c.range, 2) : std::string("nan")) << "\n";
      }
    };
    std::unique_ptr<BehindSurfaceFilter> ghost;
    if (go.enabled) ghost = std::make_unique<BehindSurfaceFilter>(EgoMotionEstimator::mountsOf(vc), go);
    std::vector<Point2D> map_pts;
    ScanConverter ddaf(co);
    ScanOutput out;
    std::vector<Point2D> all_pts;
    std::vector<float> all_rcs;
    std::vector<LandmarkInput> in;
    uint64_t bad_clouds = 0;
    rosbag::View clouds(bag, rosbag::TopicQuery("radar/points"));
    if (clouds.size() == 0) throw std::runtime_error(bag_path + ": no messages on 'radar/points'");
    for (const auto& m : clouds) {
      const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
      if (!msg) continue;
      Cloud c;
      ros_conv::CloudReadStats st;
      if (!ros_conv::fromPointCloud2(*msg, c, st, nullptr)) {
        ++bad_clouds;
        continue;
      }
      if (ghost) ghost->apply(c, hist);
      if (ddaf.addCloud(c, hist, out) != ScanConverter::Status::kScan) continue;
      if (ghost && go.map_source == GhostMapSource::kDdafPoints) {
        map_pts.clear();
        for (const auto& b : out.points) map_pts.push_back({b.x, b.y});
        ghost->addMapPoints(out.scan.stamp, map_pts);
      }
      in.clear();
      for (const auto& p : out.points) {
        in.push_back({p.x, p.y, p.rcs});
        all_pts.push_back({p.x, p.y});
        all_rcs.push_back(p.rcs);
      }
      // The vehicle at the scan's stamp, in the points' frame: where the sight gate's lines of sight start.
      Pose2D at;
      det.addScan(out.scan.stamp, in,
                  hist.at(out.scan.stamp, at) ? std::optional<Point2D>(Point2D{at.x, at.y}) : std::nullopt);
      dumpClusters(out.scan.stamp);
    }
    det.flush();
    dumpClusters(ddaf.lastCloudStamp());
    if (clusters_file) {
      clusters_out.close();
      clusters_file->commit();
    }

    uint64_t unplaced = 0;
    const std::vector<Landmark> lms =
        !cli.has("relocate-tum") ? det.landmarks()
                                 : det.placedLandmarks([&](Time t, double& x, double& y) {
                                     Pose2D a, b;
                                     if (!hist.at(t, a) || !relocate.at(t, b)) {
                                       ++unplaced;
                                       return false;
                                     }
                                     const Point2D p = transform(compose(b, inverse(a)), x, y);
                                     x = p.x;
                                     y = p.y;
                                     return true;
                                   });
    if (cli.has("relocate-tum"))
      std::printf("relocated with %s: %llu landmark observations without a pose there (left out)\n",
                  cli.get("relocate-tum").c_str(), (unsigned long long)unplaced);
    std::vector<Point2D> lm_pts;
    for (const auto& l : lms) lm_pts.push_back({l.x, l.y});
    const DetectionScore ls = scoreLandmarks(lm_pts, truth, radius);
    std::vector<Point2D> point_targets = truth;
    point_targets.insert(point_targets.end(), poles.begin(), poles.end());
    const DetectionScore lps = scoreLandmarks(lm_pts, point_targets, radius);
    // Each landmark beyond --radius of every reflector, by the object nearest to it.
    std::vector<int> near_obj(lms.size(), -1);
    std::vector<double> near_d(lms.size(), 0.0);
    std::vector<bool> matched(lms.size(), false);
    std::map<std::string, int> false_by_kind;
    for (size_t i = 0; i < lms.size(); ++i) {
      for (const auto& t : truth) matched[i] = matched[i] || std::hypot(lms[i].x - t.x, lms[i].y - t.y) <= radius;
      near_obj[i] = nearestObject(lm_pts[i], objects, &near_d[i]);
      if (!matched[i]) ++false_by_kind[near_obj[i] < 0 ? "none" : objects[static_cast<size_t>(near_obj[i])].kind];
    }

    std::cout << "scenario " << scenario << ": " << truth.size() << " reflectors, " << ddaf.stats().scans
              << " DDAF scans, " << all_pts.size() << " DDAF points, poses from " << pose_topic << "\n";
    std::cout << "method                 detections  true_pos  precision  found  recall\n";
    auto row = [](const std::string& name, const DetectionScore& s) {
      std::printf("%-22s %10zu %9zu %10.3f %4zu/%zu %7.3f\n", name.c_str(), s.detected, s.true_positives, s.precision,
                  s.truths_found, s.truths, s.recall);
    };
    row("clustering", ls);
    if (!poles.empty()) row("clustering, poles too", lps);
    std::vector<DetectionScore> ts;
    for (double th : thresholds) {
      std::vector<Point2D> sel;
      for (size_t i = 0; i < all_pts.size(); ++i)
        if (all_rcs[i] >= th) sel.push_back(all_pts[i]);
      ts.push_back(scorePoints(sel, truth, radius));
      row("rcs >= " + fmt(th, 1) + " dBsm (pts)", ts.back());
    }
    const LandmarkStats& s = det.stats();
    std::printf("clusters %llu: accepted %llu (landmarks created %llu), rejected: few points %llu, few scans %llu, "
                "extent %llu, weak %llu, crowded %llu, behind a surface %llu (sight not judged %llu); points below "
                "min_point_rcs %llu of %llu; bad clouds %llu\n",
                (unsigned long long)s.clusters, (unsigned long long)s.accepted, (unsigned long long)s.created,
                (unsigned long long)s.rejected_few_points, (unsigned long long)s.rejected_few_cycles,
                (unsigned long long)s.rejected_extent, (unsigned long long)s.rejected_weak, (unsigned long long)s.rejected_crowded,
                (unsigned long long)s.rejected_behind_surface, (unsigned long long)s.unjudged_sight,
                (unsigned long long)s.points_weak, (unsigned long long)s.points, (unsigned long long)bad_clouds);
    // Per reflector: m to the nearest landmark (-1: no landmark), printed and in the JSON.
    std::vector<double> nearest_landmark(truth.size(), -1.0);
    for (size_t j = 0; j < truth.size(); ++j) {
      double& best = nearest_landmark[j];
      for (const auto& l : lm_pts) {
        const double d = std::hypot(l.x - truth[j].x, l.y - truth[j].y);
        if (best < 0 || d < best) best = d;
      }
      std::printf("  %-16s (%7.2f, %6.2f)  nearest landmark %s m\n", truth_names[j].c_str(), truth[j].x, truth[j].y,
                  best < 0 ? "none" : fmt(best, 3).c_str());
    }
    for (size_t i = 0; i < lms.size(); ++i) {
      if (matched[i]) continue;
      const std::string what = near_obj[i] < 0 ? "no mapped object"
                                                : objects[static_cast<size_t>(near_obj[i])].name + " (" +
                                                      objects[static_cast<size_t>(near_obj[i])].kind + ") " +
                                                      fmt(near_d[i], 3) + " m";
      std::printf("  false landmark %-3d (%7.2f, %6.2f)  nearest object %s\n", lms[i].id, lms[i].x, lms[i].y,
                  what.c_str());
    }
    if (!false_by_kind.empty()) {
      std::string list;
      for (const auto& e : false_by_kind) list += (list.empty() ? "" : ", ") + e.first + " " + std::to_string(e.second);
      std::printf("false landmarks by their nearest object: %s\n", list.c_str());
    }

    if (cli.has("landmarks-csv")) {
      const std::string path = cli.get("landmarks-csv");
      AtomicOutput af(path);
      std::ofstream f(af.tempPath());
      if (!f) throw std::runtime_error(path + ": cannot write");
      f << "id,x,y,var_x,cov_xy,var_y,rcs,observations,points,matched\n";
      for (size_t i = 0; i < lms.size(); ++i) {
        const Landmark& l = lms[i];
        f << l.id << "," << fmt(l.x, 4) << "," << fmt(l.y, 4) << "," << l.cov[0] << "," << l.cov[1] << "," << l.cov[2]
          << "," << fmt(l.rcs, 2) << "," << l.observations << "," << l.points << "," << (matched[i] ? 1 : 0) << "\n";
      }
      f.close();
      af.commit();
    }
    if (cli.has("json")) {
      const std::string path = cli.get("json");
      AtomicOutput af(path);
      std::ofstream f(af.tempPath());
      if (!f) throw std::runtime_error(path + ": cannot write");
      using Json = nlohmann::ordered_json;  // members in the order written here
      // A ratio with four decimals, as the text it replaced.
      auto ratio = [](double v) { return std::strtod(fmt(v, 4).c_str(), nullptr); };
      auto obj = [&](const DetectionScore& d) {
        return Json{{"detections", d.detected},         {"true_positives", d.true_positives},
                    {"precision", ratio(d.precision)},  {"found", d.truths_found},
                    {"reflectors", d.truths},           {"recall", ratio(d.recall)}};
      };
      Json j;
      j["scenario"] = scenario;
      j["poses"] = poses;
      j["radius"] = radius;
      j["clustering"] = obj(ls);
      Json fk = Json::object();
      for (const auto& e : false_by_kind) fk[e.first] = e.second;
      j["clustering"]["false_by_nearest_object"] = fk;
      if (!poles.empty()) {
        j["with_poles"] = obj(lps);
        j["with_poles"].erase("reflectors");
        j["with_poles"]["reflectors_and_poles"] = lps.truths;
        j["with_poles"]["poles"] = poles.size();
      }
      Json by_threshold = Json::object();
      for (size_t i = 0; i < thresholds.size(); ++i) by_threshold[fmt(thresholds[i], 1)] = obj(ts[i]);
      j["rcs_threshold"] = by_threshold;
      // The true reflectors and the landmarks themselves (scripts/plot_landmarks draws them).
      Json refl = Json::array();
      for (size_t k = 0; k < truth.size(); ++k) {
        const double best = nearest_landmark[k];
        refl.push_back(Json{{"name", truth_names[k]},
                            {"x", truth[k].x},
                            {"y", truth[k].y},
                            {"nearest_landmark", best < 0 ? Json(nullptr) : Json(best)}});
      }
      j["reflectors"] = refl;
      Json lj = Json::array();
      for (size_t i = 0; i < lms.size(); ++i) {
        const Landmark& l = lms[i];
        Json near = nullptr;
        if (near_obj[i] >= 0)
          near = Json{{"name", objects[static_cast<size_t>(near_obj[i])].name},
                      {"kind", objects[static_cast<size_t>(near_obj[i])].kind},
                      {"distance", near_d[i]}};
        lj.push_back(Json{{"id", l.id}, {"x", l.x}, {"y", l.y}, {"rcs", l.rcs}, {"observations", l.observations},
                          {"within_radius", static_cast<bool>(matched[i])}, {"nearest_object", near}});
      }
      j["landmarks"] = lj;
      f << j.dump(2, ' ', false, Json::error_handler_t::replace) << "\n";
      f.close();
      af.commit();
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "evaluate_landmarks: " << e.what() << "\n";
    return 1;
  }
}
