#include "radar_slam/package_paths.h"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace radar_slam {

namespace {

bool isFile(const std::string& path) { return std::ifstream(path).good(); }

// A folder is the package when its package.xml names radar_slam and it holds
// config/tuktuk.yaml.
bool isPackage(const std::string& dir) {
  std::ifstream f(dir + "/package.xml");
  if (!f) return false;
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str().find("<name>radar_slam</name>") != std::string::npos &&
         isFile(dir + "/config/tuktuk.yaml");
}

std::vector<std::string> splitPath(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ':') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::string executableDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "";
  std::string exe(buf, static_cast<size_t>(n));
  const auto p = exe.find_last_of('/');
  return p == std::string::npos ? std::string() : exe.substr(0, p);
}

}  // namespace

std::string packageDir() {
  if (const char* env = std::getenv("RADAR_SLAM_PACKAGE_DIR")) {
    if (isPackage(env)) return env;
    throw std::runtime_error(std::string("RADAR_SLAM_PACKAGE_DIR=") + env +
                             ": not the radar_slam package (no package.xml naming it, or no config/tuktuk.yaml)");
  }
  const char* rpp = std::getenv("ROS_PACKAGE_PATH");
  for (const auto& entry : splitPath(rpp ? rpp : "")) {
    if (isPackage(entry)) return entry;
    if (isPackage(entry + "/radar_slam")) return entry + "/radar_slam";
  }
  const std::string exe_dir = executableDir();  // PREFIX/lib/radar_slam
  if (!exe_dir.empty()) {
    const std::string share = exe_dir + "/../../share/radar_slam";
    if (isPackage(share)) return share;
  }
  throw std::runtime_error(
      "cannot find the radar_slam package: source a devel or install space's setup.bash "
      "(ROS_PACKAGE_PATH), or set RADAR_SLAM_PACKAGE_DIR");
}

std::string configDir() { return packageDir() + "/config"; }

}  // namespace radar_slam
