// Reading the deciders' and optimiser's .ini values: each key that is given
// must parse whole and lie in its range, or loading stops with the file,
// section, key and text named. A key that is not given keeps the struct's
// default (the only default; no literal of the loader's own).
#pragma once

#include <mrpt/config/CConfigFileBase.h>

#include <string>

namespace radar_slam {
namespace slam {

// A count option: kept when the key is absent, otherwise a whole number in
// [lo, hi] or refused naming the file, section, key and text (read_int would
// take "abc" as 0, and a negative LC_min_nodeid_diff, cast to a node id,
// silently ended every loop closure).
void readCount(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section,
               const std::string& key, int lo, int hi, int* value);

// An angle given in degrees in the .ini, stored in radians; left as it is
// (the struct's default, the only default) when the key is not given.
void readDeg(const mrpt::config::CConfigFileBase& c, const std::string& section, const std::string& key,
             double& rad);

}  // namespace slam
}  // namespace radar_slam
