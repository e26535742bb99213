#include "ini_values.h"

#include <mrpt/core/exceptions.h>
#include <mrpt/core/format.h>
#include <mrpt/system/string_utils.h>

#include <cmath>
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

void readDeg(const mrpt::config::CConfigFileBase& c, const std::string& section, const std::string& key,
             double& rad) {
  if (c.keyExists(section, key)) rad = c.read_double(section, key, 0.0, false) * M_PI / 180.0;
}

}  // namespace slam
}  // namespace radar_slam
