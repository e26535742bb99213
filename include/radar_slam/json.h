// A string as a JSON literal, quoted and escaped by nlohmann::json, for the
// JSON text still written by hand: the simulator's NAME.json (its fixed-decimal
// numbers, "%.3f", are part of its byte-for-byte reproducibility, which
// nlohmann's shortest round-trip numbers would change) and the SLAM sink's
// summary members. summary.json and evaluate_landmarks' report are whole
// nlohmann documents. A path or a name with a quote, a backslash or a control
// character still gives valid JSON; bytes that are not UTF-8 become U+FFFD.
#pragma once

#include <string>

namespace radar_slam {

// `s` as a JSON string literal, quotes included.
std::string jsonString(const std::string& s);

}  // namespace radar_slam
