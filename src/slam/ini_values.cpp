#include "ini_values.h"

#include <mrpt/core/exceptions.h>
#include <mrpt/core/format.h>
#include <mrpt/system/string_utils.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <string>

namespace radar_slam {
namespace slam {

void readCount(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& s,
               const std::string& key, int lo, int hi, int* value) {
  const std::string text = mrpt::system::trim(c.read_string(s, key, "", false));
  if (text.empty()) return;
  size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || v < lo || v > hi)
    THROW_EXCEPTION(mrpt::format("%s [%s]: %s (%s) must be a whole number in [%d, %d]", fname.c_str(), s.c_str(),
                                 key.c_str(), text.c_str(), lo, hi));
  *value = int(v);
}

void readReal(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& s,
              const std::string& key, double lo, double hi, const char* unit, double* value, bool above_lo) {
  const std::string text = mrpt::system::trim(c.read_string(s, key, "", false));
  if (text.empty()) return;
  // strtod, as read_double's atof, so that a number reads to the same bits
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  const bool whole = end == text.c_str() + text.size();
  if (!whole || !std::isfinite(v) || v > hi || v < lo || (above_lo && v == lo))
    THROW_EXCEPTION(mrpt::format("%s [%s]: %s (%s) must be a number in %s%g, %g] %s", fname.c_str(), s.c_str(),
                                 key.c_str(), text.c_str(), above_lo ? "(" : "[", lo, hi, unit));
  *value = v;
}

void readDeg(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section,
             const std::string& key, double lo_deg, double hi_deg, double* rad, bool above_lo) {
  double deg = *rad * 180.0 / M_PI;
  const std::string text = mrpt::system::trim(c.read_string(section, key, "", false));
  if (text.empty()) return;  // the default stays in radians as it is, no round trip through degrees
  readReal(c, fname, section, key, lo_deg, hi_deg, "deg", &deg, above_lo);
  *rad = deg * M_PI / 180.0;
}

}  // namespace slam
}  // namespace radar_slam
