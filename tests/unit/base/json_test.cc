#include "common/base/json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace ssc {
namespace {

TEST(JsonObject, KeepsInsertionOrderAndTypes) {
  JsonObject o;
  EXPECT_TRUE(o.empty());
  EXPECT_EQ(o.Str(), "{}");
  o.Add("z", 1).Add("a", true).Add("s", "x").Add("u", uint64_t{18446744073709551615u}).Add("i", int64_t{-3});
  EXPECT_FALSE(o.empty());
  EXPECT_EQ(o.Str(), R"({"z":1,"a":true,"s":"x","u":18446744073709551615,"i":-3})");
}

TEST(JsonObject, NumbersHaveTenSignificantDigitsAndNonFiniteIsNull) {
  JsonObject o;
  o.Add("two", 2.0).Add("half", 0.5f).Add("t", 1712345678.123456).Add("small", 1.25e-12).Add("big", 3e20)
      .Add("nan", std::nan("")).Add("inf", std::numeric_limits<double>::infinity());
  EXPECT_EQ(o.Str(), R"({"two":2,"half":0.5,"t":1712345678,"small":1.25e-12,"big":3e+20,"nan":null,"inf":null})");
  EXPECT_EQ(JsonNumber(0.1), "0.1");
  EXPECT_EQ(JsonNumber(-1.0), "-1");
  EXPECT_EQ(JsonNumber(1.0 / 3.0), "0.3333333333");
  EXPECT_EQ(JsonNumber(-std::numeric_limits<double>::infinity()), "null");
}

TEST(JsonObject, NestedArraysRawAndReplacedKeys) {
  JsonObject inner;
  inner.Add("k", 1.5);
  JsonObject o;
  o.Add("v", std::vector<double>{1.0, 0.25, std::nan("")}).Add("n", inner).AddRaw("raw", R"([{"a":1},[]])");
  o.Add("v", 7);  // replaces, keeps its place
  EXPECT_EQ(o.Str(), R"({"v":7,"n":{"k":1.5},"raw":[{"a":1},[]]})");
  JsonObject copy = o;
  JsonObject moved = std::move(o);
  EXPECT_EQ(copy.Str(), moved.Str());
}

TEST(JsonEscape, QuotesAndEscapes) {
  EXPECT_EQ(JsonEscape("a\"b\\c\n\t\x01"), R"("a\"b\\c\n\t\u0001")");
  EXPECT_EQ(JsonEscape("caf\xc3\xa9"), "\"caf\xc3\xa9\"");  // UTF-8 passes through
  EXPECT_EQ(JsonEscape("bad\xff"), "\"bad\xef\xbf\xbd\"");   // invalid UTF-8 becomes U+FFFD
}

}  // namespace
}  // namespace ssc
