#include "ini_values.h"

#include <mrpt/core/exceptions.h>
#include <mrpt/core/format.h>
#include <mrpt/system/COutputLogger.h>
#include <mrpt/system/string_utils.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <string>

namespace radar_slam {
namespace slam {

namespace {
// The key's text, trimmed; empty when the key is absent or has no value (the
// struct's default is kept then).
std::string given(const mrpt::config::CConfigFileBase& c, const std::string& s, const std::string& key) {
  return mrpt::system::trim(c.read_string(s, key, "", false));
}
}  // namespace

void readCount(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& s,
               const std::string& key, int lo, int hi, int* value) {
  const std::string text = given(c, s, key);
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

bool readReal(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& s,
              const std::string& key, double lo, double hi, const char* unit, double* value, bool above_lo) {
  const std::string text = given(c, s, key);
  if (text.empty()) return false;
  // strtod, as read_double's atof, so that a number reads to the same bits
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  const bool whole = end == text.c_str() + text.size();
  if (!whole || !std::isfinite(v) || v > hi || v < lo || (above_lo && v == lo))
    THROW_EXCEPTION(mrpt::format("%s [%s]: %s (%s) must be a number in %s%g, %g] %s", fname.c_str(), s.c_str(),
                                 key.c_str(), text.c_str(), above_lo ? "(" : "[", lo, hi, unit));
  *value = v;
  return true;
}

void readDeg(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section,
             const std::string& key, double lo_deg, double hi_deg, double* rad, bool above_lo) {
  double deg = 0.0;  // an absent key leaves the default in radians as it is, no round trip through degrees
  if (readReal(c, fname, section, key, lo_deg, hi_deg, "deg", &deg, above_lo)) *rad = deg * M_PI / 180.0;
}

void readSwitch(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& s,
                const std::string& key, bool* value) {
  const std::string text = given(c, s, key);
  if (text.empty()) return;
  const std::string t = mrpt::system::lowerCase(text);
  if (t == "true" || t == "yes" || t == "1")
    *value = true;
  else if (t == "false" || t == "no" || t == "0")
    *value = false;
  else
    THROW_EXCEPTION(mrpt::format("%s [%s]: %s (%s) must be a switch: true or false (yes / no, 1 / 0)", fname.c_str(),
                                 s.c_str(), key.c_str(), text.c_str()));
}

void readVerbosity(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& s,
                   mrpt::system::COutputLogger* logger) {
  int level = int(mrpt::system::LVL_INFO);
  readCount(c, fname, s, "class_verbosity", int(mrpt::system::LVL_DEBUG), int(mrpt::system::LVL_ERROR), &level);
  logger->setMinLoggingLevel(mrpt::system::VerbosityLevel(level));
}

}  // namespace slam
}  // namespace radar_slam
