#include "radar_slam/offline/slam_sink.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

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
  std::string w;
  for (char c : why) w += (c == '"' || c == '\\') ? ' ' : c;
  segments_.push_back("{\"files\": \"" + base + ".*\", \"scans\": " + std::to_string(st.scans) + ", \"nodes\": " +
                      std::to_string(st.nodes) + ", \"ended_by\": \"" + w + "\"}");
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
    pipeline_->addOdometry(poses[odom_fed_].t, poses[odom_fed_].pose);
    ++odom_fed_;
  }
  if (pipeline_->addScan(scan, Pose2D{}, last)) {  // the scan is in base_link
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
  if (!segments_.empty()) {
    std::string seg = "[";
    for (size_t i = 0; i < segments_.size(); ++i) seg += (i ? ", " : "") + segments_[i];
    summary["slam_earlier_segments"] = seg + "]";
  }
}

}  // namespace radar_slam
