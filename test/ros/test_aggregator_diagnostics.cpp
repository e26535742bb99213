// rostest: /diagnostics of the can_aggregator on a documented ARS408 bus
// (test/data/documented_bus_objects.candump, written by
// test/tools/make_documented_bus.py --seconds 2 --quality 1,0,1,0 --objects 2
// --seed 5): RadarState and VersionID per unit, quality learned per unit, and
// the unit in object mode an ERROR naming it and the command that fixes it.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <map>
#include <mutex>

#include "wait_for.h"

TEST(AggregatorDiagnostics, RadarStatePerUnitAndObjectModeIsAnError) {
  ros::NodeHandle nh;
  std::mutex m;
  std::vector<diagnostic_msgs::DiagnosticArray> diags;
  auto sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 50,
                                                            [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& d) {
                                                              std::lock_guard<std::mutex> l(m);
                                                              diags.push_back(*d);
                                                            });
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> l(m); return diags.size() >= 4; }, 20.0));
  std::lock_guard<std::mutex> l(m);
  // The last update: at least two passes over the 2 s log.
  std::map<std::string, diagnostic_msgs::DiagnosticStatus> by_name;
  for (const auto& st : diags.back().status) by_name[st.name.substr(st.name.find(": ") + 2)] = st;
  auto value = [&](const std::string& unit, const std::string& key) {
    for (const auto& v : by_name[unit].values)
      if (v.key == key) return v.value;
    return std::string("<missing>");
  };
  const char* quality[] = {"yes", "no", "", "no"};
  const char* names[] = {"Radar FL", "Radar FR", "Radar RL", "Radar RR"};
  for (int u = 0; u < 4; ++u) {
    const std::string n = names[u];
    ASSERT_TRUE(by_name.count(n)) << n;
    EXPECT_EQ(value(n, "firmware version"), "2.3.4") << n;
    EXPECT_EQ(value(n, "max distance (m)"), "196") << n;
    EXPECT_EQ(value(n, "sensor id (RadarState)"), std::to_string(u)) << n;
    EXPECT_EQ(value(n, "motion input"), "input ok") << n;
    EXPECT_EQ(value(n, "faults"), "none") << n;
    if (u == 2) continue;
    EXPECT_EQ(value(n, "output type"), "clusters") << n;
    EXPECT_EQ(value(n, "SendQuality"), u == 0 ? "1" : "0") << n;
    EXPECT_EQ(value(n, "sends quality (learned from the bus)"), quality[u]) << n;
    EXPECT_EQ(value(n, "short cycles"), "0") << n;
    EXPECT_EQ(by_name[n].level, diagnostic_msgs::DiagnosticStatus::OK) << n << ": " << by_name[n].message;
  }
  const auto& rl = by_name["Radar RL"];
  EXPECT_EQ(rl.level, diagnostic_msgs::DiagnosticStatus::ERROR);
  EXPECT_EQ(value("Radar RL", "output type"), "objects");
  EXPECT_NE(rl.message.find("RL sends objects, not the cluster list"), std::string::npos) << rl.message;
  EXPECT_NE(rl.message.find("radar_configure --unit RL --output-type clusters"), std::string::npos) << rl.message;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_aggregator_diagnostics");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  ros::shutdown();
  return r;
}
