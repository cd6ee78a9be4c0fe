#include "bcm/core/strict_json.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

namespace bcm::strict_json {

void Fail(std::string field, std::string message) {
  throw Violation{std::move(field), std::move(message)};
}

std::size_t LineAt(const std::string& text, std::size_t byte) {
  const auto end = text.begin() + static_cast<std::ptrdiff_t>(std::min(byte, text.size()));
  return 1 + static_cast<std::size_t>(std::count(text.begin(), end, '\n'));
}

std::string Join(std::string_view prefix, std::string_view key) {
  std::string out(prefix);
  if (!out.empty()) out += '.';
  out += key;
  return out;
}

std::string Index(std::string_view array_field, std::size_t i) {
  std::string out(array_field);
  out += '[';
  out += std::to_string(i);
  out += ']';
  return out;
}

std::string Shown(const Json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

Json Parser::Parse(const std::string& text) {
  frames_.clear();
  try {
    return Json::parse(text, callback_);
  } catch (const Json::exception& e) {
    std::string message = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix.
    if (const auto close = message.find("] ");
        message.rfind("[json.", 0) == 0 && close != std::string::npos) {
      message.erase(0, close + 2);
    }
    const auto* parse_error = dynamic_cast<const Json::parse_error*>(&e);
    throw SyntaxError{Path(), std::move(message), parse_error ? parse_error->byte : 0, false};
  }
}

std::string Parser::Path() const {
  std::string path;
  for (const Frame& f : frames_) {
    if (f.array) {
      if (f.index >= 0) path += "[" + std::to_string(f.index) + "]";
    } else if (!f.key.empty()) {
      if (!path.empty()) path += '.';
      path += f.key;
    }
  }
  return path;
}

void Parser::StartElement() {
  if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
}

bool Parser::OnEvent(Json::parse_event_t event, Json& parsed) {
  switch (event) {
    case Json::parse_event_t::object_start:
      StartElement();
      frames_.push_back(Frame{});
      break;
    case Json::parse_event_t::array_start:
      StartElement();
      frames_.push_back(Frame{true, -1, {}, {}});
      break;
    case Json::parse_event_t::object_end:
    case Json::parse_event_t::array_end:
      if (!frames_.empty()) frames_.pop_back();
      break;
    case Json::parse_event_t::key: {
      Frame& f = frames_.back();
      f.key = parsed.get<std::string>();
      if (!f.keys.insert(f.key).second) {
        throw SyntaxError{Path(), "duplicate key '" + f.key + "'", 0, true};
      }
      break;
    }
    case Json::parse_event_t::value:
      StartElement();
      break;
  }
  return true;
}

void CheckKeys(const Json& object,
               const std::string& prefix,
               std::initializer_list<std::string_view> required,
               std::initializer_list<std::string_view> optional) {
  for (const auto& item : object.items()) {
    const std::string& key = item.key();
    const bool is_known = std::find(required.begin(), required.end(), key) != required.end() ||
                          std::find(optional.begin(), optional.end(), key) != optional.end();
    if (!is_known) {
      std::string list;
      for (std::string_view k : required) list += (list.empty() ? "" : ", ") + std::string(k);
      for (std::string_view k : optional) list += (list.empty() ? "" : ", ") + std::string(k);
      Fail(Join(prefix, key), "unknown key '" + key + "' (known: " + list + ")");
    }
  }
  for (std::string_view k : required) {
    if (object.find(k) == object.end()) Fail(Join(prefix, k), "missing");
  }
}

namespace {

[[noreturn]] void WrongType(const Json& value, const std::string& field, const char* expected) {
  Fail(field,
       std::string("expected ") + expected + ", got " + value.type_name() + " " + Shown(value));
}

}  // namespace

double Number(const Json& value, const std::string& field) {
  if (!value.is_number()) WrongType(value, field, "a number");
  const double v = value.get<double>();
  if (!std::isfinite(v)) Fail(field, "value " + Shown(value) + " is not finite");
  return v;
}

int Integer(const Json& value, const std::string& field) {
  if (!value.is_number_integer()) WrongType(value, field, "an integer");
  constexpr long long kMin = std::numeric_limits<int>::min();
  constexpr long long kMax = std::numeric_limits<int>::max();
  if (value.is_number_unsigned()
          ? value.get<std::uint64_t>() > static_cast<std::uint64_t>(kMax)
          : (value.get<long long>() < kMin || value.get<long long>() > kMax)) {
    Fail(field, "integer " + Shown(value) + " is out of range");
  }
  return static_cast<int>(value.get<long long>());
}

const std::string& String(const Json& value, const std::string& field) {
  if (!value.is_string()) WrongType(value, field, "a string");
  return value.get_ref<const std::string&>();
}

bool Bool(const Json& value, const std::string& field) {
  if (!value.is_boolean()) WrongType(value, field, "true or false");
  return value.get<bool>();
}

const Json& Array(const Json& value, const std::string& field) {
  if (!value.is_array()) WrongType(value, field, "an array");
  return value;
}

const Json& Object(const Json& value, const std::string& field) {
  if (!value.is_object()) WrongType(value, field, "an object");
  return value;
}

}  // namespace bcm::strict_json
