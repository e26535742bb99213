#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include <zlib.h>

#include "radar_slam/can/candump.h"
#include "radar_slam/can/candump_source.h"

using namespace radar_slam::can;

namespace {
std::string readFile(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
}  // namespace

TEST(Candump, ParsesEveryFrameKind) {
  Frame f;
  ASSERT_TRUE(parseFrame("711#054FB1F57EA02199", f));
  EXPECT_EQ(f.id, 0x711u);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[0], 0x05);
  EXPECT_EQ(f.data[7], 0x99);

  ASSERT_TRUE(parseFrame("12345678#DEADBEEF", f));
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x12345678u);
  EXPECT_EQ(f.len, 4);

  ASSERT_TRUE(parseFrame("123#R", f));
  EXPECT_TRUE(f.rtr);
  EXPECT_EQ(f.len, 0);
  ASSERT_TRUE(parseFrame("124#R5", f));
  EXPECT_TRUE(f.rtr);
  EXPECT_EQ(f.len, 5);

  ASSERT_TRUE(parseFrame("333##1112233445566778899AABBCC", f));
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(f.fd_flags, kFdFlagBrs);
  EXPECT_EQ(f.len, 12);
  EXPECT_EQ(f.data[11], 0xCC);

  ASSERT_TRUE(parseFrame("7FF#", f));
  EXPECT_EQ(f.len, 0);

  ASSERT_TRUE(parseFrame("711#00.11.22", f));  // separators are accepted on input
  EXPECT_EQ(f.len, 3);
  EXPECT_EQ(f.data[2], 0x22);

  ASSERT_TRUE(parseFrame("711#0011223344556677_C", f));
  EXPECT_EQ(f.len8_dlc, 12);
  EXPECT_EQ(formatFrame(f), "711#0011223344556677_C");
}

TEST(Candump, RejectsMalformedFramesWithAReason) {
  Frame f;
  std::string why;
  EXPECT_FALSE(parseFrame("7111#00", f, &why));
  EXPECT_NE(why.find("3 (standard) or 8"), std::string::npos);
  EXPECT_FALSE(parseFrame("800#00", f, &why));
  EXPECT_NE(why.find("above 0x7FF"), std::string::npos);
  EXPECT_FALSE(parseFrame("711#0", f, &why));
  EXPECT_NE(why.find("odd"), std::string::npos);
  EXPECT_FALSE(parseFrame("711#001122334455667788", f, &why));
  EXPECT_NE(why.find("more than 8"), std::string::npos);
  EXPECT_TRUE(parseFrame("333##10011223344", f, &why));       // 5 bytes is an FD length...
  EXPECT_FALSE(parseFrame("333##1001122334455667788", f, &why));  // ...9 bytes is not
  EXPECT_NE(why.find("valid FD length"), std::string::npos);
  EXPECT_FALSE(parseFrame("711", f, &why));
  EXPECT_FALSE(parseFrame("711#R9", f, &why));
}

TEST(Candump, FileRoundTripIsByteExact) {
  const std::string text = readFile(std::string(TEST_DATA_DIR) + "/sample.candump");
  std::istringstream in(text);
  std::ostringstream out;
  CandumpReader reader(in);
  CandumpWriter writer(out);
  Received r;
  size_t n = 0;
  while (true) {
    const auto st = reader.next(r);
    if (st == CandumpReader::Status::kEnd) break;
    ASSERT_EQ(st, CandumpReader::Status::kFrame) << reader.error() << " at line " << reader.lineNumber();
    writer.write(r);
    ++n;
  }
  EXPECT_EQ(n, 10u);
  EXPECT_EQ(out.str(), text);
}

TEST(Candump, BadLinesAreReportedWithTheirLineNumberAndReadingGoesOn) {
  CandumpSource src({std::string(TEST_DATA_DIR) + "/bad.candump", false, 1.0});
  Received r;
  std::vector<size_t> bad_lines;
  size_t frames = 0;
  while (true) {
    const auto st = src.read(r, 0.0);
    if (st == FrameSource::Result::kEnd) break;
    if (st == FrameSource::Result::kBadInput) {
      bad_lines.push_back(src.lineNumber());
      EXPECT_NE(src.lastError().find("bad.candump:" + std::to_string(src.lineNumber()) + ": "), std::string::npos)
          << src.lastError();
    } else {
      ++frames;
    }
  }
  EXPECT_EQ(frames, 3u);  // lines 1, 8 (a 5-byte FD frame) and 10
  EXPECT_EQ(bad_lines, (std::vector<size_t>{2, 3, 4, 5, 6, 7, 9}));
  EXPECT_EQ(src.counters().at("bad_lines"), 7u);
}

TEST(Candump, MissingFileIsAClearError) {
  try {
    CandumpSource src({"/nonexistent/x.candump", false, 1.0});
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.candump"), std::string::npos);
  }
}

TEST(Candump, RandomFramesRoundTrip) {
  std::mt19937 rng(42);
  const unsigned fd_lengths[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (int i = 0; i < 20000; ++i) {
    Received r;
    r.stamp_us = 1600000000000000LL + static_cast<int64_t>(rng() % 1000000000);
    r.iface = (rng() % 2) ? "can0" : "vcan12";
    Frame& f = r.frame;
    f.extended = rng() % 2;
    f.id = f.extended ? (rng() & kEffMask) : (rng() & kSffMask);
    const unsigned kind = rng() % 4;
    if (kind == 0) {
      f.fd = true;
      f.fd_flags = rng() % 4;
      f.len = static_cast<uint8_t>(fd_lengths[rng() % 16]);
    } else if (kind == 1) {
      f.rtr = true;
      f.len = rng() % 9;
    } else {
      f.len = rng() % 9;
    }
    if (!f.rtr)
      for (unsigned b = 0; b < f.len; ++b) f.data[b] = rng() & 0xFF;
    const std::string line = formatLogLine(r);
    Received back;
    std::string why;
    ASSERT_TRUE(parseLogLine(line, back, &why)) << line << ": " << why;
    EXPECT_EQ(back.stamp_us, r.stamp_us);
    EXPECT_EQ(back.iface, r.iface);
    EXPECT_TRUE(back.frame == r.frame) << line;
    EXPECT_EQ(formatLogLine(back), line);
  }
}

TEST(Candump, RealtimeReplayPacesByTheLogTimestamps) {
  CandumpSource src({std::string(TEST_DATA_DIR) + "/sample.candump", true, 2.0});
  double now = 100.0;
  std::vector<double> sleeps;
  src.setClock([&] { return now; });
  src.setSleep([&](double s) {
    sleeps.push_back(s);
    now += s;
  });
  Received r;
  while (src.read(r, 0.0) != FrameSource::Result::kEnd) {
  }
  // The log spans 3.88 ms; at rate 2 the pacing sleeps add up to half of it.
  double total = 0;
  for (double s : sleeps) total += s;
  EXPECT_NEAR(total, 0.003880 / 2.0, 1e-12);
}

TEST(Candump, GzipLogsReadLikePlainOnes) {
  const std::string plain = std::string(TEST_DATA_DIR) + "/sample.candump";
  const std::string gz = testing::TempDir() + "/sample.candump.gz";
  {
    const std::string text = readFile(plain);
    gzFile f = gzopen(gz.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(gzwrite(f, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
    gzclose(f);
  }
  CandumpSource a({plain, false, 1.0}), b({gz, false, 1.0});
  Received ra, rb;
  size_t n = 0;
  while (true) {
    const auto sa = a.read(ra, 0.0), sb = b.read(rb, 0.0);
    ASSERT_EQ(sa, sb);
    if (sa == FrameSource::Result::kEnd) break;
    EXPECT_EQ(formatLogLine(ra), formatLogLine(rb));
    ++n;
  }
  EXPECT_EQ(n, 10u);
  EXPECT_DOUBLE_EQ(b.fractionRead(), 1.0);
}
