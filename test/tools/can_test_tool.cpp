// A test helper that exposes our CAN layer to the Python oracle tests:
//   can_test_tool random N SEED OUT.candump OUT.jsonl  random frames written by our CandumpWriter,
//                                                      and the same frames as JSON (ground truth)
//   can_test_tool dump FILE.candump                    frames as our CandumpReader reads them (JSON lines)
//   can_test_tool decode DBC FILE.candump              every frame of a DBC message decoded by our codec
//   can_test_tool aggregate CONFIG FILE.candump        the aggregator's books and per-unit counts (JSON)
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <vector>
#include <random>
#include <string>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/can/candump.h"
#include "radar_slam/can/codec.h"
#include "radar_slam/can/dbc.h"

using namespace radar_slam::can;

namespace {

std::string hex(const Frame& f) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (unsigned i = 0; i < f.len && !f.rtr; ++i) {
    s += d[f.data[i] >> 4];
    s += d[f.data[i] & 15];
  }
  return s;
}

void json(std::ostream& o, const Received& r) {
  const Frame& f = r.frame;
  o << "{\"t_us\":" << r.stamp_us << ",\"iface\":\"" << r.iface << "\",\"id\":" << f.id
    << ",\"ext\":" << (f.extended ? "true" : "false") << ",\"rtr\":" << (f.rtr ? "true" : "false")
    << ",\"fd\":" << (f.fd ? "true" : "false") << ",\"brs\":" << ((f.fd_flags & kFdFlagBrs) ? "true" : "false")
    << ",\"esi\":" << ((f.fd_flags & kFdFlagEsi) ? "true" : "false") << ",\"len\":" << unsigned(f.len)
    << ",\"data\":\"" << hex(f) << "\"}\n";
}

int usage() {
  std::cerr << "usage: can_test_tool random N SEED OUT.candump OUT.jsonl | dump FILE | decode DBC FILE | "
               "aggregate CONFIG FILE\n";
  return 2;
}

int aggregate(const std::string& config_path, const std::string& log) {
  using namespace radar_slam;
  const VehicleConfig config = loadVehicleConfig(config_path);
  const RadarProtocol protocol = RadarProtocol::load(config.dbc_file, config.mapping_file);
  Aggregator agg(config, protocol, config.aggregation);
  std::vector<uint64_t> with_quality(config.units.size(), 0), cycle_dets(config.units.size(), 0);
  uint64_t twists = 0, clouds = 0;
  std::map<std::string, uint64_t> rejects;
  std::vector<std::string> details;
  agg.setRejectHook([&](Reject why, const Received&, const std::string& d) {
    if (isError(why) && details.size() < 10) details.push_back(std::string(rejectName(why)) + ": " + d);
  });
  Aggregator::Output out;
  auto drain = [&]() {
    for (const auto& c : out.cycles) {
      for (size_t i = 0; i < config.units.size(); ++i) {
        if (config.units[i].index != c.unit) continue;
        cycle_dets[i] += c.detections.size();
        for (const auto& d : c.detections) with_quality[i] += d.has_quality ? 1 : 0;
      }
    }
    twists += out.twists.size();
    clouds += out.clouds.size();
    out.clear();
  };
  std::ifstream in(log);
  if (!in) {
    std::cerr << log << ": cannot open\n";
    return 1;
  }
  CandumpReader rd(in);
  Received r;
  while (true) {
    const auto st = rd.next(r);
    if (st == CandumpReader::Status::kEnd) break;
    if (st == CandumpReader::Status::kBadLine) {
      std::cerr << log << ":" << rd.lineNumber() << ": " << rd.error() << "\n";
      return 1;
    }
    agg.push(r, out);
    drain();
  }
  agg.finish(out);
  drain();
  const auto& s = agg.stats();
  std::printf("{\"frames\":%llu,\"used\":%llu,\"padded\":%llu,\"twists\":%llu,\"clouds\":%llu,\"rejected\":{",
              (unsigned long long)s.frames, (unsigned long long)s.used, (unsigned long long)s.padded,
              (unsigned long long)twists, (unsigned long long)clouds);
  bool first = true;
  for (size_t i = 0; i < kRejectCount; ++i) {
    if (!s.rejected[i]) continue;
    std::printf("%s\"%s\":%llu", first ? "" : ",", rejectName(static_cast<Reject>(i)),
                (unsigned long long)s.rejected[i]);
    first = false;
  }
  std::printf("},\"first_rejects\":[");
  for (size_t i = 0; i < details.size(); ++i) std::printf("%s\"%s\"", i ? "," : "", details[i].c_str());
  std::printf("],\"units\":[");
  for (size_t i = 0; i < config.units.size(); ++i) {
    const UnitStats& u = s.units[i];
    std::printf("%s{\"name\":\"%s\",\"cycles\":%llu,\"short_cycles\":%llu,\"detections\":%llu,"
                "\"published_detections\":%llu,\"with_quality\":%llu,\"quality_frames\":%llu,"
                "\"cycles_missing_quality\":%llu,\"padded\":%llu,\"sends_quality\":%d,\"state_frames\":%llu,"
                "\"version_frames\":%llu,\"output_type\":%d,\"send_quality\":%d,\"max_distance\":%g,"
                "\"version\":\"%d.%d.%d\",\"missing_in_cloud\":%llu}",
                i ? "," : "", config.units[i].name.c_str(), (unsigned long long)u.cycles,
                (unsigned long long)u.short_cycles, (unsigned long long)u.detections,
                (unsigned long long)cycle_dets[i], (unsigned long long)with_quality[i],
                (unsigned long long)u.quality_frames, (unsigned long long)u.cycles_missing_quality,
                (unsigned long long)u.padded_frames, u.sends_quality, (unsigned long long)u.state_frames,
                (unsigned long long)u.version_frames, u.state.output_type, u.state.send_quality, u.state.max_distance,
                u.version.major, u.version.minor, u.version.patch, (unsigned long long)u.missing_in_cloud);
  }
  std::printf("]}\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string cmd = argv[1];
  if (cmd == "random" && argc == 6) {
    const long n = std::stol(argv[2]);
    std::mt19937 rng(static_cast<unsigned>(std::stoul(argv[3])));
    std::ofstream log(argv[4]), js(argv[5]);
    CandumpWriter w(log);
    const unsigned fd_len[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
    int64_t t = 1700000000000000LL;
    for (long i = 0; i < n; ++i) {
      Received r;
      t += 1 + rng() % 5000;
      r.stamp_us = t;
      r.iface = (rng() % 3) ? "can0" : "can1";
      Frame& f = r.frame;
      f.extended = rng() % 3 == 0;
      f.id = f.extended ? (rng() & kEffMask) : (rng() & kSffMask);
      const unsigned kind = rng() % 6;
      if (kind == 0) {
        f.fd = true;
        f.fd_flags = rng() % 4;
        f.len = static_cast<uint8_t>(fd_len[rng() % 16]);
      } else if (kind == 1) {
        f.rtr = true;
        f.len = rng() % 9;
      } else {
        f.len = rng() % 9;
      }
      if (!f.rtr)
        for (unsigned b = 0; b < f.len; ++b) f.data[b] = rng() & 0xFF;
      w.write(r);
      json(js, r);
    }
    return 0;
  }
  if (cmd == "dump" && argc == 3) {
    std::ifstream in(argv[2]);
    CandumpReader rd(in);
    Received r;
    while (true) {
      const auto st = rd.next(r);
      if (st == CandumpReader::Status::kEnd) break;
      if (st == CandumpReader::Status::kBadLine) {
        std::cerr << argv[2] << ":" << rd.lineNumber() << ": " << rd.error() << "\n";
        return 1;
      }
      json(std::cout, r);
    }
    return 0;
  }
  if (cmd == "decode" && argc == 4) {
    const Database db = loadDbc(argv[2]);
    std::ifstream in(argv[3]);
    CandumpReader rd(in);
    Received r;
    std::printf("[\n");
    bool first = true;
    while (rd.next(r) == CandumpReader::Status::kFrame) {
      const Message* m = db.messageById(r.frame.id, r.frame.extended);
      if (!m) continue;
      std::printf("%s{\"id\":%u,\"signals\":{", first ? "" : ",\n", r.frame.id);
      first = false;
      bool f2 = true;
      for (const auto& d : decodeMessage(*m, r.frame)) {
        if (std::isnan(d.value))
          std::printf("%s\"%s\":NaN", f2 ? "" : ",", d.name.c_str());
        else if (std::isinf(d.value))
          std::printf("%s\"%s\":%sInfinity", f2 ? "" : ",", d.name.c_str(), d.value < 0 ? "-" : "");
        else
          std::printf("%s\"%s\":%.17g", f2 ? "" : ",", d.name.c_str(), d.value);
        f2 = false;
      }
      std::printf("}}");
    }
    std::printf("\n]\n");
    return 0;
  }
  if (cmd == "aggregate" && argc == 4) return aggregate(argv[2], argv[3]);
  return usage();
}
