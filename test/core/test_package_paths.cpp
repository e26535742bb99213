// The one resolver of the package folder: environment override, package path,
// and a one-line error naming what to set.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "radar_slam/package_paths.h"

namespace {

struct EnvGuard {
  std::string name;
  bool had;
  std::string old;
  explicit EnvGuard(const char* n) : name(n), had(getenv(n) != nullptr), old(had ? getenv(n) : "") {}
  ~EnvGuard() {
    if (had) setenv(name.c_str(), old.c_str(), 1);
    else unsetenv(name.c_str());
  }
};

std::string makeFakePackage(const std::string& name) {
  char tmpl[] = "/tmp/radar_slam_pkg_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string pkg = dir + "/" + name;
  EXPECT_EQ(system(("mkdir -p " + pkg + "/config").c_str()), 0);
  std::ofstream(pkg + "/package.xml") << "<package format=\"2\">\n  <name>" << name << "</name>\n</package>\n";
  std::ofstream(pkg + "/config/tuktuk.yaml") << "units: []\n";
  return dir;
}

}  // namespace

TEST(PackagePaths, FoundThroughRosPackagePath) {
  EnvGuard a("ROS_PACKAGE_PATH"), b("RADAR_SLAM_PACKAGE_DIR");
  unsetenv("RADAR_SLAM_PACKAGE_DIR");
  const std::string other = makeFakePackage("not_radar_slam");
  const std::string ours = makeFakePackage("radar_slam");
  // An entry that is the package itself, and one that holds it.
  setenv("ROS_PACKAGE_PATH", (other + ":" + ours + "/radar_slam").c_str(), 1);
  EXPECT_EQ(radar_slam::packageDir(), ours + "/radar_slam");
  setenv("ROS_PACKAGE_PATH", ("/nonexistent::" + other + ":" + ours).c_str(), 1);
  EXPECT_EQ(radar_slam::configDir(), ours + "/radar_slam/config");
}

TEST(PackagePaths, EnvironmentOverrideMustBeThePackage) {
  EnvGuard a("ROS_PACKAGE_PATH"), b("RADAR_SLAM_PACKAGE_DIR");
  const std::string ours = makeFakePackage("radar_slam");
  setenv("ROS_PACKAGE_PATH", "", 1);
  setenv("RADAR_SLAM_PACKAGE_DIR", (ours + "/radar_slam").c_str(), 1);
  EXPECT_EQ(radar_slam::packageDir(), ours + "/radar_slam");
  setenv("RADAR_SLAM_PACKAGE_DIR", ours.c_str(), 1);  // the folder above it: refused by name
  try {
    radar_slam::packageDir();
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("RADAR_SLAM_PACKAGE_DIR=" + ours), std::string::npos) << e.what();
  }
}

TEST(PackagePaths, NothingFoundSaysWhatToSet) {
  EnvGuard a("ROS_PACKAGE_PATH"), b("RADAR_SLAM_PACKAGE_DIR");
  unsetenv("RADAR_SLAM_PACKAGE_DIR");
  const std::string other = makeFakePackage("not_radar_slam");
  setenv("ROS_PACKAGE_PATH", other.c_str(), 1);
  // The test binary is in devel/lib/radar_slam, beside which there is no share/radar_slam with config/.
  try {
    const std::string d = radar_slam::packageDir();
    FAIL() << "expected an error, got " << d;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("ROS_PACKAGE_PATH"), std::string::npos) << what;
    EXPECT_NE(what.find("RADAR_SLAM_PACKAGE_DIR"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}
