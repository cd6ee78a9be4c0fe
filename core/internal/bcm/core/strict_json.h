// Strict JSON reading shared by the library's JSON formats (the project log,
// the scenario files): a parse that refuses repeated keys (nlohmann would
// let the last one win) and names the field of a syntax error, and typed
// access whose every failure names the field, the value and the rule.
//
// Private to the library: this header is not installed and no public header
// includes it (nlohmann stays out of the public API). Modules that read
// JSON link the CMake target bcm_core_strict_json.
//
//   bcm::strict_json::Parser parser;
//   const nlohmann::json j = parser.Parse(text);     // throws SyntaxError
//   bcm::strict_json::CheckKeys(j, "", {"type", "t"}, {"note"});  // Violation
//   const double t = bcm::strict_json::Number(j["t"], "t");
#ifndef BCM_CORE_STRICT_JSON_H_
#define BCM_CORE_STRICT_JSON_H_

#include <cstddef>
#include <initializer_list>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include <nlohmann/json.hpp>

namespace bcm::strict_json {

using Json = nlohmann::json;

// A value that breaks a rule: the field (dotted path as in the file, e.g.
// "people[2].keypoints") and what is wrong. The readers turn it into a
// ParseError with their file and line.
struct Violation {
  std::string field;
  std::string message;
};

// A text that is not JSON, or an object with a repeated key: the field where
// the parser was, nlohmann's message without its "[json.exception...] "
// prefix (empty for a repeated key), and the byte offset of the error.
struct SyntaxError {
  std::string field;
  std::string message;
  std::size_t byte = 0;
  bool repeated_key = false;
};

[[noreturn]] void Fail(std::string field, std::string message);

// The 1-based line of `text` that holds the byte at offset `byte` (a
// SyntaxError's), the last line for an offset past the end.
std::size_t LineAt(const std::string& text, std::size_t byte);

// "a.b" (or "b" when the prefix is empty), "a[3]".
std::string Join(std::string_view prefix, std::string_view key);
std::string Index(std::string_view array_field, std::size_t i);

// The value as JSON text, cut to 40 characters ("...").
std::string Shown(const Json& value);

// Parses one JSON text, refusing repeated keys; throws SyntaxError.
class Parser {
 public:
  Parser() = default;
  Parser(const Parser&) = delete;  // the callback points at this object
  Parser& operator=(const Parser&) = delete;

  Json Parse(const std::string& text);

 private:
  struct Frame {
    bool array = false;
    long index = -1;                       // arrays: the element being parsed
    std::string key;                       // objects: the member being parsed
    std::unordered_set<std::string> keys;  // objects: the keys seen so far (a set: linear
                                           // in the object's size, not quadratic)
  };
  std::string Path() const;
  void StartElement();
  bool OnEvent(Json::parse_event_t event, Json& parsed);

  std::vector<Frame> frames_;
  Json::parser_callback_t callback_ = [this](int /*depth*/,
                                             Json::parse_event_t event,
                                             Json& parsed) { return OnEvent(event, parsed); };
};

// Fails on a key outside `required` and `optional` (naming it and listing
// the known ones) and on the first of `required` that is missing.
void CheckKeys(const Json& object,
               const std::string& prefix,
               std::initializer_list<std::string_view> required,
               std::initializer_list<std::string_view> optional = {});

// Typed values: each fails with "expected a number, got string \"x\"" (and
// the like) naming `field`; Number also refuses a non-finite value, Integer
// one outside the int range.
double Number(const Json& value, const std::string& field);
int Integer(const Json& value, const std::string& field);
const std::string& String(const Json& value, const std::string& field);
bool Bool(const Json& value, const std::string& field);
const Json& Array(const Json& value, const std::string& field);
const Json& Object(const Json& value, const std::string& field);

}  // namespace bcm::strict_json

#endif  // BCM_CORE_STRICT_JSON_H_
