#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "radar_slam/can/codec.h"
#include "radar_slam/can/dbc.h"

using namespace radar_slam::can;

namespace {
Database testDb() { return loadDbc(std::string(TEST_DATA_DIR) + "/multiplexed.dbc"); }

Frame frameOf(std::initializer_list<uint8_t> bytes) {
  Frame f;
  for (uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}
}  // namespace

TEST(Dbc, ParsesMessagesSignalsAndSections) {
  const Database db = testDb();
  ASSERT_EQ(db.messages.size(), 3u);
  const Message* m = db.message("Motorola");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->id, 257u);
  EXPECT_EQ(m->length, 8u);
  const Signal* mux = m->multiplexor();
  ASSERT_NE(mux, nullptr);
  EXPECT_EQ(mux->name, "Mux");
  EXPECT_EQ(mux->values.at(1), "one");
  EXPECT_EQ(m->signal("A")->multiplexed_by, 0);
  EXPECT_EQ(m->signal("B")->multiplexed_by, 1);
  EXPECT_TRUE(m->signal("B")->is_signed);
  EXPECT_EQ(m->signal("B")->order, ByteOrder::kMotorola);
  EXPECT_DOUBLE_EQ(m->signal("B")->offset, 5.0);
  EXPECT_EQ(m->signal("A")->unit, "V");
  const Message* e = db.message("Extended");
  ASSERT_NE(e, nullptr);
  EXPECT_TRUE(e->extended);
  EXPECT_EQ(e->id, 0x18FEF1FEu);
  EXPECT_TRUE(e->signal("F")->is_float);
  EXPECT_EQ(db.messageById(0x18FEF1FE, true), e);
}

TEST(Dbc, IntelDecodingMatchesHandComputedBits) {
  const Database db = testDb();
  const Message& m = *db.message("Intel");
  // U12 = 0xABC in bits 0..11; S10 raw = -3 (0x3FD) in bits 12..21.
  const uint64_t raw = 0xABCull | (0x3FDull << 12) | (0x123456789ull << 22);
  Frame f;
  f.len = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(raw >> (8 * i));
  EXPECT_DOUBLE_EQ(SignalCodec(*m.signal("U12")).decode(f), 0xABC);
  EXPECT_DOUBLE_EQ(SignalCodec(*m.signal("S10")).decode(f), -3 * 0.5 - 1.0);
  EXPECT_DOUBLE_EQ(SignalCodec(*m.signal("Big")).decode(f), static_cast<double>(0x123456789ull));
}

TEST(Dbc, MotorolaDecodingMatchesHandComputedBits) {
  const Database db = testDb();
  const Message& m = *db.message("Motorola");
  // Mux (bits 7..4 of byte 0) = 1; B = bits 3..0 of byte 0 then byte 1: raw 0xFFE = -2.
  // C = bytes 2..4 big-endian = 0x123456; D = bytes 5..6 = 0x8001 = -32767.
  const Frame f = frameOf({0x1F, 0xFE, 0x12, 0x34, 0x56, 0x80, 0x01, 0x00});
  EXPECT_DOUBLE_EQ(SignalCodec(*m.signal("Mux")).decode(f), 1.0);
  EXPECT_NEAR(SignalCodec(*m.signal("B")).decode(f), -2 * 0.01 + 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(SignalCodec(*m.signal("C")).decode(f), static_cast<double>(0x123456));
  EXPECT_DOUBLE_EQ(SignalCodec(*m.signal("D")).decode(f), -32767.0);
  const auto all = decodeMessage(m, f);
  // Only the signals of the active multiplexer value appear.
  std::vector<std::string> names;
  for (const auto& d : all) names.push_back(d.name);
  EXPECT_EQ(names, (std::vector<std::string>{"Mux", "B", "C", "D"}));
}

TEST(Dbc, FloatSignalsDecodeAsIeee) {
  const Database db = testDb();
  const Message& m = *db.message("Extended");
  Frame f;
  f.len = 8;
  const float v = -12.375f;
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) f.data[i] = static_cast<uint8_t>(bits >> (8 * i));
  EXPECT_FLOAT_EQ(static_cast<float>(SignalCodec(*m.signal("F")).decode(f)), v);
}

TEST(Dbc, EncodeDecodeRoundTripsForEverySignal) {
  const Database db = testDb();
  std::mt19937_64 rng(7);
  for (const auto& m : db.messages) {
    for (const auto& s : m.signals) {
      if (s.is_float) continue;
      const SignalCodec c(s);
      for (int i = 0; i < 2000; ++i) {
        const uint64_t mask = s.length >= 64 ? ~0ull : ((1ull << s.length) - 1);
        uint64_t raw = rng() & mask;
        if (s.is_signed && s.length < 64 && (raw >> (s.length - 1)) & 1) raw |= ~mask;
        const double value = s.is_signed ? static_cast<double>(static_cast<int64_t>(raw)) * s.factor + s.offset
                                         : static_cast<double>(raw & mask) * s.factor + s.offset;
        Frame f;
        f.len = static_cast<uint8_t>(m.length);
        for (unsigned b = 0; b < m.length; ++b) f.data[b] = rng() & 0xFF;  // other bits stay as they are
        const Frame before = f;
        ASSERT_TRUE(c.encode(value, f.data.data(), f.len)) << s.name;
        EXPECT_NEAR(c.decode(f), value, std::fabs(s.factor) * 1e-6 + std::fabs(value) * 1e-12) << s.name;
        // Bits outside the signal are untouched: re-encode the old value and compare.
        Frame g = f;
        ASSERT_TRUE(c.encode(c.decode(before), g.data.data(), g.len));
        EXPECT_TRUE(g == before) << s.name;
      }
    }
  }
}

TEST(Dbc, EncodeRefusesValuesOutsideTheRawRange) {
  const Database db = testDb();
  const SignalCodec u12(*db.message("Intel")->signal("U12"));
  Frame f;
  f.len = 8;
  EXPECT_TRUE(u12.encode(4095, f.data.data(), f.len));
  EXPECT_FALSE(u12.encode(4096, f.data.data(), f.len));
  EXPECT_FALSE(u12.encode(-1, f.data.data(), f.len));
  EXPECT_FALSE(u12.encode(NAN, f.data.data(), f.len));
  EXPECT_TRUE(u12.inRange(4095));
  const SignalCodec g(*db.message("Extended")->signal("G"));
  EXPECT_FALSE(g.inRange(0.0));  // DBC range [1|511]
}

TEST(Dbc, ErrorsNameTheFileAndLine) {
  const std::string bad =
      "VERSION \"\"\n"
      "BO_ 256 M: 8 A\n"
      " SG_ S : 60|8@1+ (1,0) [0|255] \"\" B\n";
  try {
    parseDbc(bad, "bad.dbc");
    FAIL() << "expected DbcError";
  } catch (const DbcError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_NE(std::string(e.what()).find("bad.dbc:3:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos) << e.what();
  }
  const std::string cases[] = {
      "BO_ 256 M: 8 A\n SG_ S : 0|8@2+ (1,0) [0|255] \"\" B\n",
      "BO_ 256 M: 8 A\n SG_ S : 0|8@1+ (1 0) [0|255] \"\" B\n",
      "BO_ 256 M: 8 A\n SG_ S : 0|0@1+ (1,0) [0|255] \"\" B\n",
      "BO_ 256 M: 8 A\n SG_ S m2 : 0|8@1+ (1,0) [0|255] \"\" B\n",
      " SG_ S : 0|8@1+ (1,0) [0|255] \"\" B\n",
      "BO_ 4096 M: 8 A\n",
      "BO_ 256 M: 8 A\nBO_ 256 N: 8 A\n",
      "BO_ 256 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|255] \"\" B\nVAL_ 256 T 0 \"x\" ;\n",
  };
  for (const auto& c : cases) EXPECT_THROW(parseDbc(c, "x.dbc"), DbcError) << c;
}

TEST(Dbc, DefaultRadarDbcParses) {
  const Database db = loadDbc(std::string(CONFIG_DIR) + "/ars408.dbc");
  ASSERT_NE(db.message("Cluster_1_General"), nullptr);
  EXPECT_EQ(db.message("Cluster_1_General")->id, 0x701u);
  EXPECT_EQ(db.message("Cluster_0_Status")->length, 5u);
  // The design card's example frame: 711#054FB1F57EA02199 is sensor 1's Cluster_1_General.
  Frame f = frameOf({0x05, 0x4F, 0xB1, 0xF5, 0x7E, 0xA0, 0x21, 0x99});
  const Message& m = *db.message("Cluster_1_General");
  EXPECT_DOUBLE_EQ(SignalCodec(*m.signal("Cluster_ID")).decode(f), 5.0);
  // DistLong: byte1 (0x4F) and the top 5 bits of byte2 (0xB1 >> 3 = 0x16): raw 0x4F<<5|0x16 = 2550.
  EXPECT_NEAR(SignalCodec(*m.signal("Cluster_DistLong")).decode(f), 2550 * 0.2 - 500, 1e-9);
  // RCS: byte 7 = 0x99 = 153 -> 153 * 0.5 - 64 = 12.5 dBsm.
  EXPECT_NEAR(SignalCodec(*m.signal("Cluster_RCS")).decode(f), 12.5, 1e-12);
}
