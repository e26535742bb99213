// Reading the deciders' and optimiser's .ini values: each key that is given
// must parse whole and lie in its range, or loading stops with the file,
// section, key and text named. A key that is not given keeps the struct's
// default (the only default; no literal of the loader's own).
#pragma once

#include <mrpt/config/CConfigFileBase.h>
#include <mrpt/system/COutputLogger.h>

#include <string>

namespace radar_slam {
namespace slam {

// A count option: kept when the key is absent, otherwise a whole number in
// [lo, hi] or refused naming the file, section, key and text (read_int would
// take "abc" as 0, and a negative LC_min_nodeid_diff, cast to a node id,
// silently ended every loop closure).
void readCount(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section,
               const std::string& key, int lo, int hi, int* value);

// A real option: kept when the key is absent, otherwise a finite number in
// [lo, hi] ((lo, hi] when above_lo: a divisor or a scale that must not be 0)
// or refused naming the file, section, key, text, range and unit (read_double
// takes "abc" as 0 and passes nan and inf on; a nan gate accepts nothing and
// compares false everywhere, silently).
// Returns whether the key was given (and read).
bool readReal(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section,
              const std::string& key, double lo, double hi, const char* unit, double* value, bool above_lo = false);

// An angle given in degrees in the .ini, in [lo_deg, hi_deg] ((lo_deg,
// hi_deg] when above_lo) as readReal, stored in radians.
void readDeg(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section,
             const std::string& key, double lo_deg, double hi_deg, double* rad, bool above_lo = false);

// A switch: kept when the key is absent, otherwise true / yes / 1 or false /
// no / 0 (any case), or refused naming the file, section, key and text
// (read_bool takes anything else, "ture" or "on" included, as false,
// silently).
void readSwitch(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section,
                const std::string& key, bool* value);

// class_verbosity: MRPT's level, 0 (debug) to 3 (error), 1 when absent, set on
// `logger`; refused by name otherwise (read_int took "abc" as 0, debug, and
// 9 as a level that prints nothing).
void readVerbosity(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section,
                   mrpt::system::COutputLogger* logger);

}  // namespace slam
}  // namespace radar_slam
