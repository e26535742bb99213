// A test helper that exposes our CAN layer to the Python oracle tests:
//   can_test_tool random N SEED OUT.candump OUT.jsonl  random frames written by our CandumpWriter,
//                                                      and the same frames as JSON (ground truth)
//   can_test_tool dump FILE.candump                    frames as our CandumpReader reads them (JSON lines)
//   can_test_tool decode DBC FILE.candump              every frame of a DBC message decoded by our codec
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <string>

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
  std::cerr << "usage: can_test_tool random N SEED OUT.candump OUT.jsonl | dump FILE | decode DBC FILE\n";
  return 2;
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
  return usage();
}
