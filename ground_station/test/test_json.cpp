#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "ground_station/json.h"

using namespace ground_station;

TEST(JsonWriter, ObjectsArraysAndCommas) {
  JsonWriter w;
  w.beginObject().key("a").integer(1).key("b").beginArray().fixed(1.5, 3).fixed(2.0, 3).null().endArray();
  w.key("c").beginObject().endObject().key("d").boolean(false).endObject();
  EXPECT_EQ(w.str(), R"({"a":1,"b":[1.5,2,null],"c":{},"d":false})");
}

TEST(JsonWriter, NumbersNonFiniteAndNegativeZero) {
  JsonWriter w;
  w.beginArray().fixed(NAN, 2).fixed(INFINITY, 2).fixed(-0.0001, 2).fixed(-12.345, 1).general(4.9e-5, 4).fixed(1e300, 2);
  w.endArray();
  // 1e300 with 2 decimals does not fit the buffer: significant digits instead
  EXPECT_EQ(w.str(), "[null,null,0,-12.3,4.9e-05,1e+300]");
}

TEST(JsonWriter, EscapesAndRepairsUtf8) {
  std::string out;
  appendJsonString(out, std::string("a\"b\\c\n\x01\x7f", 8));
  EXPECT_EQ(out, "\"a\\\"b\\\\c\\n\\u0001\\u007f\"");
  out.clear();
  appendJsonString(out, "\xC3\xA9 ok");  // é stays
  EXPECT_EQ(out, "\"\xC3\xA9 ok\"");
  out.clear();
  appendJsonString(out, "\xFF\xC3(\xED\xA0\x80\xC0\xAF");  // invalid, truncated, surrogate, overlong
  EXPECT_EQ(out, "\"\xEF\xBF\xBD\xEF\xBF\xBD(\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD\"");
}

TEST(JsonReader, FlatObjects) {
  FlatObject o;
  std::string e;
  ASSERT_TRUE(parseFlatObject(R"( {"type":"rate", "hz": 2.5e1, "on":true, "x":null, "s":"\u00e9\n\ud83d\ude00"} )", &o, &e)) << e;
  EXPECT_EQ(o["type"].text, "rate");
  EXPECT_DOUBLE_EQ(o["hz"].number, 25.0);
  EXPECT_TRUE(o["on"].b);
  EXPECT_EQ(o["x"].kind, JsonValue::Kind::kNull);
  EXPECT_EQ(o["s"].text, "\xC3\xA9\n\xF0\x9F\x98\x80");
  EXPECT_TRUE(parseFlatObject("{}", &o, &e));
  EXPECT_TRUE(o.empty());
}

TEST(JsonReader, RefusesWhatIsNotAFlatObject) {
  FlatObject o;
  std::string e;
  for (const char* bad : {"", "[]", "{", "{\"a\":}", "{\"a\":1,}", "{\"a\":{}}", "{\"a\":[1]}", "{\"a\":1}x",
                          "{\"a\":01}", "{\"a\":1.}", "{\"a\":-}", "{\"a\":\"\x01\"}", "{\"a\":\"\\ud800\"}",
                          "{\"a\":1,\"a\":2}", "{a:1}", "{\"a\":tru}", "{\"a\":\"\\q\"}", "{\"a\":\"abc}"}) {
    EXPECT_FALSE(parseFlatObject(bad, &o, &e)) << bad;
    EXPECT_FALSE(e.empty()) << bad;
  }
  std::string many = "{";
  for (int i = 0; i < 17; ++i) many += (i ? ",\"k" : "\"k") + std::to_string(i) + "\":1";
  many += "}";
  EXPECT_FALSE(parseFlatObject(many, &o, &e));
}

TEST(JsonWriter, NumbersNearTheLargestDoubleStayFinite) {
  // "%.1g" of 1.79e308 is "2e+308", which a reader takes for infinity
  for (double v : {1.7976931348623157e308, -1.7976931348623157e308, 1.6e308}) {
    for (int digits : {1, 2, 6}) {
      JsonWriter w;
      w.general(v, digits);
      EXPECT_TRUE(std::isfinite(std::strtod(w.str().c_str(), nullptr))) << w.str();
    }
    JsonWriter f;
    f.fixed(v, 2);  // beyond the fixed buffer: the %.6g fallback
    EXPECT_TRUE(std::isfinite(std::strtod(f.str().c_str(), nullptr))) << f.str();
  }
  JsonWriter w;
  w.general(1.5, 1);
  EXPECT_EQ(w.str(), "2");  // ordinary rounding unchanged
}
