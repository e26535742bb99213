// The statuses on /diagnostics, for the node-level tests (test_node_faults,
// test_replay_e2e): one subscriber, the latest status per name.
#pragma once

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>

#include <cctype>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

// The statuses of /diagnostics, the latest per name (the part after "node: ").
class Diagnostics {
 public:
  using DiagnosticStatus = diagnostic_msgs::DiagnosticStatus;
  explicit Diagnostics(ros::NodeHandle& nh)
      : sub_(nh.subscribe("/diagnostics", 100, &Diagnostics::onDiag, this)) {}
  void onDiag(const diagnostic_msgs::DiagnosticArray::ConstPtr& d) {
    std::lock_guard<std::mutex> l(m_);
    for (const auto& st : d->status) {
      const std::string name = st.name.substr(st.name.find(": ") + 2);
      latest_[name] = st;
      arrived_[name] = ros::WallTime::now();
      history_.push_back(st);
    }
    ++arrays_;
  }
  bool has(const std::string& name) {
    std::lock_guard<std::mutex> l(m_);
    return latest_.count(name) > 0;
  }
  DiagnosticStatus get(const std::string& name) {
    std::lock_guard<std::mutex> l(m_);
    return latest_[name];
  }
  // The first status whose name starts with prefix.
  DiagnosticStatus byPrefix(const std::string& prefix) {
    std::lock_guard<std::mutex> l(m_);
    for (const auto& kv : latest_)
      if (kv.first.compare(0, prefix.size(), prefix) == 0) return kv.second;
    return DiagnosticStatus();
  }
  // When the latest status of `name` arrived (0: never).
  ros::WallTime arrived(const std::string& name) {
    std::lock_guard<std::mutex> l(m_);
    auto it = arrived_.find(name);
    return it == arrived_.end() ? ros::WallTime() : it->second;
  }
  size_t arrays() {
    std::lock_guard<std::mutex> l(m_);
    return arrays_;
  }
  static std::string value(const DiagnosticStatus& s, const std::string& key) {
    for (const auto& v : s.values)
      if (v.key == key) return v.value;
    return "<missing " + key + ">";
  }
  static bool hasKey(const DiagnosticStatus& s, const std::string& key) {
    for (const auto& v : s.values)
      if (v.key == key) return true;
    return false;
  }
  // The value of `key` as a count; ~0 when missing or not a number.
  static uint64_t count(const DiagnosticStatus& s, const std::string& key) {
    const std::string v = value(s, key);
    return v.empty() || !isdigit(static_cast<unsigned char>(v[0])) ? ~0ull : std::stoull(v);
  }

 private:
  std::mutex m_;
  std::map<std::string, DiagnosticStatus> latest_;
  std::map<std::string, ros::WallTime> arrived_;
  std::vector<DiagnosticStatus> history_;
  size_t arrays_ = 0;
  ros::Subscriber sub_;
};
