// Typed access to YAML configuration with errors that name the file and the
// field (ConfigError: "<file>: <field>: <reason>"). Used by every loader.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "radar_slam/config.h"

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

 private:
  std::string file_;
};

}  // namespace radar_slam
