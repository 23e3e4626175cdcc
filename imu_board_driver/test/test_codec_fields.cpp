// name:value payloads of D frames (board-protocol.md sections 2 and 4).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "imu_board_driver/data_fields.h"

using imu_board::DataFields;
using imu_board::FieldId;

namespace {
struct Recorder : imu_board::UnknownFieldSink {
  std::vector<std::string> unknown;
  std::vector<std::string> bad;
  void onUnknownField(std::string_view name) override { unknown.emplace_back(name); }
  void onBadValue(FieldId, std::string_view text) override { bad.emplace_back(text); }
};
}  // namespace

TEST(DataFields, EveryKnownNameRoundTrips) {
  for (int i = 0; i < imu_board::kFieldCount; ++i) {
    const auto id = static_cast<FieldId>(i);
    FieldId back;
    ASSERT_TRUE(imu_board::fieldFromName(imu_board::fieldName(id), back)) << imu_board::fieldName(id);
    EXPECT_EQ(back, id);
  }
  EXPECT_EQ(imu_board::kFieldCount, 38);
  FieldId id;
  EXPECT_FALSE(imu_board::fieldFromName("latg", id));  // names are case sensitive
  EXPECT_FALSE(imu_board::fieldFromName("", id));
  EXPECT_FALSE(imu_board::fieldFromName("hdops", id));
}

TEST(DataFields, IntegersDecimalsExponentsTrailingComma) {
  DataFields f;
  Recorder r;
  const int n = imu_board::parseDataFields(
      "ts:4294967295,ax:-12,q1:0.7071,dop:1.5e-3,latG:-53.9196,hdop:121,altP:+7,", f, &r);
  EXPECT_EQ(n, 7);
  EXPECT_TRUE(r.unknown.empty());
  EXPECT_TRUE(r.bad.empty());
  EXPECT_EQ(f.get(FieldId::ts), 4294967295.0);
  EXPECT_TRUE(f.isIntegral(FieldId::ts));
  EXPECT_EQ(f.get(FieldId::ax), -12);
  EXPECT_DOUBLE_EQ(f.get(FieldId::q1), 0.7071);
  EXPECT_FALSE(f.isIntegral(FieldId::q1));
  EXPECT_DOUBLE_EQ(f.get(FieldId::dop), 1.5e-3);
  EXPECT_DOUBLE_EQ(f.get(FieldId::latG), -53.9196);
  EXPECT_EQ(f.get(FieldId::altP), 7);
  EXPECT_FALSE(f.has(FieldId::ay));
  // Without the trailing comma, the same.
  DataFields g;
  EXPECT_EQ(imu_board::parseDataFields("x:1220,y:342,hdop:121", g, nullptr), 3);
  EXPECT_EQ(g.get(FieldId::hdop), 121);
}

TEST(DataFields, UnknownNamesIgnoredBadValuesDropOnlyTheirField) {
  DataFields f;
  Recorder r;
  const int n = imu_board::parseDataFields(
      "ax:1,zz:3,ay:abc,az:,gx:1.2.3,gy:-,gz:inf,mx:nan,my:1e999,mz:0x10,p:101325,nocolon,,", f, &r);
  EXPECT_EQ(n, 2);
  EXPECT_TRUE(f.has(FieldId::ax));
  EXPECT_TRUE(f.has(FieldId::p));
  for (FieldId id : {FieldId::ay, FieldId::az, FieldId::gx, FieldId::gy, FieldId::gz, FieldId::mx,
                     FieldId::my, FieldId::mz}) {
    EXPECT_FALSE(f.has(id)) << imu_board::fieldName(id);
  }
  EXPECT_EQ(r.unknown, (std::vector<std::string>{"zz"}));
  EXPECT_EQ(r.bad.size(), 9u);  // 8 bad values + "nocolon"
}

TEST(DataFields, RepeatedFieldKeepsLastValueAndEmptyPayload) {
  DataFields f;
  EXPECT_EQ(imu_board::parseDataFields("ax:1,ax:2.5,", f, nullptr), 1);
  EXPECT_EQ(f.get(FieldId::ax), 2.5);
  EXPECT_FALSE(f.isIntegral(FieldId::ax));
  EXPECT_EQ(imu_board::parseDataFields("", f, nullptr), 0);
  EXPECT_EQ(f.present, 0u);
}

// Found by fuzz_frame_decoder (test/fuzz/regressions/fuzz_frame_decoder/): a run of
// more than 18 digits overflowed the plain-integer accumulator (signed overflow, UB).
// Such a value is not a plain integer; from_chars parses it as a decimal.
TEST(DataFields, VeryLongDigitRunIsADecimalWithoutOverflow) {
  DataFields f;
  EXPECT_EQ(imu_board::parseDataFields("ax:77777777777777777777777,ay:-99999999999999999999,az:3",
                                       f, nullptr),
            3);
  EXPECT_DOUBLE_EQ(f.get(FieldId::ax), 7.7777777777777777777777e22);
  EXPECT_FALSE(f.isIntegral(FieldId::ax));
  EXPECT_DOUBLE_EQ(f.get(FieldId::ay), -1e20);
  EXPECT_TRUE(f.isIntegral(FieldId::az));
  EXPECT_EQ(f.get(FieldId::az), 3.0);
  // 15 digits is still a plain integer, exact.
  EXPECT_EQ(imu_board::parseDataFields("ts:999999999999999", f, nullptr), 1);
  EXPECT_TRUE(f.isIntegral(FieldId::ts));
  EXPECT_EQ(f.get(FieldId::ts), 999999999999999.0);
}
