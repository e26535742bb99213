#include "radar_slam/offline/slam_sink.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "radar_slam/slam/trajectory_io.h"

namespace radar_slam {

void applySlamSetting(slam::SlamOptions& s, const std::string& key, const std::string& value) {
  auto num = [&](double& dst) {
    char* e = nullptr;
    dst = std::strtod(value.c_str(), &e);
    if (e == value.c_str() || *e) throw std::invalid_argument("--set slam." + key + ": '" + value + "' is not a number");
  };
  auto flag = [&](bool& dst) {
    if (value == "true" || value == "1") dst = true;
    else if (value == "false" || value == "0") dst = false;
    else throw std::invalid_argument("--set slam." + key + ": '" + value + "' is not true or false");
  };
  auto& e = s.engine;
  double d = 0.0;
  if (key == "nrd") e.nrd = value;
  else if (key == "erd") e.erd = value;
  else if (key == "gso") e.gso = value;
  else if (key == "ini_file") e.ini_file = value;
  else if (key == "spanning_tree_rebuild") flag(e.spanning_tree_rebuild);
  else if (key == "full_optimization_on_loop_closure") flag(e.full_optimization_on_loop_closure);
  else if (key == "full_optimization_min_residual_xy") num(e.full_optimization_min_residual_xy);
  else if (key == "full_optimization_min_residual_yaw_deg") {
    num(d);
    e.full_optimization_min_residual_yaw = d * M_PI / 180.0;
  }
  else if (key == "map_resolution") num(e.map_resolution);
  else if (key == "map_max_insertion_range") num(e.map_max_insertion_range);
  else if (key == "map_margin") num(e.map_margin);
  else if (key == "map_scan_decimation") { num(d); e.map_scan_decimation = static_cast<int>(d); }
  else if (key == "map_beam_widening") flag(e.map_beam_widening);
  else if (key == "map_update_certainty") num(e.map_update_certainty);
  else if (key == "mrpt_log") flag(e.mrpt_log);
  else if (key == "deskew") flag(s.deskew.deskew);
  else if (key == "max_join_jump") num(s.deskew.max_join_jump);
  else if (key == "max_join_ratio") num(s.deskew.max_join_ratio);
  else if (key == "max_join_steps") num(s.deskew.max_join_steps);
  else if (key == "odom_wait_tolerance") num(s.pipeline.odom_wait_tolerance);
  else
    throw std::invalid_argument("--set slam." + key +
                                ": unknown key (nrd, erd, gso, ini_file, spanning_tree_rebuild, "
                                "full_optimization_on_loop_closure, full_optimization_min_residual_xy, "
                                "full_optimization_min_residual_yaw_deg, map_resolution, map_max_insertion_range, map_margin, "
                                "map_scan_decimation, map_beam_widening, map_update_certainty, mrpt_log, deskew, max_join_jump, "
                                "max_join_ratio, max_join_steps, odom_wait_tolerance)");
}

SlamSink::SlamSink(const slam::SlamOptions& options) : pipeline_(std::make_unique<slam::SlamPipeline>(options)) {}

void SlamSink::onScan(const Scan& scan, const PoseLookup& odom) {
  // Odometry up to the scan's last beam time (and a little beyond, as a live
  // node would have it by the time it handles the scan).
  Time first = 0.0, last = 0.0;
  slam::beamTimeSpan(scan, &first, &last);
  const auto* hist = dynamic_cast<const PoseHistory*>(&odom);
  if (!hist) throw std::logic_error("SlamSink needs the offline odometry history");
  const auto& poses = hist->poses();
  while (odom_fed_ < poses.size() && poses[odom_fed_].t <= last + 0.05) {
    pipeline_->addOdometry(poses[odom_fed_].t, poses[odom_fed_].pose);
    ++odom_fed_;
  }
  pipeline_->addScan(scan, scan_in_base_, last);
  pipeline_->process(last);
}

void SlamSink::finish(const std::string& out_dir, std::map<std::string, std::string>& summary) {
  // The rest of the odometry, then the final optimisation.
  pipeline_->finish();
  const auto& eng = pipeline_->engine();
  std::string err;
  if (!slam::writeTum(out_dir + "/trajectory.tum", eng.trajectory(), &err)) throw std::runtime_error(err);
  if (!slam::writeMap(eng.map(), out_dir + "/map.pgm", out_dir + "/map.yaml", &err)) throw std::runtime_error(err);
  eng.saveGraph(out_dir + "/graph.graph");
  const auto st = eng.stats();
  const auto& c = pipeline_->counters();
  std::string dropped = "{";
  bool first = true;
  for (const auto& kv : c.dropped) {
    dropped += std::string(first ? "" : ", ") + "\"" + kv.first + "\": " + std::to_string(kv.second);
    first = false;
  }
  dropped += "}";
  const auto& e = pipeline_->options().engine;
  summary["slam"] = "{\"nrd\": \"" + e.nrd + "\", \"erd\": \"" + e.erd + "\", \"gso\": \"" + e.gso +
                    "\", \"deskew\": " + (pipeline_->options().deskew.deskew ? "true" : "false") +
                    ", \"spanning_tree_rebuild\": " + (e.spanning_tree_rebuild ? "true" : "false") +
                    ", \"scans_in\": " + std::to_string(c.scans_in) + ", \"scans_used\": " + std::to_string(c.scans_used) +
                    ", \"nodes\": " + std::to_string(st.nodes) + ", \"edges\": " + std::to_string(st.edges) +
                    ", \"loop_closures\": " + std::to_string(st.loop_closures) +
                    ", \"full_optimizations\": " + std::to_string(st.full_optimizations) + ", \"resets\": " +
                    std::to_string(c.resets) + ", \"dropped\": " + dropped + "}";
}

}  // namespace radar_slam
