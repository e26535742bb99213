// Typed access to YAML configuration with errors that name the file and the
// field (ConfigError: "<file>: <field>: <reason>"). Used by every loader.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "radar_slam/config.h"
#include "radar_slam/options_table.h"

namespace radar_slam {

class YamlReader {
 public:
  explicit YamlReader(const std::string& file);

  static YAML::Node loadFile(const std::string& path);
  static YAML::Node loadText(const std::string& text, const std::string& source);

  template <typename T>
  T get(const YAML::Node& n, const std::string& key, const std::string& field) const {
    if (!n || !n.IsMap()) throw ConfigError(file_, field, "missing");
    const YAML::Node v = n[key];
    if (!v) throw ConfigError(file_, field, "missing");
    try {
      return v.as<T>();
    } catch (const YAML::Exception&) {
      throw ConfigError(file_, field, "has the wrong type");
    }
  }
  template <typename T>
  T getOr(const YAML::Node& n, const std::string& key, const std::string& field, T dflt) const {
    if (!n || !n.IsMap() || !n[key]) return dflt;
    return get<T>(n, key, field);
  }
  const std::string& file() const { return file_; }

  // A mapping section (`aggregation:`) through an option key table: each
  // entry set by its key, parsed strictly and bounds-checked by the table;
  // an unknown key, a value that is not a scalar or out of bounds is a
  // ConfigError naming "<section>.<key>". A missing section leaves `o` as it is.
  template <class T>
  void readSection(const YAML::Node& n, const std::string& section, const OptionTable<T>& table, T& o) const {
    if (!n) return;
    if (!n.IsMap()) throw ConfigError(file_, section, "must be a mapping");
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      const std::string field = section + "." + key;
      if (!kv.second.IsScalar()) throw ConfigError(file_, field, "must be a single value");
      try {
        table.set(o, key, kv.second.Scalar(), section + ".");
      } catch (const OptionError& e) {
        const std::string w = e.what(), head = field + ": ";
        throw ConfigError(file_, field, w.compare(0, head.size(), head) == 0 ? w.substr(head.size()) : w);
      }
    }
  }

 private:
  std::string file_;
};

}  // namespace radar_slam
