#include "radar_slam/offline/run_offline.h"

#include <nav_msgs/Odometry.h>
#include <nlohmann/json.hpp>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "radar_slam/config.h"
#include "radar_slam/output_file.h"
#include "radar_slam/text_input.h"
#include "radar_slam/offline/bag_odometry.h"
#include "radar_slam/offline/scan_bag_source.h"
#include "radar_slam/tum.h"
#include "radar_slam/ros/conversions.h"

namespace radar_slam {

void applyConverterSetting(ConverterOptions& c, const std::string& key, const std::string& value) {
  ConverterOptions::table().set(c, key, value, "--set ddaf.");
}

void applyDopplerSetting(DopplerFilterOptions& d, const std::string& key, const std::string& value) {
  DopplerFilterOptions::table().set(d, key, value, "--set doppler.");
}

void applyGhostSetting(BehindSurfaceOptions& g, const std::string& key, const std::string& value) {
  BehindSurfaceOptions::table().set(g, key, value, "--set ghost.");
}

namespace {

struct Labels {
  // (measurement time in us, unit) -> classes of its detections in id order
  std::map<std::pair<int64_t, int>, std::vector<std::string>> by_cycle;
};

// Reads the simulator's labels CSV: a header naming at least the columns
// stamp (s: the unit's measurement time), unit, id (rank among the unit's
// points in the cloud), class. Errors name the file and line.
Labels loadLabels(const std::string& path) {
  TextInput in(path);  // plain or .gz
  if (!in.ok()) throw std::runtime_error(path + ": cannot open labels file");
  std::istream& f = in.stream();
  std::string line;
  if (!std::getline(f, line)) throw std::runtime_error(path + ":1: empty labels file");
  std::vector<std::string> cols;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cols.push_back(c);
  }
  auto col = [&](const char* name) {
    for (size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == name) return static_cast<int>(i);
    throw std::runtime_error(path + ":1: labels header has no '" + std::string(name) + "' column");
  };
  const int ct = col("stamp"), cu = col("unit"), ci = col("id"), cc = col("class");
  std::map<std::pair<int64_t, int>, std::vector<std::pair<int, std::string>>> tmp;
  size_t n = 1;
  std::vector<std::string> v;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty()) continue;
    v.clear();
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(c);
    const size_t need = static_cast<size_t>(std::max(std::max(ct, cu), std::max(ci, cc)));
    if (v.size() <= need) throw std::runtime_error(path + ":" + std::to_string(n) + ": too few columns");
    try {
      const int64_t t_us = std::llround(std::stod(v[static_cast<size_t>(ct)]) * 1e6);
      tmp[{t_us, std::stoi(v[static_cast<size_t>(cu)])}].push_back(
          {std::stoi(v[static_cast<size_t>(ci)]), v[static_cast<size_t>(cc)]});
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(n) + ": unreadable time, unit or id");
    }
  }
  if (!in.error().empty()) throw std::runtime_error(path + ":" + std::to_string(n) + ": " + in.error());
  Labels out;
  for (auto& kv : tmp) {
    std::sort(kv.second.begin(), kv.second.end());
    auto& dst = out.by_cycle[kv.first];
    for (auto& e : kv.second) dst.push_back(e.second);
  }
  return out;
}

// Pass 1: odometry (bag_odometry.h), written to odometry.tum. A bad pose is
// refused, counted and the first one named, never interpolated into a scan
// or written; the rest of the bag goes on.
PoseHistory readOdometry(const OfflineOptions& o, const VehicleConfig& vc, rosbag::Bag& bag, OfflineReport& rep,
                         ScanSink* sink) {
  std::ofstream tum(o.out_dir + "/odometry.tum");
  if (!tum) throw std::runtime_error(o.out_dir + "/odometry.tum: cannot write");
  BagOdometry od = readBagOdometry(bag, o.bag, o.odom_topic, vc.odom_frame, vc.base_frame, BadOdometry::kSkip, tum);
  rep.odometry_non_finite = od.refused["nan_or_inf"];
  rep.odometry_refused = od.refusedTotal() - rep.odometry_non_finite;
  rep.odometry_duplicates = od.duplicates;
  rep.odometry_source = od.source;
  for (auto& w : od.warnings) rep.warnings.push_back(std::move(w));
  if (sink && !od.yaw_variance.empty()) sink->setOdometryYawVariance(od.yaw_variance);
  tum.close();
  return std::move(od.poses);
}

// --scans-bag: written under a temporary name (renamed by commit()), with
// the input's /tf_static, /tf and odometry copied first.
struct ScansBag {
  std::unique_ptr<AtomicOutput> file;  // declared first: the bag is closed before its file is let go
  std::unique_ptr<rosbag::Bag> bag;

  ScansBag(const OfflineOptions& o, rosbag::Bag& in) {
    if (o.scans_bag.empty()) return;
    refuseOutputOverInput(o.scans_bag, {o.bag, o.labels, o.config});
    file = std::make_unique<AtomicOutput>(o.scans_bag);
    bag = std::make_unique<rosbag::Bag>();
    try {
      bag->open(file->tempPath(), rosbag::bagmode::Write);
    } catch (const rosbag::BagException& e) {
      throw std::runtime_error(o.scans_bag + ": cannot write (" + e.what() + ")");
    }
    bag->setCompression(rosbag::compression::LZ4);
    rosbag::View st(in, rosbag::TopicQuery(std::vector<std::string>{"/tf_static", "/tf", o.odom_topic}));
    for (const auto& m : st) bag->write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
  }
  void commit() {
    if (!bag) return;
    bag->close();
    file->commit();
  }
};

// Ghost survival with --labels: per detection (a 30-minute drive has ~3.4 M)
// its class as an index into class_names (0: unlabelled) and whether it
// reached a scan. Without labels the converters track no tags at all.
struct LabelBook {
  const Labels& labels;
  std::vector<std::string> class_names{""};
  std::map<std::string, uint8_t> class_index{{"", 0}};
  std::vector<uint8_t> tag_class;
  std::vector<uint8_t> survived;  // bit 0: DDAF, bit 1: closest
  std::vector<uint32_t> tags;     // of the current cloud's points

  explicit LabelBook(const Labels& l) : labels(l) {}

  // Tags the cloud's points: the k-th detection of a unit in the cloud is the
  // k-th label of that unit's cycle (id order).
  void tag(const Cloud& c, const std::string& labels_file, OfflineReport& rep) {
    tags.resize(c.points.size());
    const uint32_t first_tag = static_cast<uint32_t>(tag_class.size());
    for (size_t i = 0; i < c.points.size(); ++i) tags[i] = first_tag + static_cast<uint32_t>(i);
    std::map<std::pair<int64_t, int>, size_t> next;
    for (const auto& p : c.points) {
      const std::pair<int64_t, int> key{std::llround((c.stamp + p.t) * 1e6), p.unit};
      const auto it = labels.by_cycle.find(key);
      const size_t k = next[key]++;
      if (it == labels.by_cycle.end() || k >= it->second.size()) {
        ++rep.unmatched;
        tag_class.push_back(0);
      } else {
        const std::string& name = it->second[k];
        auto ci = class_index.find(name);
        if (ci == class_index.end()) {
          if (class_names.size() > 255) throw std::runtime_error(labels_file + ": more than 255 detection classes");
          ci = class_index.emplace(name, uint8_t(class_names.size())).first;
          class_names.push_back(name);
        }
        tag_class.push_back(ci->second);
        ++rep.labelled;
        ++rep.by_class[name];
      }
    }
    survived.resize(tag_class.size(), 0);
  }
  // A stage (Doppler, behind-a-surface) dropped the points not `kept`: their
  // tags go with them, counted by class into `by_class`.
  void dropped(const std::vector<uint8_t>& kept, std::map<std::string, uint64_t>& by_class) {
    size_t w = 0;
    for (size_t i = 0; i < kept.size(); ++i) {
      if (kept[i]) tags[w++] = tags[i];
      else if (tag_class[tags[i]]) ++by_class[class_names[tag_class[tags[i]]]];
    }
    tags.resize(w);
  }
  void reached(const std::vector<uint32_t>& used_tags, uint8_t bit) {
    for (uint32_t t : used_tags) survived[t] |= bit;
  }
  void count(OfflineReport& rep) const {
    for (size_t i = 0; i < tag_class.size(); ++i) {
      if (tag_class[i] == 0) continue;
      if (survived[i] & 1u) ++rep.survived_ddaf[class_names[tag_class[i]]];
      if (survived[i] & 2u) ++rep.survived_closest[class_names[tag_class[i]]];
    }
  }
};

// One radar/points message as a Cloud; false (counted by reason, the first
// named) when it is refused whole. Non-finite points and points with t out
// of range are dropped by the reader and counted.
bool readCloud(const rosbag::MessageInstance& m, const sensor_msgs::PointCloud2& msg, const OfflineOptions& o,
               Cloud& c, OfflineReport& rep) {
  ros_conv::CloudReadStats st;
  std::string err;
  if (!ros_conv::fromPointCloud2(msg, c, st, &err)) {
    // Refused whole (its layout does not fit its data): counted by reason.
    if (rep.bad_clouds++ == 0)
      rep.warnings.push_back(o.bag + ": " + o.points_topic + " at " + std::to_string(m.getTime().toSec()) +
                             ": cloud refused: " + err);
    ++rep.dropped_clouds[st.reject_reason];
    return false;
  }
  rep.non_finite += st.non_finite;
  if (st.t_out_of_range && rep.t_out_of_range == 0)
    rep.warnings.push_back(o.bag + ": " + o.points_topic + " at " + std::to_string(m.getTime().toSec()) +
                           ": points with t outside [0, " + std::to_string(ros_conv::kMaxPointTime) + "] s dropped");
  rep.t_out_of_range += st.t_out_of_range;
  ++rep.clouds;
  rep.raw_detections += c.points.size();
  return true;
}

// Both converters always run: the primary feeds SLAM and the scans bag, the
// counts of both go into the summary (raw / standard / DDAF, as the thesis).
struct Converters {
  ScanConverter ddaf, closest;
  bool primary_ddaf;
  ScanOutput out_d, out_c;

  static ConverterOptions as(const OfflineOptions& o, const VehicleConfig& vc, ConverterKind which) {
    ConverterOptions c = o.converter;
    if (!o.scan_time_set) c.scan_time = 1.0 / vc.aggregation.rate;  // the configured cycle
    c.kind = which;
    return c;
  }
  Converters(const OfflineOptions& o, const VehicleConfig& vc)
      : ddaf(as(o, vc, ConverterKind::kDdaf)), closest(as(o, vc, ConverterKind::kClosest)),
        primary_ddaf(o.converter.ddaf()) {}

  const ScanConverter& primary() const { return primary_ddaf ? ddaf : closest; }
  // Both converters on one cloud; true when the primary gave a scan (primaryOut()).
  bool add(const Cloud& c, const PoseLookup& odom, LabelBook* book) {
    const std::vector<uint32_t>* tp = book ? &book->tags : nullptr;
    const auto sd = ddaf.addCloud(c, odom, out_d, tp);
    const auto sc = closest.addCloud(c, odom, out_c, tp);
    if (book && sd == ScanConverter::Status::kScan) book->reached(out_d.used_tags, 1u);
    if (book && sc == ScanConverter::Status::kScan) book->reached(out_c.used_tags, 2u);
    return (primary_ddaf ? sd : sc) == ScanConverter::Status::kScan;
  }
  const ScanOutput& primaryOut() const { return primary_ddaf ? out_d : out_c; }
};

}  // namespace

OfflineReport runOffline(const OfflineOptions& o, ScanSink* sink) {
  const auto wall0 = std::chrono::steady_clock::now();
  o.converter.validate();
  const VehicleConfig vc = loadVehicleConfig(o.config);
  rosbag::Bag bag;
  try {
    bag.open(o.bag, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(o.bag + ": cannot read bag (" + e.what() + ")");
  }
  if (isScanBag(bag, o)) return runScanBag(o, vc, bag, sink);  // LaserScan input: no converter stage
  OfflineReport rep;
  const PoseHistory odom = readOdometry(o, vc, bag, rep, sink);
  Labels labels;
  if (!o.labels.empty()) {
    labels = loadLabels(o.labels);
    rep.have_labels = true;
  }
  Converters conv(o, vc);
  std::unique_ptr<DopplerFilter> doppler;
  if (o.doppler.enabled) doppler = std::make_unique<DopplerFilter>(EgoMotionEstimator::mountsOf(vc), o.doppler);
  std::unique_ptr<BehindSurfaceFilter> ghost;
  if (o.ghost.enabled) ghost = std::make_unique<BehindSurfaceFilter>(EgoMotionEstimator::mountsOf(vc), o.ghost);
  std::vector<Point2D> map_pts;
  ScansBag out(o, bag);

  rosbag::View clouds(bag, rosbag::TopicQuery(o.points_topic));
  if (clouds.size() == 0) throw std::runtime_error(o.bag + ": no messages on '" + o.points_topic + "'");
  const double t_begin = clouds.getBeginTime().toSec(), t_end = clouds.getEndTime().toSec();
  LabelBook book(labels);
  LabelBook* tagged = rep.have_labels ? &book : nullptr;
  std::vector<uint8_t> kept;
  uint64_t ddaf_scans = 0;  // DDAF scans so far: a new one feeds the behind-a-surface map
  size_t n_msg = 0;
  for (const auto& m : clouds) {
    const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    if (!msg) continue;
    Cloud c;
    if (!readCloud(m, *msg, o, c, rep)) continue;
    if (tagged) tagged->tag(c, o.labels, rep);
    if (doppler) {  // ghost rejection before both converters: the dropped points' tags go with them
      doppler->apply(c, &kept);
      if (tagged) tagged->dropped(kept, rep.doppler_dropped);
    }
    if (ghost) {  // behind a surface of the DDAF map: dropped, their tags with them
      ghost->apply(c, odom, &kept);
      if (tagged) tagged->dropped(kept, rep.ghost_dropped);
    }
    const bool primary_scan = conv.add(c, odom, tagged);
    if (ghost && o.ghost.map_source == GhostMapSource::kDdafPoints && conv.ddaf.stats().scans > ddaf_scans) {
      // The map: DDAF's beam points, whichever converter is primary.
      map_pts.clear();
      for (const auto& b : conv.out_d.points) map_pts.push_back({b.x, b.y});
      ghost->addMapPoints(conv.out_d.scan.stamp, map_pts);
    }
    ddaf_scans = conv.ddaf.stats().scans;
    if (primary_scan) {
      const ScanOutput& po = conv.primaryOut();
      ++rep.scans;
      if (sink) sink->onScan(po.scan, odom);
      if (out.bag) {
        const ros::Time t = ros_conv::toRos(po.scan.stamp);
        out.bag->write("scan", m.getTime() < t ? t : m.getTime(), ros_conv::toLaserScan(po.scan, vc.base_frame));
        out.bag->write("ddaf/points", m.getTime() < t ? t : m.getTime(),
                       ros_conv::beamPointsToPointCloud2(po.points, po.scan.stamp, vc.odom_frame));
      }
    }
    if (out.bag) out.bag->write(o.points_topic, m.getTime(), *msg);
    if (o.progress && (++n_msg % 50) == 0 && t_end > t_begin)
      o.progress((msg->header.stamp.toSec() - t_begin) / (t_end - t_begin));
  }
  if (o.progress) o.progress(1.0);
  rep.beams_ddaf = conv.ddaf.stats().beams_valid;
  rep.beams_closest = conv.closest.stats().beams_valid;
  rep.dropped_no_odom = conv.primary().stats().dropped_no_odom;
  rep.resets = conv.primary().stats().resets;
  rep.non_finite += conv.primary().stats().non_finite;
  rep.below_min_rcs = conv.primary().stats().below_min_rcs;
  rep.data_time = t_end - t_begin;
  if (doppler) rep.doppler = doppler->stats();
  if (ghost) rep.ghost = ghost->stats();
  if (tagged) tagged->count(rep);
  out.commit();
  rep.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return rep;
}

void writeSummary(const std::string& path, const OfflineOptions& o, const OfflineReport& r,
                  const std::map<std::string, std::string>& extra) {
  using Json = nlohmann::ordered_json;  // members in the order written here
  auto counts = [](const std::map<std::string, uint64_t>& m) {
    Json j = Json::object();
    for (const auto& kv : m) j[kv.first] = kv.second;
    return j;
  };
  // A figure with `digits` decimals, as the text it replaces ("%.3f").
  auto fixed = [](double v, int digits) {
    char b[64];
    std::snprintf(b, sizeof(b), "%.*f", digits, v);
    return std::strtod(b, nullptr);
  };
  Json j;
  j["bag"] = o.bag;
  j["input"] = r.input;
  if (r.input == "laser_scan") j["beams_valid"] = r.beams_valid;
  if (r.input != "laser_scan") {  // a LaserScan bag has no converter stage
    j["converter"] = o.converter.converterName();
    j["scan_timing"] = o.converter.timingName();
    j["ddaf"] = {{"buffer_size", o.converter.buffer_size},
                 {"angular_resolution_deg", o.converter.angular_resolution},
                 {"bin_length_m", o.converter.bin_length},
                 {"max_range_m", o.converter.max_range},
                 {"lnib", o.converter.lnib},
                 {"min_rcs_dbsm", o.converter.min_rcs}};
    j["detections"] = {{"raw", r.raw_detections}, {"standard", r.beams_closest}, {"ddaf", r.beams_ddaf}};
    j["clouds"] = r.clouds;
  }
  j["scans"] = r.scans;
  j["odometry_source"] = r.odometry_source;
  j["dropped"] = {{"no_odometry", r.dropped_no_odom},
                  {"non_finite", r.non_finite},
                  {"below_min_rcs", r.below_min_rcs},
                  {"t_out_of_range", r.t_out_of_range},
                  {"odometry_non_finite", r.odometry_non_finite},
                  {"odometry_refused", r.odometry_refused},
                  {"odometry_duplicates", r.odometry_duplicates},
                  {"clouds", counts(r.dropped_clouds)},
                  {"time_resets", r.resets}};
  if (r.have_labels)
    j["labels"] = {{"labelled", r.labelled},
                   {"unmatched", r.unmatched},
                   {"by_class", counts(r.by_class)},
                   {"reached_scans_ddaf", counts(r.survived_ddaf)},
                   {"reached_scans_standard", counts(r.survived_closest)}};
  if (o.doppler.enabled) {
    const DopplerFilterStats& d = r.doppler;
    Json f = {{"max_residual", o.doppler.max_residual}, {"clouds", d.clouds},
              {"clouds_unjudged", d.clouds_unjudged},   {"kept", d.kept},
              {"dropped_inconsistent", d.dropped_inconsistent}, {"kept_unjudged", d.kept_unjudged}};
    if (r.have_labels) f["dropped_by_class"] = counts(r.doppler_dropped);
    j["doppler_filter"] = f;
  }
  if (o.ghost.enabled) {
    const BehindSurfaceStats& g = r.ghost;
    Json f = {{"clouds", g.clouds},
              {"kept", g.kept},
              {"dropped_behind_surface", g.dropped_behind_surface},
              {"kept_no_map", g.kept_no_map},
              {"kept_no_odometry", g.kept_no_odometry},
              {"kept_no_mount", g.kept_no_mount},
              {"map_points", g.map_points},
              {"map_points_refused", g.map_points_refused}};
    if (r.have_labels) f["dropped_by_class"] = counts(r.ghost_dropped);
    j["behind_surface_filter"] = f;
  }
  // The sink's members are JSON text; one that does not parse is kept as a
  // string (still a valid document) rather than lost.
  for (const auto& kv : extra) {
    Json v = Json::parse(kv.second, nullptr, /*allow_exceptions=*/false);
    j[kv.first] = v.is_discarded() ? Json(kv.second) : v;
  }
  j["data_time_s"] = fixed(r.data_time, 3);
  j["wall_time_s"] = fixed(r.wall_time, 3);
  j["real_time_factor"] = fixed(r.wall_time > 0 ? r.data_time / r.wall_time : 0.0, 2);
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << j.dump(2, ' ', false, Json::error_handler_t::replace) << "\n";
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace radar_slam
