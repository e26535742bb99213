#include "radar_slam/offline/slam_sink.h"

#include <cmath>
#include <cstdio>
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
  flushDecisions();
}

void SlamSink::setDecisionLog(const std::string& path) {
  decision_log_ = std::make_unique<std::ofstream>(path);
  if (!*decision_log_) throw std::runtime_error(path + ": cannot write");
}

void SlamSink::flushDecisions() {
  size_t lost = 0;
  const auto lines = pipeline_->engine().takeDecisionLog(&lost);  // taken always: the engine keeps at most 10,000
  if (!decision_log_) return;
  for (const auto& l : lines) *decision_log_ << l << "\n";
}

namespace {
std::string countsJson(const std::map<std::string, size_t>& m) {
  std::string s = "{";
  for (const auto& kv : m) s += std::string(s.size() > 1 ? ", " : "") + "\"" + kv.first + "\": " + std::to_string(kv.second);
  return s + "}";
}
}  // namespace

std::string SlamSink::decisionSummary() const {
  const auto st = pipeline_->engine().stats();
  std::string out;
  for (const auto& d : st.decisions) {
    const auto& c = d.second;
    auto get = [&](const char* k) { auto it = c.find(k); return it == c.end() ? size_t(0) : it->second; };
    out += d.first + ": " + std::to_string(get("tried")) + " candidate constraints tried, " + std::to_string(get("accepted")) +
           " accepted";
    std::string rej;
    for (const auto& kv : c)
      if (kv.first.rfind("rejected_by_", 0) == 0)
        rej += std::string(rej.empty() ? "" : ", ") + kv.first.substr(12) + " " + std::to_string(kv.second);
    out += rej.empty() ? ", none rejected\n" : ", rejected by " + rej + "\n";
  }
  if (st.decisions.count("CRadarNRD")) {
    char b[200];
    std::snprintf(b, sizeof(b), "CRadarNRD odometry noise in use: %.3f deg/sqrt(m) yaw, %.2f %% per m xy (%zu matches)\n",
                  st.odom_yaw_noise_deg_per_sqrt_m, 100.0 * st.odom_xy_noise_per_m, st.odom_noise_samples);
    out += b;
  }
  return out;
}

void SlamSink::finish(const std::string& out_dir, std::map<std::string, std::string>& summary) {
  // The rest of the odometry, then the final optimisation.
  pipeline_->finish();
  flushDecisions();
  if (decision_log_) decision_log_->close();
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
  std::string dec = "{";
  for (const auto& d : st.decisions) dec += std::string(dec.size() > 1 ? ", " : "") + "\"" + d.first + "\": " + countsJson(d.second);
  summary["decisions"] = dec + "}";
  if (st.decisions.count("CRadarNRD")) {
    char b[200];
    std::snprintf(b, sizeof(b), "{\"yaw_deg_per_sqrt_m\": %.4f, \"xy_per_m\": %.4f, \"matches\": %zu}",
                  st.odom_yaw_noise_deg_per_sqrt_m, st.odom_xy_noise_per_m, st.odom_noise_samples);
    summary["odometry_noise_in_use"] = b;
  }
}

}  // namespace radar_slam
