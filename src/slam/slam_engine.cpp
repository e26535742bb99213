#include "radar_slam/slam/slam_engine.h"

#include <fcntl.h>
#include <unistd.h>

#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CSensoryFrame.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iostream>
#include <sstream>

#include "deciders.h"
#include "radar_graphslam_engine.h"
#include "mrpt_scan.h"
#include "radar_erd.h"
#include "radar_nrd.h"

namespace radar_slam {
namespace slam {

namespace {

// The reason an MRPT exception carries, on one line. MRPT's what() opens with
// a "==== MRPT exception ====" banner and gives the text on a "Message:" line
// (one per level it was rethrown through), then the location and a call
// stack; the first line alone is the banner. Other exceptions: their first
// line.
std::string mrptMessage(const std::exception& e) {
  std::istringstream in(e.what());
  std::string line, out;
  while (std::getline(in, line)) {
    const size_t at = line.find("Message:");
    if (at == std::string::npos) continue;
    const size_t from = line.find_first_not_of(' ', at + 8);
    if (from == std::string::npos) continue;
    out += (out.empty() ? "" : "; ") + line.substr(from);
  }
  if (!out.empty()) return out;
  const std::string what = e.what();
  return what.substr(0, what.find('\n'));
}

// CGraphSlamEngine's constructor calls mrpt::system::pause() (its list of
// tested constraint classes lacks the namespaced class name), which waits for
// a key on stdin. Point stdin at /dev/null while it runs; unless the MRPT log
// is wanted, stdout too (the constructor prints its banner and "Press any key"
// before any logger setting can reach it).
class StdinFromDevNull {
 public:
  explicit StdinFromDevNull(bool quiet_stdout) {
    std::fflush(stdout);
    std::cout.flush();
    saved_ = ::dup(0);  // -1 when stdin is closed
    const int fd = ::open("/dev/null", O_RDONLY);  // becomes fd 0 if stdin was closed
    if (fd > 0) {
      ::dup2(fd, 0);
      ::close(fd);
    }
    if (quiet_stdout) {  // errors still arrive, as exceptions
      std::fflush(stderr);
      saved_out_ = ::dup(1);
      saved_err_ = ::dup(2);
      const int out = ::open("/dev/null", O_WRONLY);
      if (saved_out_ >= 0 && out >= 0) ::dup2(out, 1);
      if (saved_err_ >= 0 && out >= 0) ::dup2(out, 2);
      if (out >= 0) ::close(out);
    }
  }
  ~StdinFromDevNull() {
    if (saved_out_ >= 0) {
      std::fflush(stdout);
      std::cout.flush();
      ::dup2(saved_out_, 1);
      ::close(saved_out_);
    }
    if (saved_err_ >= 0) {
      std::fflush(stderr);
      std::cerr.flush();
      ::dup2(saved_err_, 2);
      ::close(saved_err_);
    }
    if (saved_ >= 0) {
      ::dup2(saved_, 0);
      ::close(saved_);
    }
    std::clearerr(stdin);
    std::cin.clear();
  }

 private:
  int saved_ = -1;
  int saved_out_ = -1;
  int saved_err_ = -1;
};

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

Pose2D toPose(const mrpt::poses::CPose2D& p) { return {p.x(), p.y(), p.phi()}; }

// Per cell of `grid`, how many of the scans have a beam end (a valid range
// no longer than max_range) within `radius` of the cell's centre; saturates
// at 65535.
std::vector<uint16_t> mapSupport(
    const mrpt::maps::COccupancyGridMap2D& grid,
    const std::vector<std::pair<const mrpt::obs::CObservation2DRangeScan*, mrpt::poses::CPose3D>>& scans,
    double radius, double max_range) {
  const int w = int(grid.getSizeX()), h = int(grid.getSizeY());
  const double res = grid.getResolution();
  std::vector<uint16_t> count(size_t(w) * size_t(h), 0);
  std::vector<int32_t> last(size_t(w) * size_t(h), -1);
  const int rc = int(std::ceil(radius / res));
  const double r2 = radius * radius;
  for (size_t s = 0; s < scans.size(); ++s) {
    const auto& scan = *scans[s].first;
    const mrpt::poses::CPose3D sensor = scans[s].second + scan.sensorPose;
    for (size_t i = 0; i < scan.getScanSize(); ++i) {
      if (!scan.getScanRangeValidity(i)) continue;
      const double r = scan.getScanRange(i);
      if (!(r > 0.0) || r > max_range) continue;
      const double a = scan.getScanAngle(i);
      double gx, gy, gz;
      sensor.composePoint(r * std::cos(a), r * std::sin(a), 0.0, gx, gy, gz);
      const int cx = grid.x2idx(gx), cy = grid.y2idx(gy);
      for (int dy = -rc; dy <= rc; ++dy) {
        const int y = cy + dy;
        if (y < 0 || y >= h) continue;
        for (int dx = -rc; dx <= rc; ++dx) {
          const int x = cx + dx;
          if (x < 0 || x >= w) continue;
          const double ex = grid.idx2x(x) - gx, ey = grid.idx2y(y) - gy;
          if (ex * ex + ey * ey > r2) continue;
          const size_t c = size_t(y) * size_t(w) + size_t(x);
          if (last[c] == int32_t(s)) continue;
          last[c] = int32_t(s);
          if (count[c] < 65535) ++count[c];
        }
      }
    }
  }
  return count;
}

}  // namespace

struct SlamEngine::Impl {
  EngineOptions opt;
  std::unique_ptr<NodeDecider> nrd;
  std::unique_ptr<EdgeDecider> erd;
  std::unique_ptr<Optimizer> gso;
  std::unique_ptr<RadarGraphSlamEngine> engine;
  std::vector<StampedPose> scans;                   // odometry pose at each scan's stamp
  // MRPT's graph starts at the identity, at the first scan; the map frame is
  // the odometry frame's origin (DESIGN.md), so everything the engine gives
  // out is composed with the odometry pose of the first scan. A node started
  // after the vehicle moved (a late SLAM node, a bag played from its middle)
  // still puts its map on the odom origin.
  Pose2D origin;
  Pose2D inMap(const mrpt::poses::CPose2D& graph_pose) const { return compose(origin, toPose(graph_pose)); }
  std::vector<std::pair<NodeId, size_t>> node_scan;  // node -> index in scans
  std::vector<std::pair<size_t, mrpt::obs::CObservation2DRangeScan::Ptr>> map_scans;  // scan index -> scan
  size_t entry = 0;
  double last_yaw_variance = -1.0;  // the odometry's, at the previous scan
  std::deque<std::string> decision_lines;
  size_t decision_lines_lost = 0;
  void collectDecisions() {
    std::vector<std::string> l;
    if (auto* n = dynamic_cast<CRadarNRD*>(nrd.get())) l = n->decisions().take();
    if (auto* e = dynamic_cast<CRadarERD*>(erd.get())) {
      auto m = e->decisions().take();
      l.insert(l.end(), m.begin(), m.end());
    }
    for (auto& x : l) decision_lines.push_back(std::move(x));
    while (decision_lines.size() > 10000) {
      decision_lines.pop_front();
      ++decision_lines_lost;
    }
  }

  ~Impl() { engine.reset(); }  // before the deciders it points to

  // map -> odom at node n: node pose ⊕ odom⁻¹
  std::vector<std::pair<Time, Pose2D>> corrections() const {
    std::vector<std::pair<Time, Pose2D>> c;
    const auto& nodes = engine->getGraph().nodes;
    for (const auto& ns : node_scan) {
      auto it = nodes.find(ns.first);
      if (it == nodes.end()) continue;
      const StampedPose& s = scans[ns.second];
      c.push_back({s.t, compose(inMap(it->second), inverse(s.pose))});
    }
    std::stable_sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    return c;
  }
};

std::vector<std::string> SlamEngine::nodeDeciders() { return kNodeDeciders; }
std::vector<std::string> SlamEngine::edgeDeciders() { return kEdgeDeciders; }
std::vector<std::string> SlamEngine::optimizers() { return kOptimizers; }

SlamEngine::SlamEngine(const EngineOptions& options) : impl_(new Impl) {
  impl_->opt = options;
  {
    std::ifstream f(options.ini_file);
    if (options.ini_file.empty() || !f.good())
      throw SlamConfigError("ini_file: cannot read '" + options.ini_file + "'");
  }
  // Quiet (unless options.mrpt_log) from the deciders' constructors on: they
  // and the engine print their start-up banners to the console.
  std::unique_ptr<StdinFromDevNull> guard(new StdinFromDevNull(!options.mrpt_log));
  {
    const auto& b = graphOptimizerBackends();
    if (std::find(b.begin(), b.end(), options.full_optimizer) == b.end())
      throw SlamConfigError("full_optimizer: unknown back end '" + options.full_optimizer + "' (known: " + joined(b) +
                            ")");
  }
  impl_->nrd.reset(createNodeDecider(options.nrd));
  impl_->erd.reset(createEdgeDecider(options.erd));
  impl_->gso.reset(createOptimizer(options.gso));
  if (!impl_->nrd || !impl_->erd || !impl_->gso) guard.reset();
  if (!impl_->nrd)
    throw SlamConfigError("deciders_optimizers/NRD: unknown node registration decider '" + options.nrd +
                          "' (known: " + joined(kNodeDeciders) + ")");
  if (!impl_->erd)
    throw SlamConfigError("deciders_optimizers/ERD: unknown edge registration decider '" + options.erd +
                          "' (known: " + joined(kEdgeDeciders) + ")");
  if (!impl_->gso)
    throw SlamConfigError("deciders_optimizers/GSO: unknown optimizer '" + options.gso + "' (known: " +
                          joined(kOptimizers) + ")");
  // MRPT's classes log to the console at WARN and below by default (a line per
  // optimisation); keep that for options.mrpt_log only.
  impl_->nrd->logging_enable_console_output = options.mrpt_log;
  impl_->erd->logging_enable_console_output = options.mrpt_log;
  impl_->gso->logging_enable_console_output = options.mrpt_log;
  if (!options.mrpt_log) {
    disableTiming(impl_->nrd.get());
    disableTiming(impl_->erd.get());
    disableTiming(impl_->gso.get());
  }
  if (auto* n = dynamic_cast<CRadarNRD*>(impl_->nrd.get()))
    if (auto* e = dynamic_cast<CRadarERD*>(impl_->erd.get())) e->setOdometryNoise(&n->noise());
  try {
    impl_->engine.reset(new RadarGraphSlamEngine(options.ini_file, impl_->nrd.get(), impl_->erd.get(),
                                                 impl_->gso.get(), options.spanning_tree_rebuild,
                                                 options.full_optimization_on_loop_closure,
                                                 options.full_optimization_min_residual_xy,
                                                 options.full_optimization_min_residual_yaw));
    impl_->engine->logging_enable_console_output = options.mrpt_log;
    if (options.lc_match_threads > 0)  // after the engine has read the .ini into the deciders
      if (auto* e = dynamic_cast<CRadarERD*>(impl_->erd.get())) e->params.lc_match_threads = options.lc_match_threads;
    GraphOptimizerOptions fo;
    fo.backend = options.full_optimizer;
    impl_->engine->setFullOptimizer(fo);
    guard.reset();
  } catch (const std::exception& e) {
    guard.reset();
    throw SlamConfigError("ini_file '" + options.ini_file + "': MRPT engine failed to start: " + mrptMessage(e));
  }
}

SlamEngine::~SlamEngine() = default;

void SlamEngine::addScan(const UniformScan& scan, const Pose2D& odom, double odom_yaw_variance) {
  Impl& m = *impl_;
  if (auto* n = dynamic_cast<CRadarNRD*>(m.nrd.get())) {
    const bool have = odom_yaw_variance >= 0.0 && m.last_yaw_variance >= 0.0;
    n->addOdometryYawVariance(have ? std::max(0.0, odom_yaw_variance - m.last_yaw_variance) : -1.0);
  }
  m.last_yaw_variance = odom_yaw_variance;
  if (m.scans.empty()) m.origin = odom;
  const Pose2D delta = m.scans.empty() ? Pose2D{} : between(m.scans.back().pose, odom);
  m.scans.push_back({scan.stamp, odom});

  auto move = mrpt::obs::CActionRobotMovement2D::Create();
  mrpt::obs::CActionRobotMovement2D::TMotionModelOptions mm;
  move->computeFromOdometry(mrpt::poses::CPose2D(delta.x, delta.y, delta.yaw), mm);
  move->timestamp = mrpt::Clock::fromDouble(scan.stamp);
  auto action = mrpt::obs::CActionCollection::Create();
  action->insert(*move);
  auto sf = mrpt::obs::CSensoryFrame::Create();
  auto obs = toMrptScan(scan);
  sf->insert(obs);
  if (m.opt.map_scan_decimation > 0 && (m.scans.size() - 1) % size_t(m.opt.map_scan_decimation) == 0)
    m.map_scans.push_back({m.scans.size() - 1, obs});
  mrpt::obs::CObservation::Ptr none;

  const size_t before = m.engine->getGraph().nodeCount();
  m.engine->_execGraphSlamStep(action, sf, none, m.entry);
  ++m.entry;
  m.collectDecisions();
  const size_t after = m.engine->getGraph().nodeCount();
  for (size_t id = before; id < after; ++id)
    m.node_scan.push_back({NodeId(id), (before == 0 && id == 0) ? size_t(0) : m.scans.size() - 1});
}

std::vector<std::string> SlamEngine::takeDecisionLog(size_t* lost) {
  std::vector<std::string> out(impl_->decision_lines.begin(), impl_->decision_lines.end());
  impl_->decision_lines.clear();
  if (lost) *lost = impl_->decision_lines_lost;
  return out;
}

void SlamEngine::finish() {
  if (!impl_->opt.spanning_tree_rebuild && impl_->opt.gso != "CEmptyGSO") impl_->engine->optimizeFully();
}

std::vector<StampedPose> SlamEngine::nodePoses() const {
  std::vector<StampedPose> out;
  const auto& nodes = impl_->engine->getGraph().nodes;
  for (const auto& ns : impl_->node_scan) {
    auto it = nodes.find(ns.first);
    if (it != nodes.end()) out.push_back({impl_->scans[ns.second].t, impl_->inMap(it->second)});
  }
  return out;
}

std::vector<StampedPose> SlamEngine::trajectory() const {
  const auto c = impl_->corrections();
  std::vector<StampedPose> out;
  out.reserve(impl_->scans.size());
  size_t j = 0;
  for (const StampedPose& s : impl_->scans) {
    Pose2D corr;  // identity before the first node
    if (!c.empty()) {
      while (j + 1 < c.size() && c[j + 1].first <= s.t) ++j;
      if (s.t <= c.front().first) {
        corr = c.front().second;
      } else if (j + 1 < c.size() && c[j + 1].first > c[j].first) {
        corr = interpolate(c[j].second, c[j + 1].second, (s.t - c[j].first) / (c[j + 1].first - c[j].first));
      } else {
        corr = c[j].second;
      }
    }
    out.push_back({s.t, compose(corr, s.pose)});
  }
  return out;
}

Pose2D SlamEngine::mapToOdom() const {
  const auto c = impl_->corrections();
  return c.empty() ? Pose2D{} : c.back().second;
}

GridMap SlamEngine::map() const {
  const Impl& m = *impl_;
  GridMap out;
  out.resolution = m.opt.map_resolution;
  const auto& nodes = m.engine->getGraph().nodes;
  const auto& scans = m.engine->nodeScans();
  if (nodes.empty() || scans.empty()) return out;
  double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
  for (const auto& n : nodes) {
    const Pose2D p = m.inMap(n.second);
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  const double mg = m.opt.map_margin;
  mrpt::maps::COccupancyGridMap2D grid;
  grid.setSize(float(x0 - mg), float(x1 + mg), float(y0 - mg), float(y1 + mg), float(m.opt.map_resolution));
  grid.insertionOptions.maxDistanceInsertion = float(m.opt.map_max_insertion_range);
  grid.insertionOptions.maxOccupancyUpdateCertainty = float(m.opt.map_update_certainty);
  grid.insertionOptions.wideningBeamsWithDistance = m.opt.map_beam_widening;
  grid.insertionOptions.decimation = 1;
  // The scans the map is built from, at their poses in the map.
  std::vector<std::pair<const mrpt::obs::CObservation2DRangeScan*, mrpt::poses::CPose3D>> inserted;
  if (m.opt.map_scan_decimation > 0) {
    const auto traj = trajectory();
    for (const auto& ms : m.map_scans) {
      const Pose2D& p = traj[ms.first].pose;
      inserted.push_back({ms.second.get(), mrpt::poses::CPose3D(p.x, p.y, 0.0, p.yaw, 0.0, 0.0)});
    }
  } else {
    for (const auto& ns : scans) {
      auto it = nodes.find(ns.first);
      if (it == nodes.end() || !ns.second) continue;
      const Pose2D p = m.inMap(it->second);
      inserted.push_back({ns.second.get(), mrpt::poses::CPose3D(p.x, p.y, 0.0, p.yaw, 0.0, 0.0)});
    }
  }
  for (const auto& sp : inserted) grid.insertObservation(*sp.first, sp.second);
  const std::vector<uint16_t> support =
      m.opt.map_min_scans > 1 ? mapSupport(grid, inserted, m.opt.map_support_radius, m.opt.map_max_insertion_range)
                              : std::vector<uint16_t>();
  out.width = int(grid.getSizeX());
  out.height = int(grid.getSizeY());
  out.origin_x = grid.getXMin();
  out.origin_y = grid.getYMin();
  out.data.resize(size_t(out.width) * size_t(out.height));
  size_t unsupported = 0;
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const float free = grid.getCell(x, y);  // MRPT stores the probability of being free
      const size_t c = size_t(y) * size_t(out.width) + size_t(x);
      out.data[c] = std::fabs(free - 0.5f) < 1e-3f ? int8_t(-1) : int8_t(std::lround((1.0f - free) * 100.0f));
      if (!support.empty() && GridMap::occupied(out.data[c]) && support[c] < unsigned(m.opt.map_min_scans)) {
        out.data[c] = -1;  // occupied on too few scans' word: unknown
        ++unsupported;
      }
    }
  out.unsupported_cells = unsupported;
  return out;
}

EngineStats SlamEngine::stats() const {
  EngineStats s;
  const auto& g = impl_->engine->getGraph();
  s.scans = impl_->scans.size();
  s.nodes = g.nodeCount();
  s.edges = g.edgeCount();
  for (const auto& e : g.edges)
    if (std::abs(long(e.first.first) - long(e.first.second)) >= 10) ++s.loop_closures;
  s.edge_types = impl_->engine->edgeStats();
  s.full_optimizations = impl_->engine->fullOptimizations();
  s.full_optimization_seconds_total = impl_->engine->fullOptimizationSecondsTotal();
  s.full_optimization_seconds_max = impl_->engine->fullOptimizationSecondsMax();
  s.full_optimizations_incremental = impl_->engine->incrementalStats().incremental;
  s.full_optimization_factorisations = impl_->engine->incrementalStats().factorisations;
  s.full_optimization_errors = impl_->engine->fullOptimizationErrors();
  if (auto* nrd = dynamic_cast<const CRadarNRD*>(impl_->nrd.get())) {
    s.edge_types["NRD_icp"] = int(nrd->timesUsedIcp());
    s.edge_types["NRD_odometry"] = int(nrd->timesUsedOdometry());
    s.decisions["CRadarNRD"] = nrd->decisions().counts();
    s.odom_yaw_noise_deg_per_sqrt_m = nrd->noise().yawPerSqrtM() * 180.0 / M_PI;
    s.odom_xy_noise_per_m = nrd->noise().xyPerM();
    s.odom_noise_samples = nrd->noise().samples();
    s.odom_message_covariance_nodes = nrd->timesUsedMessageCovariance();
    s.odom_scale_error = nrd->odometryScaleError();
    s.odom_scale_samples = nrd->odometryScaleSamples();
  }
  if (auto* erd = dynamic_cast<const CRadarERD*>(impl_->erd.get())) {
    for (const auto& c : erd->candidateStats()) s.edge_types[c.first] = c.second;
    s.decisions["CRadarERD"] = erd->decisions().counts();
    s.lc_match_threads = erd->params.lc_match_threads;
  }
  return s;
}

void SlamEngine::saveGraph(const std::string& path) const {
  // In the map frame like every other output: the nodes moved by the origin,
  // the edges (relative poses) as they are.
  auto g = impl_->engine->getGraph();
  for (auto& n : g.nodes) {
    const Pose2D p = impl_->inMap(n.second);
    n.second = mrpt::poses::CPose2D(p.x, p.y, p.yaw);
  }
  g.saveToTextFile(path);
}

}  // namespace slam
}  // namespace radar_slam
