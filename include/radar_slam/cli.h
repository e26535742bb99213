// A small command-line parser shared by the executables: `--key value`,
// `--flag`, repeated `--set k=v`, positional arguments and --help. Errors are
// one line naming the option.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace radar_slam {

class CliError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Cli {
 public:
  // `value_options` take a value, `flags` do not, `repeated` may appear many times.
  Cli(int argc, char** argv, const std::vector<std::string>& value_options, const std::vector<std::string>& flags,
      const std::vector<std::string>& repeated = {});

  bool help() const { return help_; }
  bool has(const std::string& opt) const { return values_.count(opt) || flags_.count(opt); }
  std::string get(const std::string& opt, const std::string& dflt = "") const;
  std::string require(const std::string& opt) const;
  double getDouble(const std::string& opt, double dflt) const;
  long getInt(const std::string& opt, long dflt) const;
  bool flag(const std::string& opt) const { return flags_.count(opt) > 0; }
  const std::vector<std::string>& all(const std::string& opt) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  bool help_ = false;
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> flags_;
  std::map<std::string, std::vector<std::string>> repeated_;
  std::vector<std::string> positional_;
};

}  // namespace radar_slam
