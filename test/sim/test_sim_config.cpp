// Bad input: unknown scenario, unreadable or inconsistent world files. Each
// error names the file and the field; simulate_garage exits non-zero with one
// line and leaves no output files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "radar_slam/sim/scenario.h"

using namespace radar_slam;
using namespace radar_slam::sim;
namespace fs = std::filesystem;

namespace {
const VehicleConfig& vehicle() {
  static const VehicleConfig v = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  return v;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A private copy of config/worlds with one text replacement in one file.
class WorldsCopy {
 public:
  WorldsCopy() {
    dir_ = fs::temp_directory_path() / ("radar_slam_worlds_" + std::to_string(::getpid()) + "_" + std::to_string(n_++));
    fs::remove_all(dir_);
    fs::copy(std::string(CONFIG_DIR) + "/worlds", dir_);
  }
  ~WorldsCopy() { fs::remove_all(dir_); }
  // Replaces `from` by `to` in `file`; fails the test if `from` is not there.
  void replace(const std::string& file, const std::string& from, const std::string& to) {
    std::string s = slurp(dir_ / file);
    const auto p = s.find(from);
    ASSERT_NE(p, std::string::npos) << from << " not in " << file;
    s.replace(p, from.size(), to);
    std::ofstream(dir_ / file) << s;
  }
  std::string dir() const { return dir_.string(); }

 private:
  fs::path dir_;
  static int n_;
};
int WorldsCopy::n_ = 0;

// The ConfigError message of loading `scenario`, or "" when it loads.
std::string loadError(const std::string& dir, const std::string& scenario = "garage_cars1_reflectors_low") {
  try {
    loadSetup(dir, scenario, vehicle(), 1);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SimConfig, EveryBundledScenarioLoads) {
  const auto all = loadScenarios(defaultWorldsDir());
  ASSERT_EQ(all.size(), 9u);  // seven garages, the snowy parking lot, the larger open lot
  int garage = 0, lots = 0;
  for (const auto& s : all) {
    EXPECT_EQ(loadError(defaultWorldsDir(), s.name), "") << s.name;
    garage += s.name.rfind("garage_", 0) == 0;
    lots += s.name == "parking_lot_snow" || s.name == "open_lot_snow";
  }
  EXPECT_EQ(garage, 7);
  EXPECT_EQ(lots, 2);
}

TEST(SimConfig, ScenarioSelectsCarsAndReflectorHeights) {
  const SimSetup none = loadSetup(defaultWorldsDir(), "garage_cars1_noreflectors", vehicle(), 1);
  const SimSetup low = loadSetup(defaultWorldsDir(), "garage_cars1_reflectors_low", vehicle(), 1);
  const SimSetup tripod = loadSetup(defaultWorldsDir(), "garage_cars2_reflectors_tripod", vehicle(), 1);
  auto count = [](const World& w, ObjectKind k, double* z = nullptr) {
    int n = 0;
    for (const auto& o : w.objects)
      if (o.kind == k) {
        ++n;
        if (z) *z = o.z;
      }
    return n;
  };
  double z_low = 0, z_tripod = 0;
  EXPECT_EQ(count(none.world, ObjectKind::kReflector), 0);
  EXPECT_EQ(count(low.world, ObjectKind::kReflector, &z_low), 5);
  EXPECT_EQ(count(tripod.world, ObjectKind::kReflector, &z_tripod), 5);
  EXPECT_DOUBLE_EQ(z_low, 0.64);
  EXPECT_DOUBLE_EQ(z_tripod, 1.2);
  EXPECT_NE(count(low.world, ObjectKind::kCar), count(tripod.world, ObjectKind::kCar));
  // A 0.1 m trihedral at 77 GHz: 4 pi a^4 / (3 lambda^2) = 27.5 m^2 = 14.4 dBsm.
  EXPECT_NEAR(trihedralRcsDbsm(0.1, 3.9e-3), 10 * std::log10(4 * kPi * 1e-4 / (3 * 3.9e-3 * 3.9e-3)), 1e-12);
  EXPECT_NEAR(trihedralRcsDbsm(0.1, 3.9e-3), 14.4, 0.05);
}

TEST(SimConfig, UnknownScenarioNamesTheScenarioFile) {
  const std::string e = loadError(defaultWorldsDir(), "no_such_garage");
  EXPECT_NE(e.find("scenarios.yaml: scenarios: unknown scenario 'no_such_garage'"), std::string::npos) << e;
}

TEST(SimConfig, UnreadableWorldFileIsNamed) {
  WorldsCopy w;
  w.replace("scenarios.yaml", "world: garage.yaml", "world: missing.yaml");  // the first scenario's
  const std::string e = loadError(w.dir(), "garage_cars1_noreflectors");
  EXPECT_NE(e.find("/missing.yaml: (file): cannot open"), std::string::npos) << e;
  WorldsCopy y;
  y.replace("garage.yaml", "objects:", "objects: [");
  EXPECT_NE(loadError(y.dir()).find("garage.yaml: line"), std::string::npos) << loadError(y.dir());
}

TEST(SimConfig, DuplicateUnitNamesAreRefused) {
  WorldsCopy w;
  w.replace("sensors.yaml", "{name: FR, phase_offset", "{name: FL, phase_offset");
  const std::string e = loadError(w.dir());
  EXPECT_NE(e.find("sensors.yaml: radar.units[1].name: duplicate unit name 'FL'"), std::string::npos) << e;
}

TEST(SimConfig, UnitNotOnTheVehicleIsRefused) {
  WorldsCopy w;
  w.replace("sensors.yaml", "{name: RR, phase_offset", "{name: XX, phase_offset");
  const std::string e = loadError(w.dir());
  EXPECT_NE(e.find("sensors.yaml: radar.units[3].name: unit 'XX' is not in the vehicle configuration"), std::string::npos)
      << e;
}

TEST(SimConfig, MaterialWithoutParametersIsRefused) {
  WorldsCopy w;
  w.replace("materials.yaml", "  steel_pole:\n", "  plywood: {}\n  steel_pole:\n");
  std::string e = loadError(w.dir());
  EXPECT_NE(e.find("materials.yaml: materials.plywood: has no parameters"), std::string::npos) << e;
  WorldsCopy m;
  m.replace("materials.yaml", "    rcs_sigma_db: 3.0\n    angle_exponent: 1.5\n", "    angle_exponent: 1.5\n");
  e = loadError(m.dir());
  EXPECT_NE(e.find("materials.yaml: materials.concrete.rcs_sigma_db: missing"), std::string::npos) << e;
}

TEST(SimConfig, UnknownMaterialAndDuplicateObjectAreRefused) {
  WorldsCopy w;
  w.replace("garage.yaml", "{name: east_wall, kind: wall, material: concrete", "{name: east_wall, kind: wall, material: cheese");
  std::string e = loadError(w.dir());
  EXPECT_NE(e.find("garage.yaml: objects[1].material: unknown material 'cheese'"), std::string::npos) << e;
  WorldsCopy d;
  d.replace("garage.yaml", "{name: column_c2,", "{name: column_c1,");
  e = loadError(d.dir());
  EXPECT_NE(e.find("garage.yaml: objects[7].name: duplicate object name 'column_c1'"), std::string::npos) << e;
}

TEST(SimConfig, RouteThroughAWallIsRefused) {
  WorldsCopy w;
  // Starting 5 m further east moves the east leg of the loop into the east wall.
  w.replace("garage.yaml", "start: {x: 12.0, y: 9.0", "start: {x: 17.0, y: 9.0");
  const std::string e = loadError(w.dir());
  EXPECT_NE(e.find("garage.yaml: route.pieces["), std::string::npos) << e;
  EXPECT_NE(e.find("'east_wall'"), std::string::npos) << e;
}

TEST(SimConfig, RouteThatDoesNotCloseIsRefused) {
  WorldsCopy w;
  w.replace("garage.yaml", "- {straight: 35.22}", "- {straight: 33.22}");
  EXPECT_NE(loadError(w.dir()).find("garage.yaml: route.pieces: the loop does not close"), std::string::npos)
      << loadError(w.dir());
}

// Moving objects: the set loads, and a path into a column, across the route,
// or a bad kind, speed or set name is refused naming the file and the field.
TEST(SimConfig, MovingObjectsLoadAndBadOnesAreRefused) {
  const SimSetup s = loadSetup(defaultWorldsDir(), "garage_cars1_moving", vehicle(), 1);
  ASSERT_EQ(s.world.movers.size(), 2u);
  EXPECT_EQ(s.world.object(s.world.movers[0].object).name, "moving_car");
  EXPECT_TRUE(s.world.object(s.world.movers[0].object).moving);
  EXPECT_EQ(s.world.object(s.world.movers[1].object).kind, ObjectKind::kPedestrian);
  EXPECT_FALSE(s.world.movers[0].scatterers.empty());
  const SimSetup st = loadSetup(defaultWorldsDir(), "garage_cars1_reflectors_low", vehicle(), 1);
  EXPECT_TRUE(st.world.movers.empty());
  // The movers add nothing to the static geometry.
  EXPECT_EQ(s.world.segments.size(), st.world.segments.size());
  EXPECT_EQ(s.world.scatterers.size(), st.world.scatterers.size());

  const std::string car = "path: [[16.0, 12.5], [42.0, 12.5]]";
  struct Case {
    std::string from, to, expect;
  } cases[] = {
      {car, "path: [[16.0, 12.5], [42.0, 16.0]]", "garage.yaml: movers.traffic[0]: its outline passes"},  // into column/cars
      {car, "path: [[16.0, 12.5], [42.0, 9.5]]", "from the route"},
      {car, "path: [[16.0, 12.5]]", "garage.yaml: movers.traffic[0].path: missing"},
      {"kind: car, material: car, size", "kind: column, material: car, size", "movers.traffic[0].kind: must be car or pedestrian"},
      {"speed: 3.0", "speed: -3.0", "movers.traffic[0].speed: must be in (0, 20] m/s"},
      {"size: [4.5, 1.8], speed", "size: [0, 1.8], speed", "movers.traffic[0].size"},
  };
  for (const Case& c : cases) {
    WorldsCopy w;
    w.replace("garage.yaml", c.from, c.to);
    const std::string e = loadError(w.dir(), "garage_cars1_moving");
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.to << ": " << e;
  }
  WorldsCopy w;
  w.replace("scenarios.yaml", "movers: traffic", "movers: rush_hour");
  const std::string e = loadError(w.dir(), "garage_cars1_moving");
  EXPECT_NE(e.find("garage.yaml: movers.rush_hour: no such moving-object set"), std::string::npos) << e;
}

// The executable: one line on stderr naming file and field, status 1, no files.
TEST(SimConfig, SimulateGarageLeavesNothingBehindOnBadInput) {
  WorldsCopy w;
  w.replace("materials.yaml", "  steel_pole:\n", "  plywood: {}\n  steel_pole:\n");
  const fs::path out = fs::temp_directory_path() / ("radar_slam_badout_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  const fs::path err = out.string() + ".err";
  const std::vector<std::string> bad = {" --scenario garage_cars1_reflectors_low --worlds " + w.dir(),
                                       " --scenario no_such_scenario",
                                       " --scenario garage_cars1_reflectors_low --speed 9"};
  for (const std::string& args : bad) {
    const std::string cmd = std::string(SIMULATE_GARAGE) + args + " --out " + out.string() + " > /dev/null 2> " + err.string();
    const int st = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 1) << args;
    const std::string msg = slurp(err);
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
    EXPECT_EQ(msg.rfind("simulate_garage: ", 0), 0u) << msg;
    EXPECT_TRUE(fs::is_empty(out)) << args;
  }
  EXPECT_NE(slurp(err).find("--speed"), std::string::npos);
  fs::remove_all(out);
  fs::remove(err);
}
