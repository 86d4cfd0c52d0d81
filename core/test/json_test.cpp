// skillab's JSON (nlohmann-json with json.hpp's reader and writer): numbers are written shortest
// round-trip, non-finite numbers as null, old files with NaN still load, key order is kept, and a
// syntax error names the file, line and column.
#include "skillab/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using skillab::dump_json;
using skillab::json;
using skillab::JsonError;
using skillab::parse_json;

// 0.3 is written as "0.3" (not 0.29999999999999999) and reads back as the same double, as does
// every double written.
TEST(Json, NumbersAreShortestRoundTrip) {
  const json j = {{"a", 0.3}, {"b", 0.1 + 0.2}, {"c", 1e300}, {"d", 42}, {"e", -2.5e-7}};
  const std::string text = dump_json(j, -1);
  EXPECT_EQ(text, R"({"a": 0.3, "b": 0.30000000000000004, "c": 1e+300, "d": 42, "e": -2.5e-07})");
  const json back = parse_json(text);
  for (const char* k : {"a", "b", "c", "e"})
    EXPECT_EQ(back[k].get<double>(), j[k].get<double>()) << k;
  EXPECT_TRUE(back["d"].is_number_integer());
}

// NaN and the infinities are written as null (JSON has neither), and null in a number field reads
// back as NaN through number_or_nan.
TEST(Json, NonFiniteIsWrittenAsNull) {
  const json j = {{"nan", std::nan("")},
                  {"inf", std::numeric_limits<double>::infinity()},
                  {"v", json::array({1.5, -std::numeric_limits<double>::infinity()})}};
  const std::string text = dump_json(j, -1);
  EXPECT_EQ(text, R"({"nan": null, "inf": null, "v": [1.5, null]})");
  const json back = parse_json(text);
  EXPECT_TRUE(std::isnan(skillab::number_or_nan(back["nan"])));
  EXPECT_TRUE(std::isnan(skillab::number_or_nan(back["v"][1])));
  EXPECT_EQ(skillab::number_or_nan(back["v"][0]), 1.5);
  // number_or gives the fallback for null, absent and non-numbers.
  EXPECT_EQ(skillab::number_or(back, "nan", -1), -1);
  EXPECT_EQ(skillab::number_or(back, "missing", -2), -2);
}

// Files from before (the sweep's old writer, Python's json module) wrote NaN and Infinity: they
// load, as null, and a NaN inside a string is left alone.
TEST(Json, OldNonFiniteWordsReadAsNull) {
  const json j = parse_json(R"({"a": NaN, "b": [Infinity, -Infinity], "s": "NaN \"Infinity\""})");
  EXPECT_TRUE(j["a"].is_null());
  EXPECT_TRUE(j["b"][0].is_null());
  EXPECT_TRUE(j["b"][1].is_null());
  EXPECT_EQ(j["s"], "NaN \"Infinity\"");
}

// Objects keep their keys in the order they were set and read; the indented form keeps arrays of
// numbers on one line.
TEST(Json, KeepsKeyOrderAndLayout) {
  json j = json::object();
  j["zeta"] = 1;
  j["alpha"] = json::array({1, 2, 3});
  j["mid"] = {{"y", "x"}};
  EXPECT_EQ(dump_json(j),
            "{\n  \"zeta\": 1,\n  \"alpha\": [1, 2, 3],\n  \"mid\": {\n    \"y\": "
            "\"x\"\n  }\n}\n");
  const json back = parse_json(dump_json(j));
  std::vector<std::string> keys;
  for (const auto& [k, v] : back.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"zeta", "alpha", "mid"}));
  EXPECT_EQ(back, j);
}

// Strings with quotes, backslashes, control characters and UTF-8 round-trip.
TEST(Json, StringsRoundTrip) {
  const std::string s = "a \"q\"\\\n\t\x01 \xc3\xa9\xe2\x82\xac";
  EXPECT_EQ(parse_json(dump_json(json(s))).get<std::string>(), s);
  EXPECT_EQ(parse_json(R"("\u00e9\ud83d\ude00")").get<std::string>(), "\xc3\xa9\xf0\x9f\x98\x80");
}

// A malformed document is refused with the source, the line and the column of the fault; a NaN
// replaced earlier on the line does not shift the column.
TEST(Json, ErrorsNameLineAndColumn) {
  auto message = [](const std::string& text) {
    try {
      (void)parse_json(text, "s.json");
    } catch (const JsonError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("{\n  \"a\": 1,\n  \"b\": tru\n}").rfind("s.json:3:10: ", 0), 0u)
      << message("{\n  \"a\": 1,\n  \"b\": tru\n}");
  EXPECT_EQ(message("[NaN, x]").rfind("s.json:1:7: ", 0), 0u) << message("[NaN, x]");
  EXPECT_EQ(message("{\"format\": ").rfind("s.json:1:12: ", 0), 0u) << message("{\"format\": ");
  for (const char* bad :
       {"", "[1,]", "{\"a\" 1}", "01", "1.", "\"abc", "[1] 2", "{\"a\":1,}", "\"\\x\"", "\"a\nb\""})
    EXPECT_THROW((void)parse_json(bad), JsonError) << bad;
}
