#include "radar_slam/offline/candump_to_bag.h"

#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <cstdio>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/can/candump_source.h"
#include "radar_slam/ros/ego_motion_ros.h"
#include "radar_slam/ros/conversions.h"

namespace radar_slam {

CandumpToBagReport candumpToBag(const std::string& path, rosbag::Bag& bag, const CandumpToBagOptions& o) {
  VehicleConfig config = loadVehicleConfig(o.config);
  for (const auto& kv : o.aggregation_settings)
    AggregatorOptions::table().set(config.aggregation, kv.first, kv.second, "--set aggregation.");
  config.aggregation.validate();
  o.fusion.validate();
  const can::RadarProtocol protocol = can::RadarProtocol::load(config.dbc_file, config.mapping_file);
  Aggregator agg(config, protocol);
  DeadReckoningEkf ekf(o.fusion.ekf);
  const VelocityFusionOptions& fo = o.fusion;
  const bool fuse = fo.use_radar_velocity;
  if (fuse && !o.ego_motion) throw std::runtime_error("fusing the radar velocity needs the ego-motion (ego_motion)");
  VelocityFusionEkf fusion(fo);
  std::unique_ptr<EgoMotionEstimator> ego;
  if (o.ego_motion) ego = std::make_unique<EgoMotionEstimator>(EgoMotionEstimator::mountsOf(config), o.ego);
  if (o.ego_filter && !o.ego_motion) throw std::runtime_error("the ego-motion filter needs the ego-motion (ego_motion)");
  EgoTwistFilter ego_filter(o.ego_filter_options);
  Time last_odom = -1e300;
  can::CandumpSource src({path, false, 1.0});
  CandumpToBagReport rep;

  agg.setRejectHook([&](Reject why, const can::Received&, const std::string& detail) {
    if (rep.first_errors.size() < 20 && isError(why))
      rep.first_errors.push_back(path + ":" + std::to_string(src.lineNumber()) + ": " + rejectName(why) +
                                 (detail.empty() ? "" : " (" + detail + ")"));
  });


  // /tf_static is recorded latched, as rosbag record does, so rosbag play latches it too.
  auto latched = boost::make_shared<ros::M_string>();
  (*latched)["type"] = ros::message_traits::datatype<tf2_msgs::TFMessage>();
  (*latched)["md5sum"] = ros::message_traits::md5sum<tf2_msgs::TFMessage>();
  (*latched)["message_definition"] = ros::message_traits::definition<tf2_msgs::TFMessage>();
  (*latched)["latching"] = "1";
  (*latched)["callerid"] = "/candump_to_bag";

  Aggregator::Output out;
  bool first = true;
  auto flushOut = [&]() {
    for (const auto& c : out.cycles) {
      ++rep.cycles;
      if (c.short_cycle) ++rep.short_cycles;
      if (!o.write_detections) continue;
      const UnitConfig* u = config.unitByIndex(c.unit);
      if (u) bag.write("radar/detections", ros_conv::toRos(c.meas_time), ros_conv::toDetectionArray(c, *u));
    }
    for (const auto& c : out.clouds) {
      ++rep.clouds;
      rep.points += c.points.size();
      bag.write("radar/points", ros_conv::toRos(c.stamp), ros_conv::toPointCloud2(c, config.base_frame));
      EgoMotion m;
      EgoReject why;
      if (!ego) continue;
      if (!ego->estimate(c, m, &why)) {
        ++rep.ego_refused[egoRejectName(why)];
        continue;
      }
      ++rep.ego_twists;
      bag.write("radar/ego_twist", ros_conv::toRos(m.stamp), ros_conv::toEgoTwist(m, config.base_frame));
      if (o.ego_filter) {
        const EgoMotion f = ego_filter.update(m);
        bag.write("radar/ego_twist_filtered", ros_conv::toRos(f.stamp), ros_conv::toEgoTwist(f, config.base_frame));
      }
      if (fuse) {
        Eigen::Matrix2d R;
        R << m.cov(0, 0), m.cov(0, 2), m.cov(2, 0), m.cov(2, 2);
        fusion.addRadar(m.stamp, m.vx, m.yaw_rate, R);
      }
    }
    for (const auto& t : out.twists) {
      ++rep.twists;
      bag.write("vehicle/twist", ros_conv::toRos(t.stamp),
                ros_conv::toTwist(t, config.base_frame, o.speed_sigma, o.yaw_rate_sigma));
      EkfState s;
      Time ts = t.stamp;
      if (fuse) {
        fusion.addVehicle(t.stamp, t.speed, t.yaw_rate, o.speed_sigma * o.speed_sigma, o.yaw_rate_sigma * o.yaw_rate_sigma);
        s = fusion.state();  // at the newest measurement, a twist or a radar cycle
        if (!(s.stamp > last_odom)) continue;
        last_odom = ts = s.stamp;
      } else {
        const double before = ekf.state().stamp;
        const auto er =
            ekf.update(t.stamp, t.speed, t.yaw_rate, o.speed_sigma * o.speed_sigma, o.yaw_rate_sigma * o.yaw_rate_sigma);
        if (er == DeadReckoningEkf::Result::kGapReset || er == DeadReckoningEkf::Result::kTimeBackwards) {
          char buf[200];
          std::snprintf(buf, sizeof buf, "%s:%zu: log time %s %.3f s to %.6f: odometry %s", path.c_str(),
                        src.lineNumber(), er == DeadReckoningEkf::Result::kGapReset ? "gap of" : "jumped back",
                        std::fabs(t.stamp - before), t.stamp,
                        er == DeadReckoningEkf::Result::kGapReset ? "pose held across it, not extrapolated"
                                                                  : "restarted at the origin");
          if (rep.warnings.size() < 20) rep.warnings.push_back(buf);
        }
        if (er == DeadReckoningEkf::Result::kGapReset) ++rep.odometry_gaps;
        if (er == DeadReckoningEkf::Result::kTimeBackwards) ++rep.odometry_resets;
        s = ekf.state();
      }
      bag.write("odometry", ros_conv::toRos(ts), ros_conv::toOdometry(s, config.odom_frame, config.base_frame));
      tf2_msgs::TFMessage tf;
      tf.transforms.push_back(ros_conv::toTransform(s.pose(), ts, config.odom_frame, config.base_frame));
      bag.write("/tf", ros_conv::toRos(ts), tf);
    }
    out.clear();
  };

  can::Received r;
  uint64_t n = 0;
  while (true) {
    const auto st = src.read(r, 0.0);
    if (st == can::FrameSource::Result::kEnd) break;
    if (st == can::FrameSource::Result::kBadInput) {
      ++rep.bad_lines;
      ++rep.rejected["bad_log_line"];
      if (rep.first_errors.size() < 20) rep.first_errors.push_back(src.lastError());
      continue;
    }
    ++rep.frames;
    const double t = can::toSeconds(r.stamp_us);
    if (first) {
      first = false;
      rep.start = t;
      tf2_msgs::TFMessage stat_tf;
      stat_tf.transforms = ros_conv::radarStaticTransforms(config, t);
      bag.write("/tf_static", ros_conv::toRos(t), stat_tf, latched);
    }
    rep.end = std::max(rep.end, t);
    agg.push(r, out);
    flushOut();
    if (o.progress && (++n % 20000) == 0) o.progress(src.fractionRead());
  }
  agg.finish(out);
  flushOut();
  for (size_t i = 0; i < kRejectCount; ++i) {
    const Reject why = static_cast<Reject>(i);
    if (!agg.stats().rejected[i]) continue;
    rep.rejected[rejectName(why)] = agg.stats().rejected[i];
    if (!isError(why)) rep.ignored += agg.stats().rejected[i];
  }
  rep.used = agg.stats().used;
  rep.padded = agg.stats().padded;
  rep.fusion = fusion.counts();
  if (o.progress) o.progress(1.0);
  return rep;
}

}  // namespace radar_slam
