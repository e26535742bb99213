#include "radar_slam/offline/slam_sink.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "radar_slam/json.h"
#include "radar_slam/slam/slam_options.h"
#include "radar_slam/slam/trajectory_io.h"

namespace radar_slam {

void applySlamSetting(slam::SlamOptions& s, const std::string& key, const std::string& value) {
  slam::slamOptionsTable().set(s, key, value, "--set slam.");
}

SlamSink::SlamSink(const slam::SlamOptions& options, const std::string& out_dir)
    : pipeline_(std::make_unique<slam::SlamPipeline>(options)), out_dir_(out_dir) {
  pipeline_->setResetHook([this](slam::SlamEngine& e, const std::string& why) { saveSegment(e, why); });
}

void SlamSink::saveSegment(slam::SlamEngine& eng, const std::string& why) {
  const auto before = eng.stats();
  if (before.scans == 0) return;  // nothing built yet
  eng.finish();
  const std::string base = out_dir_ + "/segment_" + std::to_string(segments_.size());
  std::string err;
  if (!slam::writeTum(base + ".trajectory.tum", eng.trajectory(), &err)) throw std::runtime_error(err);
  if (!slam::writeMap(eng.map(), base + ".map.pgm", base + ".map.yaml", &err)) throw std::runtime_error(err);
  eng.saveGraph(base + ".graph");
  const auto st = eng.stats();
  std::fprintf(stderr,
               "radar_slam_offline: warning: SLAM restarted (%s); the %zu scans and %zu nodes before it are kept in "
               "%s.{trajectory.tum,graph,map.pgm,map.yaml}\n",
               why.c_str(), st.scans, st.nodes, base.c_str());
  segments_.push_back("{\"files\": " + jsonString(base + ".*") + ", \"scans\": " + std::to_string(st.scans) +
                      ", \"nodes\": " + std::to_string(st.nodes) + ", \"ended_by\": " + jsonString(why) + "}");
}

void SlamSink::onScan(const Scan& scan, const PoseLookup& odom) {
  // Odometry up to the scan's last beam time (and a little beyond, as a live
  // node would have it by the time it handles the scan).
  Time first = 0.0, last = 0.0;
  slam::beamTimeSpan(scan, &first, &last);
  const auto* hist = dynamic_cast<const PoseHistory*>(&odom);
  if (!hist) throw std::logic_error("SlamSink needs the offline odometry history");
  const auto& poses = hist->poses();
  while (odom_fed_ < poses.size() && poses[odom_fed_].t <= last + 0.05) {
    const Time t = poses[odom_fed_].t;
    while (var_fed_ < yaw_var_.size() && yaw_var_[var_fed_].first < t) ++var_fed_;
    const double v = var_fed_ < yaw_var_.size() && yaw_var_[var_fed_].first == t ? yaw_var_[var_fed_].second : -1.0;
    pipeline_->addOdometry(t, poses[odom_fed_].pose, v);
    ++odom_fed_;
  }
  if (pipeline_->addScan(scan, scan_in_base_, last)) {
    // Time went back and the engine restarted with no odometry: feed it again
    // from a little before this scan.
    size_t k = 0;
    while (k < poses.size() && poses[k].t < first - 1.0) ++k;
    odom_fed_ = k;
    while (odom_fed_ < poses.size() && poses[odom_fed_].t <= last + 0.05) {
      pipeline_->addOdometry(poses[odom_fed_].t, poses[odom_fed_].pose);
      ++odom_fed_;
    }
  }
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
  for (const auto& kv : m) s += std::string(s.size() > 1 ? ", " : "") + jsonString(kv.first) + ": " + std::to_string(kv.second);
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
  const slam::GridMap map = eng.map();
  if (!slam::writeMap(map, out_dir + "/map.pgm", out_dir + "/map.yaml", &err)) throw std::runtime_error(err);
  eng.saveGraph(out_dir + "/graph.graph");
  const auto st = eng.stats();
  {
    const size_t occupied = map.occupiedCells();
    const auto& eo = pipeline_->options().engine;
    char b[200];
    std::snprintf(b, sizeof(b), "{\"occupied_cells\": %zu, \"unsupported_cells\": %zu, \"min_scans\": %d, \"support_radius\": %.3f}",
                  occupied, map.unsupported_cells, eo.map_min_scans, eo.map_support_radius);
    summary["map"] = b;
  }
  const auto& c = pipeline_->counters();
  std::string dropped = "{";
  bool first = true;
  for (const auto& kv : c.dropped) {
    dropped += std::string(first ? "" : ", ") + jsonString(kv.first) + ": " + std::to_string(kv.second);
    first = false;
  }
  dropped += "}";
  const auto& e = pipeline_->options().engine;
  summary["slam"] = "{\"nrd\": " + jsonString(e.nrd) + ", \"erd\": " + jsonString(e.erd) + ", \"gso\": " +
                    jsonString(e.gso) + ", \"deskew\": " + (pipeline_->options().deskew.deskew ? "true" : "false") +
                    ", \"spanning_tree_rebuild\": " + (e.spanning_tree_rebuild ? "true" : "false") +
                    ", \"scans_in\": " + std::to_string(c.scans_in) + ", \"scans_used\": " + std::to_string(c.scans_used) +
                    ", \"nodes\": " + std::to_string(st.nodes) + ", \"edges\": " + std::to_string(st.edges) +
                    ", \"loop_closures\": " + std::to_string(st.loop_closures) +
                    ", \"full_optimizations\": " + std::to_string(st.full_optimizations) + ", \"resets\": " +
                    std::to_string(c.resets) + ", \"dropped\": " + dropped + "}";
  {
    char b[300];
    std::snprintf(b, sizeof(b),
                  "{\"backend\": %s, \"count\": %zu, \"seconds_total\": %.4f, \"seconds_max\": %.4f, "
                  "\"incremental\": %zu, \"factorisations\": %zu, ",
                  jsonString(e.full_optimizer).c_str(), st.full_optimizations, st.full_optimization_seconds_total,
                  st.full_optimization_seconds_max, st.full_optimizations_incremental,
                  st.full_optimization_factorisations);
    summary["full_optimization"] = std::string(b) + "\"refused\": " + countsJson(st.full_optimization_errors) + "}";
  }
  if (!segments_.empty()) {
    std::string seg = "[";
    for (size_t i = 0; i < segments_.size(); ++i) seg += (i ? ", " : "") + segments_[i];
    summary["slam_earlier_segments"] = seg + "]";
  }
  std::string dec = "{";
  for (const auto& d : st.decisions) dec += std::string(dec.size() > 1 ? ", " : "") + jsonString(d.first) + ": " + countsJson(d.second);
  summary["decisions"] = dec + "}";
  if (st.decisions.count("CRadarNRD")) {
    char b[400];
    std::snprintf(b, sizeof(b),
                  "{\"yaw_deg_per_sqrt_m\": %.4f, \"xy_per_m\": %.4f, \"matches\": %zu, \"message_covariance_nodes\": %zu, "
                  "\"scale_error\": %.5f, \"scale_matches\": %zu}",
                  st.odom_yaw_noise_deg_per_sqrt_m, st.odom_xy_noise_per_m, st.odom_noise_samples,
                  st.odom_message_covariance_nodes, st.odom_scale_error, st.odom_scale_samples);
    summary["odometry_noise_in_use"] = b;
  }
}

}  // namespace radar_slam
