// Regression tests for the bad inputs found by trying the tools as an adversary (ROS-free core): each one
// crashed, overflowed, read half a file without a word, or extrapolated
// nonsense before its fix. The fuzzers' crash reproducers are in
// test/fuzz/regressions/ (make fuzz replays them); the cases here assert the
// outcome as well.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "radar_slam/aggregator/replay_clock.h"
#include "radar_slam/can/candump.h"
#include "radar_slam/can/candump_source.h"
#include "radar_slam/can/codec.h"
#include "radar_slam/can/dbc.h"
#include "radar_slam/config.h"
#include "radar_slam/ekf/dead_reckoning_ekf.h"
#include "radar_slam/output_file.h"
#include "radar_slam/text_input.h"

using namespace radar_slam;
using namespace radar_slam::can;

namespace {
std::string readFile(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
void writeFile(const std::string& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
std::string gzipOf(const std::string& text, const std::string& path) {
  gzFile f = gzopen(path.c_str(), "wb");
  gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
  gzclose(f);
  return readFile(path);
}
std::string bigLog(int lines) {
  std::string s;
  for (int i = 0; i < lines; ++i) {
    char b[80];
    std::snprintf(b, sizeof b, "(1700000000.%06d) can0 701#%016X\n", i, i * 2654435761u);
    s += b;
  }
  return s;
}
}  // namespace

// Found by libFuzzer: the fractional digits were accumulated before the
// "6 digits" check, overflowing int64 (UBSan: signed integer overflow).
TEST(Robustness, CandumpTimestampWithManyFractionalDigitsIsRefusedNotOverflowed) {
  Received r;
  std::string err;
  EXPECT_FALSE(parseLogLine("(1700000000.11111111111111111111111) can0 300#0000", r, &err));
  EXPECT_EQ(err, "timestamp must have 6 fractional digits");
  EXPECT_FALSE(parseLogLine("(1700000000.99999999999999999999999999999999999999) can0 300#0000", r, &err));
  ASSERT_TRUE(parseLogLine("(1700000000.111111) can0 300#0000", r, &err)) << err;
  EXPECT_EQ(r.stamp_us, 1700000000111111LL);
}

// start_bit + length wrapped in the fit check: simulate_garage segfaulted in
// SignalCodec::encodeRaw, candump_to_bag exited 0 with garbage.
TEST(Robustness, DbcStartBitBeyondThePayloadIsRefusedWithTheLine) {
  const std::string head = "VERSION \"\"\n\nBO_ 768 Speed: 2 Vehicle\n";
  for (const char* sg : {" SG_ S : 4294967295|8@1+ (1,0) [0|0] \"\" X\n", " SG_ S : 4294967290|8@1+ (1,0) [0|0] \"\" X\n",
                         " SG_ S : 18446744073709551615|8@1+ (1,0) [0|0] \"\" X\n",
                         " SG_ S : 99999999999999999999999|8@1+ (1,0) [0|0] \"\" X\n",
                         " SG_ S : 4294967295|8@0+ (1,0) [0|0] \"\" X\n", " SG_ S : 8|4294967297@1+ (1,0) [0|0] \"\" X\n",
                         " SG_ S : 12|8@1+ (1,0) [0|0] \"\" X\n"}) {
    try {
      parseDbc(head + sg, "bad.dbc");
      ADD_FAILURE() << "accepted: " << sg;
    } catch (const DbcError& e) {
      EXPECT_EQ(e.line(), 4u) << e.what();
      EXPECT_NE(std::string(e.what()).find("'S'"), std::string::npos) << e.what();
    }
  }
  // The last bit still fits.
  const Database db = parseDbc(head + " SG_ S : 8|8@1+ (1,0) [0|0] \"\" X\n", "ok.dbc");
  EXPECT_EQ(db.messages[0].signals[0].start_bit, 8u);
}

TEST(Robustness, DbcNonFiniteFactorOffsetOrRangeIsRefused) {
  const std::string head = "BO_ 768 Speed: 2 Vehicle\n";
  for (const char* sg : {" SG_ S : 0|8@1+ (nan,0) [0|0] \"\" X\n", " SG_ S : 0|8@1+ (inf,0) [0|0] \"\" X\n",
                         " SG_ S : 0|8@1+ (1,nan) [0|0] \"\" X\n", " SG_ S : 0|8@1+ (1,0) [0|inf] \"\" X\n",
                         " SG_ S : 0|8@1+ (1,-inf) [0|0] \"\" X\n"}) {
    EXPECT_THROW(parseDbc(head + sg, "nan.dbc"), DbcError) << sg;
  }
}

TEST(Robustness, CodecRefusesASignalOutsideA64BytePayload) {
  Signal s;
  s.name = "S";
  s.start_bit = 4294967295u;
  s.length = 8;
  EXPECT_THROW(SignalCodec{s}, std::invalid_argument);
  s.start_bit = 0;
  s.length = 0;
  EXPECT_THROW(SignalCodec{s}, std::invalid_argument);
  s.length = 65;
  EXPECT_THROW(SignalCodec{s}, std::invalid_argument);
  s.length = 16;
  s.is_float = true;
  EXPECT_THROW(SignalCodec{s}, std::invalid_argument);
}

// A truncated or corrupt .gz read as a short log and exit 0 before.
TEST(Robustness, TruncatedGzipLogIsAnErrorNamingTheFileAndLine) {
  const std::string dir = testing::TempDir();
  const std::string gz = dir + "/trunc.candump.gz";
  const std::string full = gzipOf(bigLog(20000), gz);
  writeFile(gz, full.substr(0, full.size() / 2));
  CandumpSource src({gz, false, 1.0});
  Received r;
  size_t frames = 0;
  try {
    while (src.read(r, 0.0) != FrameSource::Result::kEnd) ++frames;
    ADD_FAILURE() << "a truncated log ended without an error after " << frames << " frames";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(gz + ":", 0), 0u) << what;
    EXPECT_NE(what.find("gzip"), std::string::npos) << what;
    EXPECT_GT(frames, 1000u);
    EXPECT_LT(frames, 20000u);
  }
}

TEST(Robustness, CorruptGzipLogIsAnError) {
  const std::string gz = testing::TempDir() + "/corrupt.candump.gz";
  std::string z = gzipOf(bigLog(20000), gz);
  for (size_t i = z.size() / 3; i < z.size() / 3 + 64; ++i) z[i] = static_cast<char>(z[i] ^ 0x5A);
  writeFile(gz, z);
  CandumpSource src({gz, false, 1.0});
  Received r;
  EXPECT_THROW(
      {
        while (src.read(r, 0.0) != FrameSource::Result::kEnd) {
        }
      },
      std::runtime_error);
}

TEST(Robustness, IntactGzipAndPlainLogsHaveNoError) {
  const std::string gz = testing::TempDir() + "/ok.candump.gz";
  gzipOf(bigLog(3000), gz);
  TextInput in(gz);
  std::string line;
  size_t n = 0;
  while (std::getline(in.stream(), line)) ++n;
  EXPECT_EQ(n, 3000u);
  EXPECT_EQ(in.error(), "");
}

// A +1000 s gap drove the EKF to x = 2377 m with no warning.
TEST(Robustness, EkfHoldsThePoseAcrossALongGapInsteadOfExtrapolating) {
  DeadReckoningEkf ekf;
  for (int i = 0; i <= 100; ++i) ekf.update(0.02 * i, 2.4, 0.0);
  const double x_before = ekf.state().x(0);
  EXPECT_NEAR(x_before, 4.8, 0.1);
  EXPECT_EQ(ekf.update(2.0 + 1000.0, 2.4, 0.0), DeadReckoningEkf::Result::kGapReset);
  EXPECT_EQ(ekf.gapResets(), 1u);
  EXPECT_NEAR(ekf.state().x(0), x_before, 1e-6);
  EXPECT_TRUE(std::isfinite(ekf.state().P(0, 0)));
  // It carries on from there with the new measurements.
  for (int i = 1; i <= 50; ++i) ekf.update(1002.0 + 0.02 * i, 2.4, 0.0);
  EXPECT_NEAR(ekf.state().x(0), x_before + 2.4, 0.3);
  // A gap between max_dt and max_gap is still predicted (and counted).
  DeadReckoningEkf e2;
  e2.update(0.0, 2.0, 0.0);
  e2.update(0.02, 2.0, 0.0);
  EXPECT_EQ(e2.update(1.02, 2.0, 0.0), DeadReckoningEkf::Result::kGap);
  EXPECT_NEAR(e2.state().x(0), 2.04, 0.05);
  EkfOptions bad;
  bad.max_gap = std::nan("");
  EXPECT_THROW(DeadReckoningEkf{bad}, std::invalid_argument);
}

// loop:=true with replay_rate:=2 re-based the offset on wall time at every
// wrap; log time runs twice as fast as wall time, so stamps went back.
TEST(Robustness, ReplayStampsKeepIncreasingAcrossLoopWrapsAtAnyRate) {
  for (bool restamp : {true, false}) {
    for (double rate : {0.5, 1.0, 2.0, 8.0}) {
      ReplayClock clock(restamp);
      const double log_t0 = 1700000000.0, wall0 = 1765800000.0, span = 5.6;
      double last = -1e300;
      for (int pass = 0; pass < 4; ++pass) {
        if (pass) clock.wrap();
        for (int k = 0; k <= 56; ++k) {
          const double log_t = log_t0 + 0.1 * k;
          const double wall = wall0 + (pass * span + 0.1 * k) / rate;  // paced at `rate`
          const double s = clock.stamp(log_t, wall);
          ASSERT_GT(s, last) << "restamp " << restamp << " rate " << rate << " pass " << pass << " k " << k;
          if (k > 0) {
            EXPECT_NEAR(s - last, 0.1, 1e-6);  // log spacing kept inside a pass
          }
          last = s;
        }
      }
      if (restamp) {
        ReplayClock c(true);
        EXPECT_DOUBLE_EQ(c.stamp(log_t0, wall0), wall0);  // the first frame is "now"
      }
      EXPECT_EQ(clock.wraps(), 3u);
    }
  }
}

TEST(Robustness, OutputThatIsAnInputIsRefusedThroughSymlinksAndHardLinks) {
  const std::string d = testing::TempDir() + "/robust_out";
  ::mkdir(d.c_str(), 0755);
  const std::string in = d + "/in.candump", sym = d + "/sym.bag", hard = d + "/hard.bag", other = d + "/other.bag";
  writeFile(in, "data\n");
  std::remove(sym.c_str());
  std::remove(hard.c_str());
  std::remove(other.c_str());
  ASSERT_EQ(::symlink(in.c_str(), sym.c_str()), 0);
  ASSERT_EQ(::link(in.c_str(), hard.c_str()), 0);
  EXPECT_THROW(refuseOutputOverInput(in, {in}), std::runtime_error);
  EXPECT_THROW(refuseOutputOverInput(d + "/./in.candump", {in}), std::runtime_error);
  EXPECT_THROW(refuseOutputOverInput(sym, {in}), std::runtime_error);
  EXPECT_THROW(refuseOutputOverInput(hard, {"", in}), std::runtime_error);
  EXPECT_NO_THROW(refuseOutputOverInput(other, {in}));  // does not exist yet
  writeFile(other, "x");
  EXPECT_NO_THROW(refuseOutputOverInput(other, {in}));
  EXPECT_EQ(readFile(in), "data\n");
}

TEST(Robustness, TwoOutputsThatAreOneFileAreRefusedByName) {
  const std::string d = testing::TempDir();
  const std::string a = d + "/out_a.json", link = d + "/out_a_link.json", b = d + "/out_b.csv";
  std::remove(a.c_str());
  std::remove(link.c_str());
  std::remove(b.c_str());
  try {  // the same path, not yet written
    refuseSharedOutputs({{"json", a}, {"landmarks-csv", b}, {"clusters-csv", a}});
    FAIL() << "two outputs on one path accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "--clusters-csv: " + a + " is also the --json output");
  }
  // Another spelling of one path, before either file exists (radar_slam_offline --scans-bag ./o/map.pgm --out o).
  EXPECT_THROW(refuseSharedOutputs({{"json", a}, {"clusters-csv", d + "/./out_a.json"}}), std::runtime_error);
  EXPECT_THROW(refuseSharedOutputs({{"json", a}, {"clusters-csv", d + "//out_a.json"}}), std::runtime_error);
  EXPECT_THROW(refuseSharedOutputs({{"out", "no_such_dir/map.pgm"}, {"scans-bag", "./no_such_dir//map.pgm"}}),
               std::runtime_error);
  EXPECT_THROW(refuseSharedOutputs({{"out", "no_such_dir/map.pgm"}, {"scans-bag", "no_such_dir/sub/../map.pgm"}}),
               std::runtime_error);
  EXPECT_THROW(refuseSharedOutputs({{"json", a}, {"clusters-csv", d + "/no_such_dir/../out_a.json"}}),
               std::runtime_error);
  EXPECT_NO_THROW(refuseSharedOutputs({{"out", "no_such_dir/map.pgm"}, {"scans-bag", "no_such_dir/map.yaml"}}));
  writeFile(a, "x");
  ASSERT_EQ(::symlink(a.c_str(), link.c_str()), 0);
  EXPECT_THROW(refuseSharedOutputs({{"json", a}, {"clusters-csv", link}}), std::runtime_error);  // one file
  EXPECT_NO_THROW(refuseSharedOutputs({{"json", a}, {"landmarks-csv", b}, {"clusters-csv", ""}}));
  EXPECT_NO_THROW(refuseSharedOutputs({}));
  EXPECT_EQ(readFile(a), "x");
}

TEST(Robustness, AtomicOutputLeavesTheOldFileUntilCommitAndNothingOnFailure) {
  const std::string p = testing::TempDir() + "/atomic.txt";
  writeFile(p, "old");
  {
    AtomicOutput o(p);
    writeFile(o.tempPath(), "half");
    EXPECT_EQ(readFile(p), "old");
  }  // not committed: the temporary goes, the old file stays
  EXPECT_EQ(readFile(p), "old");
  {
    AtomicOutput o(p);
    writeFile(o.tempPath(), "new");
    struct stat sb;
    ASSERT_EQ(::stat(o.tempPath().c_str(), &sb), 0);
    o.commit();
    EXPECT_NE(::stat(o.tempPath().c_str(), &sb), 0);
  }
  EXPECT_EQ(readFile(p), "new");
}

TEST(Robustness, NonFiniteMountingOrLatencyIsRefusedNamingTheField) {
  const std::string text = readFile(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  struct Case {
    std::string from, key;
  };
  // The FL unit's values as the file has them.
  const Case cases[] = {{"{x: -0.24,", "x"}, {"yaw_deg: 309.0}", "yaw_deg"}, {"latency: 0.010 ", "latency"}};
  for (const Case& c : cases) {
    const size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    for (const std::string bad : {".nan", ".inf", "-.inf"}) {
      std::string to = c.from;
      const size_t colon = to.find(':');
      const size_t end = to.find_first_of(",} ", colon + 2);
      to.replace(colon + 2, end - colon - 2, bad);
      std::string t = text;
      t.replace(at, c.from.size(), to);
      try {
        parseVehicleConfig(t, "bad.yaml", CONFIG_DIR);
        ADD_FAILURE() << to << " accepted";
      } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("units[FL]." + std::string(c.key == "latency" ? "" : "vcs_ned.") + c.key),
                  std::string::npos)
            << e.what();
      }
    }
  }
  EXPECT_NO_THROW(parseVehicleConfig(text, "ok.yaml", CONFIG_DIR));
}
