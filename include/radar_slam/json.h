// One way to write a string into our JSON outputs (summary.json, the
// simulator's and evaluate_landmarks' reports): quoted and escaped by
// nlohmann::json, so a path or a name with a quote, a backslash or a control
// character still gives valid JSON; bytes that are not UTF-8 become U+FFFD.
#pragma once

#include <string>

namespace radar_slam {

// `s` as a JSON string literal, quotes included.
std::string jsonString(const std::string& s);

}  // namespace radar_slam
