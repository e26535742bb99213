#include "radar_slam/cli.h"

#include <algorithm>
#include <cstdlib>

namespace radar_slam {

Cli::Cli(int argc, char** argv, const std::vector<std::string>& value_options, const std::vector<std::string>& flags,
         const std::vector<std::string>& repeated) {
  auto in = [](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      help_ = true;
      continue;
    }
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      std::string key = a.substr(2), val;
      const auto eq = key.find('=');
      bool has_val = false;
      if (eq != std::string::npos && !in(repeated, key.substr(0, eq))) {
        val = key.substr(eq + 1);
        key = key.substr(0, eq);
        has_val = true;
      }
      if (in(flags, key)) {
        if (has_val) throw CliError("option --" + key + " takes no value");
        flags_[key] = true;
      } else if (in(value_options, key) || in(repeated, key)) {
        if (!has_val) {
          if (i + 1 >= argc) throw CliError("option --" + key + " needs a value");
          val = argv[++i];
        }
        if (in(repeated, key)) {
          repeated_[key].push_back(val);
        } else {
          values_[key] = val;
        }
      } else {
        throw CliError("unknown option --" + key + " (see --help)");
      }
      continue;
    }
    positional_.push_back(a);
  }
}

std::string Cli::get(const std::string& opt, const std::string& dflt) const {
  const auto it = values_.find(opt);
  return it == values_.end() ? dflt : it->second;
}

std::string Cli::require(const std::string& opt) const {
  const auto it = values_.find(opt);
  if (it == values_.end()) throw CliError("missing required option --" + opt + " (see --help)");
  return it->second;
}

double Cli::getDouble(const std::string& opt, double dflt) const {
  const auto it = values_.find(opt);
  if (it == values_.end()) return dflt;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end) throw CliError("option --" + opt + " needs a number, got '" + it->second + "'");
  return v;
}

long Cli::getInt(const std::string& opt, long dflt) const {
  const auto it = values_.find(opt);
  if (it == values_.end()) return dflt;
  char* end = nullptr;
  const long v = std::strtol(it->second.c_str(), &end, 10);
  if (end == it->second.c_str() || *end) throw CliError("option --" + opt + " needs an integer, got '" + it->second + "'");
  return v;
}

const std::vector<std::string>& Cli::all(const std::string& opt) const {
  static const std::vector<std::string> none;
  const auto it = repeated_.find(opt);
  return it == repeated_.end() ? none : it->second;
}

}  // namespace radar_slam
