// The sweep's JSON reader and writer: standard documents parse to the right
// values, malformed ones fail with a line and column, and what the writer
// writes reads back equal.
#include <gtest/gtest.h>

#include <cmath>

#include "skillab/sweep/json.hpp"

using skillab::sweep::Json;
using skillab::sweep::JsonError;

// Nested objects and arrays keep their values and their key order.
TEST(Json, ParsesNestedDocument) {
  const Json j = Json::parse(R"({"b": 1, "a": [true, false, null, -2.5e3, 0], "c": {"d": "x"}})");
  ASSERT_TRUE(j.is_object());
  ASSERT_EQ(j.members().size(), 3u);
  EXPECT_EQ(j.members()[0].first, "b");
  EXPECT_EQ(j.members()[1].first, "a");
  EXPECT_DOUBLE_EQ(j.find("b")->as_number(), 1.0);
  const auto& a = j.find("a")->items();
  ASSERT_EQ(a.size(), 5u);
  EXPECT_TRUE(a[0].as_bool());
  EXPECT_FALSE(a[1].as_bool());
  EXPECT_TRUE(a[2].is_null());
  EXPECT_DOUBLE_EQ(a[3].as_number(), -2500.0);
  EXPECT_EQ(j.find("c")->get_string("d"), "x");
  EXPECT_EQ(j.find("zz"), nullptr);
}

// String escapes, including \u escapes and surrogate pairs, decode to UTF-8.
TEST(Json, DecodesEscapes) {
  const Json j = Json::parse(R"("a\"b\\c\/d\n\t\u00e9\u20ac\ud83d\ude00")");
  EXPECT_EQ(j.as_string(), "a\"b\\c/d\n\t\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80");
}

// Python's json module writes NaN and Infinity; they are read as numbers.
TEST(Json, AcceptsPythonNonFiniteNumbers) {
  const Json j = Json::parse("[NaN, Infinity, -Infinity]");
  EXPECT_TRUE(std::isnan(j.items()[0].as_number()));
  EXPECT_EQ(j.items()[1].as_number(), INFINITY);
  EXPECT_EQ(j.items()[2].as_number(), -INFINITY);
}

// Malformed documents are rejected with the line and column of the fault.
TEST(Json, RejectsMalformedWithLocation) {
  try {
    Json::parse("{\n  \"a\": 1,\n  \"b\": tru\n}", "s.json");
    FAIL() << "accepted bad JSON";
  } catch (const JsonError& e) {
    EXPECT_NE(std::string(e.what()).find("s.json:3:8"), std::string::npos) << e.what();
  }
  for (const char* bad :
       {"", "[1,]", "{\"a\" 1}", "01", "1.", "\"abc", "[1] 2", "{\"a\":1,}", "\"\\x\"", "\"a\nb\""})
    EXPECT_THROW(Json::parse(bad), JsonError) << bad;
}

// What dump() writes parses back to the same document, with and without
// indentation.
TEST(Json, DumpRoundTrips) {
  Json j = Json::object();
  j.set("name", Json("a \"q\"\n"));
  j.set("n", Json(0.1));
  j.set("big", Json(1e300));
  j.set("i", Json(42));
  Json arr = Json::array();
  arr.push_back(Json(true));
  arr.push_back(Json());
  Json inner = Json::object();
  inner.set("k", Json("v"));
  arr.push_back(inner);
  j.set("arr", arr);
  for (const int indent : {-1, 2}) {
    const Json back = Json::parse(j.dump(indent));
    EXPECT_EQ(back.dump(), j.dump());
    EXPECT_EQ(back.get_string("name"), "a \"q\"\n");
    EXPECT_EQ(back.get_number("n", 0), 0.1);
    EXPECT_EQ(back.get_number("big", 0), 1e300);
  }
  EXPECT_NE(j.dump().find("\"i\": 42"), std::string::npos);
}
