#include "bcm/core/strict_json.h"

#include <string>

#include <gtest/gtest.h>

namespace bcm::strict_json {
namespace {

SyntaxError ParseFailure(const std::string& text) {
  Parser parser;
  try {
    parser.Parse(text);
  } catch (const SyntaxError& e) {
    return e;
  }
  ADD_FAILURE() << "parsed: " << text;
  return {};
}

Violation Failure(void (*read)(const Json&), const Json& value) {
  try {
    read(value);
  } catch (const Violation& v) {
    return v;
  }
  ADD_FAILURE() << "accepted: " << value.dump();
  return {};
}

TEST(StrictJson, ParsesValidTextAndCanBeReused) {
  Parser parser;
  EXPECT_EQ(parser.Parse(R"({"a":1,"b":[1,{"a":2}]})")["b"][1]["a"], 2);
  EXPECT_EQ(parser.Parse(R"({"a":1})")["a"], 1);  // the second parse starts afresh
}

TEST(StrictJson, RefusesRepeatedKeysNamingTheField) {
  const SyntaxError e = ParseFailure(R"({"people":[{"id":1},{"id":2,"id":3}]})");
  EXPECT_TRUE(e.repeated_key);
  EXPECT_EQ(e.field, "people[1].id");
  EXPECT_EQ(e.message, "duplicate key 'id'");
  // The same key in two objects is not a repetition.
  Parser parser;
  EXPECT_NO_THROW(parser.Parse(R"({"a":{"k":1},"b":{"k":2}})"));
  // In an object of many keys (kept in a set: a record with 250,000 keys
  // took 37 s with a linear search per key), the repetition is still found.
  std::string big = "{";
  for (int i = 0; i < 50000; ++i) big += "\"k" + std::to_string(i) + "\":0,";
  const SyntaxError far = ParseFailure(big + "\"k49999\":1}");
  EXPECT_TRUE(far.repeated_key);
  EXPECT_EQ(far.message, "duplicate key 'k49999'");
  EXPECT_EQ(parser.Parse(big + "\"last\":1}").size(), 50001u);
}

TEST(StrictJson, ASyntaxErrorNamesWhereTheParserWasAndTheByte) {
  const SyntaxError e = ParseFailure(R"({"t":1.0,"ranges_m":[1,2,)");
  EXPECT_FALSE(e.repeated_key);
  EXPECT_EQ(e.field, "ranges_m[1]");  // the last element the parser began
  EXPECT_EQ(e.message.rfind("[json.", 0), std::string::npos) << e.message;  // prefix dropped
  EXPECT_NE(e.message.find("syntax error"), std::string::npos) << e.message;
  EXPECT_EQ(e.byte, 26u);
}

TEST(StrictJson, LineAtCountsTheLinesBeforeTheByte) {
  const std::string text = "{\n\"a\": 1,\n\"b\": ?}";
  const SyntaxError e = ParseFailure(text);
  EXPECT_EQ(LineAt(text, e.byte), 3u);
  EXPECT_EQ(LineAt(text, 0), 1u);
  EXPECT_EQ(LineAt(text, 2), 2u);  // the byte after the first newline
  EXPECT_EQ(LineAt(text, 1000), 3u);
}

TEST(StrictJson, CheckKeysNamesTheUnknownAndTheMissingKey) {
  const Json j = Json::parse(R"({"type":"odom","x":1})");
  try {
    CheckKeys(j, "rec", {"type", "t"}, {"note"});
    FAIL();
  } catch (const Violation& v) {
    EXPECT_EQ(v.field, "rec.x");
    EXPECT_EQ(v.message, "unknown key 'x' (known: type, t, note)");
  }
  try {
    CheckKeys(Json::parse(R"({"type":"odom"})"), "", {"type", "t"});
    FAIL();
  } catch (const Violation& v) {
    EXPECT_EQ(v.field, "t");
    EXPECT_EQ(v.message, "missing");
  }
  try {
    CheckKeys(j, "", {}, {"type"});
    FAIL();
  } catch (const Violation& v) {
    EXPECT_EQ(v.message, "unknown key 'x' (known: type)");
  }
  EXPECT_NO_THROW(CheckKeys(Json::parse(R"({"t":1})"), "", {"t"}, {"note"}));
}

TEST(StrictJson, TypedValuesNameTheFieldTheValueAndTheRule) {
  EXPECT_EQ(Number(Json(2.5), "x"), 2.5);
  EXPECT_EQ(Integer(Json(-7), "n"), -7);
  EXPECT_EQ(String(Json("s"), "s"), "s");
  EXPECT_TRUE(Bool(Json(true), "b"));
  Violation v = Failure([](const Json& j) { Number(j, "a.x"); }, Json("1"));
  EXPECT_EQ(v.field, "a.x");
  EXPECT_EQ(v.message, "expected a number, got string \"1\"");
  v = Failure([](const Json& j) { Integer(j, "n"); }, Json(1.5));
  EXPECT_EQ(v.message, "expected an integer, got number 1.5");
  v = Failure([](const Json& j) { Integer(j, "n"); }, Json(4294967296LL));
  EXPECT_EQ(v.message, "integer 4294967296 is out of range");
  v = Failure([](const Json& j) { Integer(j, "n"); }, Json(18446744073709551615ULL));
  EXPECT_EQ(v.message, "integer 18446744073709551615 is out of range");
  v = Failure([](const Json& j) { Bool(j, "b"); }, Json(1));
  EXPECT_EQ(v.message, "expected true or false, got number 1");
  v = Failure([](const Json& j) { Array(j, "r"); }, Json::object());
  EXPECT_EQ(v.message, "expected an array, got object {}");
  v = Failure([](const Json& j) { Object(j, "o"); }, Json(std::string(50, 'a')));
  EXPECT_EQ(v.message, "expected an object, got string \"" + std::string(36, 'a') + "...");
}

TEST(StrictJson, PathsJoinAsTheFilesWriteThem) {
  EXPECT_EQ(Join("", "t"), "t");
  EXPECT_EQ(Join("laser", "num_beams"), "laser.num_beams");
  EXPECT_EQ(Index("people", 2), "people[2]");
}

}  // namespace
}  // namespace bcm::strict_json
