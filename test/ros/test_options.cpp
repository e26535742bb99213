// The key tables: one source per default and per limit. The converter's table
// against dynamic_reconfigure's generated DdafConfig (names, defaults, bounds),
// `--set` parsing (strict numbers, bounds, names in every error), and the
// reconfigure copy both ways.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "radar_slam/DdafConfig.h"
#include "radar_slam/offline/run_offline.h"
#include "radar_slam/ros/aggregator_ros.h"
#include "radar_slam/ros/ddaf_ros.h"
#include "radar_slam/ros/ego_motion_ros.h"
#include "radar_slam/ros/ekf_ros.h"

using radar_slam::ConverterOptions;
using radar_slam::DdafConfig;
using radar_slam::OptionError;

namespace {

template <class V>
const DdafConfig::ParamDescription<V>* described(const DdafConfig::AbstractParamDescriptionConstPtr& d) {
  return dynamic_cast<const DdafConfig::ParamDescription<V>*>(d.get());
}

std::string refusal(const std::string& key, const std::string& value) {
  ConverterOptions c;
  try {
    radar_slam::applyConverterSetting(c, key, value);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Options, ReconfigureFieldsAreConverterKeysWithTheSameBoundsAndDefaults) {
  const auto& table = ConverterOptions::table();
  const ConverterOptions defaults;
  const DdafConfig& dmin = DdafConfig::__getMin__();
  const DdafConfig& dmax = DdafConfig::__getMax__();
  const DdafConfig& ddef = DdafConfig::__getDefault__();
  int fields = 0;
  for (const auto& d : DdafConfig::__getParamDescriptions__()) {
    ++fields;
    const auto* k = table.find(d->name);
    ASSERT_NE(k, nullptr) << d->name;
    EXPECT_TRUE(k->reconfigurable) << d->name;
    ConverterOptions m = defaults;
    if (const auto* p = described<double>(d)) {
      EXPECT_EQ(dmin.*(p->field), k->min) << d->name;
      EXPECT_EQ(dmax.*(p->field), k->max) << d->name;
      EXPECT_EQ(ddef.*(p->field), k->real(m)) << d->name;
    } else if (const auto* p = described<int>(d)) {
      EXPECT_EQ(dmin.*(p->field), k->min) << d->name;
      EXPECT_EQ(dmax.*(p->field), k->max) << d->name;
      EXPECT_EQ(ddef.*(p->field), k->integer(m)) << d->name;
    } else {
      ADD_FAILURE() << d->name << ": neither double nor int";
    }
  }
  int reconfigurable = 0;
  for (const auto& k : table.keys()) reconfigurable += k.reconfigurable;
  EXPECT_EQ(fields, reconfigurable);
  EXPECT_EQ(fields, 5);
}

TEST(Options, ReconfigureCopiesEveryFieldBothWays) {
  ConverterOptions o;
  o.max_range = 20.0;
  o.buffer_size = 7;
  o.angular_resolution = 1.0;
  o.lnib = 5;
  o.bin_length = 0.75;
  DdafConfig cfg;
  radar_slam::toReconfigure(o, cfg);
  EXPECT_EQ(cfg.max_range, 20.0);
  EXPECT_EQ(cfg.buffer_size, 7);
  EXPECT_EQ(cfg.angular_resolution, 1.0);
  EXPECT_EQ(cfg.lnib, 5);
  EXPECT_EQ(cfg.bin_length, 0.75);
  ConverterOptions back;
  radar_slam::fromReconfigure(cfg, back);
  EXPECT_EQ(back.max_range, 20.0);
  EXPECT_EQ(back.buffer_size, 7);
  EXPECT_EQ(back.angular_resolution, 1.0);
  EXPECT_EQ(back.lnib, 5);
  EXPECT_EQ(back.bin_length, 0.75);
}

TEST(Options, SetParsesStrictlyAndNamesTheOption) {
  ConverterOptions c;
  radar_slam::applyConverterSetting(c, "buffer_size", "12");
  radar_slam::applyConverterSetting(c, "max_range", "15.5");
  radar_slam::applyConverterSetting(c, "converter", "closest");
  EXPECT_EQ(c.buffer_size, 12);
  EXPECT_EQ(c.max_range, 15.5);
  EXPECT_EQ(c.kind, radar_slam::ConverterKind::kClosest);
  // Each refusal is one line naming the option.
  for (const auto& kv : std::vector<std::pair<std::string, std::string>>{
           {"buffer_size", "4294967297"},  // wrapped to 1 before the tables
           {"buffer_size", "99999999999999999999"},
           {"buffer_size", "0"},
           {"buffer_size", "2.5"},
           {"buffer_size", ""},
           {"max_range", "nan"},
           {"max_range", "inf"},
           {"max_range", "1e400"},
           {"max_range", "12m"},
           {"lnib", "-1"},
           {"min_rcs", "-65"},
           {"min_rcs", "nan"},
           {"scan_time", "0"},
           {"converter", "median"},
           {"scan_timing", "Sweep"}}) {
    const std::string e = refusal(kv.first, kv.second);
    EXPECT_NE(e.find("--set ddaf." + kv.first), std::string::npos) << kv.first << "=" << kv.second << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  const std::string unknown = refusal("lnbi", "3");
  EXPECT_NE(unknown.find("--set ddaf.lnbi: unknown key"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("lnib"), std::string::npos) << unknown;  // the list of keys
}

TEST(Options, NodeTableHoldsTheConverterKeysAndItsOwn) {
  const auto docs = radar_slam::DdafRosOptions::docs();
  std::vector<std::string> names;
  for (const auto& d : docs) names.push_back(d.name);
  const std::vector<std::string> want = {"converter", "buffer_size", "angular_resolution", "bin_length",
                                         "max_range", "min_range", "lnib", "min_rcs", "scan_timing", "scan_time",
                                         "odom_frame", "base_frame", "tf_tolerance", "lazy", "publish_points",
                                         "doppler_filter", "doppler_max_residual", "config"};
  EXPECT_EQ(names, want);
  radar_slam::DdafRosOptions o;
  o.tf_tolerance = -1.0;
  EXPECT_THROW(radar_slam::DdafRosOptions::table().checkBounds(o), OptionError);
  o.tf_tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(radar_slam::DdafRosOptions::table().checkBounds(o), OptionError);
  o = radar_slam::DdafRosOptions();
  o.doppler.max_residual = 0.0;  // the Doppler stage needs a positive residual
  EXPECT_THROW(radar_slam::DdafRosOptions::table().checkBounds(o), OptionError);
}

namespace {
std::vector<std::string> namesOf(const std::vector<radar_slam::ParamDoc>& docs) {
  std::vector<std::string> n;
  for (const auto& d : docs) n.push_back(d.name);
  return n;
}
template <class T>
std::vector<std::string> keysOf(const radar_slam::OptionTable<T>& t) {
  std::vector<std::string> n;
  for (const auto& k : t.keys()) n.push_back(k.name);
  return n;
}
std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
}  // namespace

// The odometry, ego-motion and aggregator nodes read their component's table
// whole (no key listed twice), plus their own keys.
TEST(Options, EkfEgoAndAggregatorNodesIncludeTheirComponentsTables) {
  EXPECT_EQ(namesOf(radar_slam::EkfRosOptions::docs()),
            cat({"odom_frame", "base_frame", "publish_tf"}, keysOf(radar_slam::VelocityFusionOptions::table())));
  EXPECT_EQ(namesOf(radar_slam::EgoMotionRosOptions::docs()),
            cat(cat({"config", "base_frame"}, keysOf(radar_slam::EgoMotionOptions::table())), {"publish_filtered"}));
  EXPECT_EQ(namesOf(radar_slam::AggregatorRosOptions::docs()),
            (std::vector<std::string>{"config", "candump_file", "realtime", "replay_rate", "loop", "restamp",
                                      "fd_frames", "reconnect_min", "reconnect_max", "publish_static_tf",
                                      "speed_sigma", "yaw_rate_sigma",
                                      "shutdown_at_end", "interfaces"}));
  // A node value out of bounds is refused by name (rosparam reads through the same table).
  radar_slam::AggregatorRosOptions a;
  a.replay_rate = 0.0;
  try {
    radar_slam::AggregatorRosOptions::table().checkBounds(a);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "parameter 'replay_rate': 0 is outside (0, 1000]");
  }
  radar_slam::EkfRosOptions e;
  e.fusion.ekf.yaw_rate_sigma = -1.0;
  EXPECT_THROW(radar_slam::EkfRosOptions::table().checkBounds(e), OptionError);
  // The plain EKF the node runs and the fusion share one set of options.
  radar_slam::EkfRosOptions::table().set(e, "yaw_rate_sigma", "0.01");
  EXPECT_EQ(e.fusion.ekf.yaw_rate_sigma, 0.01);
  radar_slam::EgoMotionRosOptions g;
  radar_slam::EgoMotionRosOptions::table().set(g, "min_inliers", "5");
  EXPECT_EQ(g.ego.min_inliers, 5);
  EXPECT_THROW(radar_slam::EgoMotionRosOptions::table().set(g, "min_inliers", "2"), OptionError);
}

// The ddaf node's publish period is the configured aggregation cycle unless
// ~scan_time is given; --help says so instead of a number.
TEST(Options, DdafScanTimeIsShownAsTheConfiguredCycle) {
  for (const auto& d : radar_slam::DdafRosOptions::docs())
    if (d.name == "scan_time") EXPECT_EQ(d.value, "1 / aggregation.rate");
  for (const auto& d : ConverterOptions::table().docs(false))
    if (d.name == "scan_time") EXPECT_EQ(d.value, "0.072");  // the converter's own default (the documented cycle), for --set ddaf.scan_time
}

// ~interfaces from a launch file (a YAML list) or from a command line
// (_interfaces:=... is one string to roscpp): the same names either way; a
// wrong type or no name is an error naming the parameter, never the
// configuration's interfaces taken silently instead.
TEST(Options, CanInterfacesFromAListOrOneString) {
  using radar_slam::interfaceList;
  XmlRpc::XmlRpcValue list;
  list[0] = std::string("can0");
  list[1] = std::string("can1");
  EXPECT_EQ(interfaceList(list), (std::vector<std::string>{"can0", "can1"}));
  for (const char* text : {"can0,can1", "[can0, can1]", "can0 can1", "['can0', \"can1\"]"}) {
    XmlRpc::XmlRpcValue v(std::string{text});
    EXPECT_EQ(interfaceList(v), (std::vector<std::string>{"can0", "can1"})) << text;
  }
  auto refusal = [](XmlRpc::XmlRpcValue v) {
    try {
      interfaceList(v);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal(XmlRpc::XmlRpcValue(3)), "parameter 'interfaces': must be a list of CAN interface names or one string");
  EXPECT_EQ(refusal(XmlRpc::XmlRpcValue(std::string("[]"))), "parameter 'interfaces': no CAN interface named");
  XmlRpc::XmlRpcValue mixed;
  mixed[0] = std::string("can0");
  mixed[1] = 7;
  EXPECT_EQ(refusal(mixed), "parameter 'interfaces': element 1 is not a string");
  EXPECT_EQ(refusal(XmlRpc::XmlRpcValue(std::string("can0,can1,can0"))),
            "parameter 'interfaces': 'can0' is named twice (every frame would be read twice)");
  EXPECT_EQ(refusal(XmlRpc::XmlRpcValue(std::string("can_interface_too_long"))),
            "parameter 'interfaces': 'can_interface_too_long' is longer than a CAN interface name (15 characters)");
}
