// radar_configure: writes an ARS408 RadarConfiguration (0x200 + 0x10·id) to
// set a unit's sensor id, output type, quality, extended info, max distance
// and RCS threshold. The only part of the package that ever writes to a bus.
#include <linux/can.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>

#include "radar_slam/can/candump.h"
#include "radar_slam/can/candump_source.h"
#include "radar_slam/can/radar_configure.h"
#include "radar_slam/can/socketcan_source.h"
#include "radar_slam/cli.h"
#include "radar_slam/package_paths.h"
#include "radar_slam/config.h"

using namespace radar_slam;

namespace {
const char* kHelp =
    "usage: radar_configure --unit NAME [SETTINGS] [--out FILE.candump] [--check-log FILE.candump]\n"
    "       radar_configure --unit NAME [SETTINGS] --interface IFACE --yes      (writes to a live bus)\n"
    "\n"
    "Builds one ARS408 RadarConfiguration frame (0x200 + 0x10*id) for a unit of\n"
    "the vehicle configuration. By default (--dry-run) it is written as a\n"
    "candump -l line to --out (default: standard output); nothing is sent.\n"
    "\n"
    "Settings (only those given are changed; each sets its _valid bit):\n"
    "  --sensor-id N           give the unit a new sensor id (0..7)\n"
    "  --output-type T         clusters | objects (radar_slam reads clusters)\n"
    "  --quality on|off        send Cluster_2_Quality after the general frames\n"
    "  --ext-info on|off       send extended information\n"
    "  --max-distance M        maximum distance in m (196..260; up to 1200 with extended range), 2 m steps\n"
    "  --rcs-threshold T       standard | high (high sensitivity)\n"
    "  --no-store              do not store in the unit's non-volatile memory (lost at power off)\n"
    "\n"
    "Other options:\n"
    "  --unit NAME             the unit (FL, FR, RL, RR in config/tuktuk.yaml); required\n"
    "  --config FILE           vehicle configuration (default: the package's config/tuktuk.yaml)\n"
    "  --dry-run               the default: write the frame to --out, send nothing\n"
    "  --out FILE              dry run: the candump file to write (refuses to overwrite)\n"
    "  --check-log FILE        dry run: apply the motion check and the confirmation to a recorded log\n"
    "  --interface IFACE       live: the SocketCAN interface the unit is on (must match the config)\n"
    "  --yes                   live: confirm that the frame is to be sent\n"
    "  --listen S              live: seconds to listen before sending (motion check), default 1.5\n"
    "  --confirm-timeout S     live: seconds to wait for the unit's next RadarState, default 3\n"
    "  -h, --help              this text\n"
    "\n"
    "Before sending, it listens to the bus and refuses while the vehicle reports\n"
    "motion (SpeedInformation above 0.05 m/s). After sending, it waits for the\n"
    "unit's next RadarState (at its new sensor id if that changed) and compares.\n"
    "Exit status: 0 done (and confirmed, live), 1 usage or refused, 3 not confirmed.\n";

const double kMovingSpeed = 0.05;  // m/s

int onOff(const Cli& cli, const std::string& opt) {
  if (!cli.has(opt)) return -1;
  const std::string v = cli.get(opt);
  if (v == "on") return 1;
  if (v == "off") return 0;
  throw CliError("--" + opt + ": expected on or off, got '" + v + "'");
}

long intIn(const Cli& cli, const std::string& opt, long lo, long hi) {
  const std::string v = cli.get(opt);
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || n < lo || n > hi)
    throw CliError("--" + opt + ": expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                   ", got '" + v + "'");
  return n;
}

can::RadarConfigRequest parseSettings(const Cli& cli) {
  can::RadarConfigRequest r;
  if (cli.has("sensor-id")) r.sensor_id = static_cast<int>(intIn(cli, "sensor-id", 0, 7));
  if (cli.has("output-type")) {
    const std::string v = cli.get("output-type");
    if (v == "clusters") r.output_type = 2;
    else if (v == "objects") r.output_type = 1;
    else throw CliError("--output-type: expected clusters or objects, got '" + v + "'");
  }
  r.send_quality = onOff(cli, "quality");
  r.send_ext_info = onOff(cli, "ext-info");
  if (cli.has("max-distance")) {
    const long m = intIn(cli, "max-distance", 196, 1200);
    if (m % 2) throw CliError("--max-distance: the unit takes 2 m steps, got " + std::to_string(m));
    r.max_distance = static_cast<double>(m);
  }
  if (cli.has("rcs-threshold")) {
    const std::string v = cli.get("rcs-threshold");
    if (v == "standard") r.rcs_threshold = 0;
    else if (v == "high") r.rcs_threshold = 1;
    else throw CliError("--rcs-threshold: expected standard or high, got '" + v + "'");
  }
  const bool any = r.sensor_id >= 0 || r.output_type >= 0 || r.send_quality >= 0 || r.send_ext_info >= 0 ||
                   r.max_distance >= 0 || r.rcs_threshold >= 0;
  if (!any) throw CliError("nothing to change: give at least one setting (see --help)");
  r.store_in_nvm = cli.flag("no-store") ? 0 : 1;
  return r;
}

void report(const can::ConfigureListener& l, const std::vector<std::string>& mism, const char* what) {
  if (mism.empty()) {
    std::printf("radar_configure: confirmed by %s RadarState\n", what);
  } else {
    for (const auto& m : mism) std::fprintf(stderr, "radar_configure: not confirmed: %s\n", m.c_str());
  }
  (void)l;
}

std::string hexId(uint32_t id) {
  char b[16];
  std::snprintf(b, sizeof(b), "0x%03X", id);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Cli cli(argc, argv,
            {"unit", "config", "sensor-id", "output-type", "quality", "ext-info", "max-distance", "rcs-threshold", "out",
             "check-log", "interface", "listen", "confirm-timeout"},
            {"dry-run", "yes", "no-store"});
    if (cli.help()) {
      std::cout << kHelp;
      return 0;
    }
    if (!cli.positional().empty()) throw CliError("unexpected argument '" + cli.positional()[0] + "' (see --help)");
    const bool live = cli.has("interface") || cli.flag("yes");
    if (live && cli.flag("dry-run")) throw CliError("--dry-run cannot be combined with --interface / --yes");
    if (live && !(cli.has("interface") && cli.flag("yes")))
      throw CliError("writing to a live bus needs both --interface IFACE and --yes (the default is --dry-run)");
    if (live && (cli.has("out") || cli.has("check-log")))
      throw CliError("--out and --check-log are for a dry run, not with --interface");
    const std::string unit_name = cli.require("unit");
    const VehicleConfig config = loadVehicleConfig(cli.get("config", configDir() + "/tuktuk.yaml"));
    const UnitConfig* unit = nullptr;
    for (const auto& u : config.units)
      if (u.name == unit_name) unit = &u;
    if (!unit) {
      std::string names;
      for (const auto& u : config.units) names += (names.empty() ? "" : ", ") + u.name;
      throw CliError("--unit: no unit '" + unit_name + "' in " + config.source + " (units: " + names + ")");
    }
    const can::RadarProtocol protocol = can::RadarProtocol::load(config.dbc_file, config.mapping_file);
    const can::RadarConfigRequest req = parseSettings(cli);
    for (const auto& u : config.units)
      if (req.sensor_id >= 0 && &u != unit && u.sensor_id == req.sensor_id && u.can_interface == unit->can_interface)
        throw CliError("--sensor-id: " + std::to_string(req.sensor_id) + " is unit " + u.name + "'s on " +
                       u.can_interface + "; two units on one bus need different ids");
    can::Frame frame;
    std::string why;
    if (!protocol.encodeConfiguration(unit->sensor_id, req, frame, &why)) throw CliError(why);
    const int confirm_id = req.sensor_id >= 0 ? req.sensor_id : unit->sensor_id;
    can::ConfigureListener listener(protocol, unit->sensor_id);

    if (!live) {
      if (cli.has("check-log")) {
        can::CandumpSourceOptions so;
        so.path = cli.get("check-log");
        so.realtime = false;
        can::CandumpSource src(so);
        can::Received r;
        listener.setSensorId(confirm_id);
        while (true) {
          const auto st = src.read(r, 0.0);
          if (st == can::FrameSource::Result::kEnd) break;
          if (st == can::FrameSource::Result::kFrame) listener.push(r);
        }
        if (listener.heardSpeed() && std::fabs(listener.lastSpeed()) > kMovingSpeed) {
          std::fprintf(stderr, "radar_configure: refused: the vehicle reports motion (%.2f m/s at CAN id %s in %s)\n",
                       listener.lastSpeed(), hexId(listener.lastSpeedId()).c_str(), so.path.c_str());
          return 1;
        }
      }
      can::Received out;
      out.stamp_us = static_cast<int64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                              std::chrono::system_clock::now().time_since_epoch())
                                              .count());
      out.iface = unit->can_interface;
      out.frame = frame;
      const std::string line = can::formatLogLine(out) + "\n";
      if (cli.has("out")) {
        const std::string path = cli.get("out");
        if (std::ifstream(path).good()) throw CliError("--out: " + path + " exists; not overwriting it");
        std::ofstream f(path);
        if (!(f << line)) throw CliError("--out: cannot write " + path);
        std::fprintf(stderr, "radar_configure: dry run: wrote %s for unit %s to %s (nothing sent)\n",
                     hexId(frame.id).c_str(), unit->name.c_str(), path.c_str());
      } else {
        std::cout << line;
      }
      if (cli.has("check-log")) {
        if (!listener.heardState()) {
          std::fprintf(stderr, "radar_configure: not confirmed: no RadarState of sensor %d in %s\n", confirm_id,
                       cli.get("check-log").c_str());
          return 3;
        }
        const auto mism = can::configurationMismatches(req, listener.state(), protocol.clusterOutputType());
        report(listener, mism, "the log's last");
        return mism.empty() ? 0 : 3;
      }
      return 0;
    }

    // Live.
    const std::string iface = cli.get("interface");
    if (iface != unit->can_interface)
      throw CliError("--interface: unit " + unit->name + " is on " + unit->can_interface + " in " + config.source +
                     ", not " + iface);
    const double listen_s = cli.getDouble("listen", 1.5), confirm_s = cli.getDouble("confirm-timeout", 3.0);
    if (!(listen_s > 0.0) || !(confirm_s > 0.0)) throw CliError("--listen and --confirm-timeout must be > 0");
    can::SocketCanOptions so;
    so.interfaces = {iface};
    so.fd_frames = false;
    can::SocketCanSource src(so);
    auto listen = [&](double seconds, bool stop_on_state) {
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
      const uint64_t before = listener.stateFrames();
      can::Received r;
      while (std::chrono::steady_clock::now() < end) {
        if (src.read(r, 0.05) == can::FrameSource::Result::kFrame) listener.push(r);
        if (stop_on_state && listener.stateFrames() > before) return;
      }
    };
    listen(listen_s, false);
    if (!listener.heardSpeed()) {
      std::fprintf(stderr, "radar_configure: refused: no SpeedInformation on %s in %.1f s, so standstill cannot be "
                           "checked\n", iface.c_str(), listen_s);
      return 1;
    }
    if (std::fabs(listener.lastSpeed()) > kMovingSpeed) {
      std::fprintf(stderr, "radar_configure: refused: the vehicle reports motion (%.2f m/s at CAN id %s)\n",
                   listener.lastSpeed(), hexId(listener.lastSpeedId()).c_str());
      return 1;
    }
    std::string err;
    const int fd = can::SocketCanSource::openRawSocket(iface, so, err);
    if (fd < 0) throw std::runtime_error(err);
    struct can_frame kf;
    std::memset(&kf, 0, sizeof(kf));
    kf.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u);
    kf.can_dlc = frame.len;
    std::memcpy(kf.data, frame.data.data(), frame.len);
    const ssize_t n = ::write(fd, &kf, sizeof(kf));
    ::close(fd);
    if (n != static_cast<ssize_t>(sizeof(kf)))
      throw std::runtime_error("cannot send on " + iface + ": " + std::strerror(errno));
    std::printf("radar_configure: sent %s to unit %s on %s\n", hexId(frame.id).c_str(), unit->name.c_str(),
                iface.c_str());
    listener.setSensorId(confirm_id);
    listen(confirm_s, true);
    if (!listener.heardState()) {
      std::fprintf(stderr, "radar_configure: not confirmed: no RadarState of sensor %d within %.1f s\n", confirm_id,
                   confirm_s);
      return 3;
    }
    const auto mism = can::configurationMismatches(req, listener.state(), protocol.clusterOutputType());
    report(listener, mism, "the unit's next");
    return mism.empty() ? 0 : 3;
  } catch (const CliError& e) {
    std::fprintf(stderr, "radar_configure: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "radar_configure: %s\n", e.what());
    return 1;
  }
}
