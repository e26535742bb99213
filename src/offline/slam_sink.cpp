#include "radar_slam/offline/slam_sink.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "radar_slam/slam/slam_options.h"
#include "radar_slam/slam/trajectory_io.h"

namespace radar_slam {

void applySlamSetting(slam::SlamOptions& s, const std::string& key, const std::string& value) {
  slam::slamOptionsTable().set(s, key, value, "--set slam.");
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
  pipeline_->addScan(scan, Pose2D{}, last);  // the scan is in base_link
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
