// Documentation of a node's parameters, built from a default-constructed
// options struct so that --help, the README table (checked by a test) and the
// code share one set of defaults.
#pragma once

#include <iomanip>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace radar_slam {

struct ParamDoc {
  std::string name;     // without the leading ~
  std::string value;    // the default, as the README shows it
  std::string unit;
  std::string meaning;
};

inline std::string docValue(bool b) { return b ? "true" : "false"; }
inline std::string docValue(int v) { return std::to_string(v); }
inline std::string docValue(const std::string& s) { return s.empty() ? "\"\"" : s; }
inline std::string docValue(double v) {
  std::ostringstream o;
  o << v;
  std::string s = o.str();
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

inline void printParams(std::ostream& os, const std::vector<ParamDoc>& docs) {
  os << "parameters (private, default, unit):\n";
  for (const auto& d : docs)
    os << "  ~" << std::left << std::setw(20) << d.name << " " << std::setw(22) << d.value << " "
       << std::setw(11) << d.unit << " " << d.meaning << "\n";
}

// Keys of a tool's `--set PREFIX.KEY=VALUE`, one line each.
inline void printKeys(std::ostream& os, const std::string& prefix, const std::vector<ParamDoc>& docs) {
  for (const auto& d : docs)
    os << "  " << std::left << std::setw(44) << (prefix + d.name) << " " << std::setw(22) << d.value << " "
       << std::setw(11) << d.unit << " " << d.meaning << "\n";
}

}  // namespace radar_slam
