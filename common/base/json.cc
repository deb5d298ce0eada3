#include "common/base/json.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include <nlohmann/json.hpp>

#include "common/base/check.h"

namespace ssc {
namespace {

using Json = nlohmann::ordered_json;

// The value JsonObject stores for a double: rounded to 10 significant digits, an integer when
// that is integral (so 2.0 prints as "2"), null when not finite.
Json NumberValue(double v) {
  if (!std::isfinite(v)) return nullptr;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  const double rounded = std::strtod(buf, nullptr);
  // 2^63 is exact in a double; integral values below it in magnitude fit an int64.
  constexpr double kInt64Bound = 9223372036854775808.0;
  if (rounded == std::trunc(rounded) && std::fabs(rounded) < kInt64Bound) {
    return static_cast<int64_t>(rounded);
  }
  return rounded;
}

std::string Dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

}  // namespace

std::string JsonEscape(std::string_view s) { return Dump(Json(std::string(s))); }
std::string JsonNumber(double v) { return Dump(NumberValue(v)); }

JsonObject::JsonObject() : json_(std::make_unique<Json>(Json::object())) {}
JsonObject::~JsonObject() = default;
JsonObject::JsonObject(const JsonObject& other) : json_(std::make_unique<Json>(*other.json_)) {}
JsonObject& JsonObject::operator=(const JsonObject& other) {
  if (this != &other) *json_ = *other.json_;
  return *this;
}
// A moved-from object stays a valid, empty object.
JsonObject::JsonObject(JsonObject&& other) noexcept : json_(std::make_unique<Json>(Json::object())) {
  json_->swap(*other.json_);
}
JsonObject& JsonObject::operator=(JsonObject&& other) noexcept {
  json_->swap(*other.json_);
  *other.json_ = Json::object();
  return *this;
}

JsonObject& JsonObject::Add(std::string_view key, double v) {
  (*json_)[std::string(key)] = NumberValue(v);
  return *this;
}
JsonObject& JsonObject::Add(std::string_view key, int64_t v) {
  (*json_)[std::string(key)] = v;
  return *this;
}
JsonObject& JsonObject::Add(std::string_view key, uint64_t v) {
  (*json_)[std::string(key)] = v;
  return *this;
}
JsonObject& JsonObject::Add(std::string_view key, bool v) {
  (*json_)[std::string(key)] = v;
  return *this;
}
JsonObject& JsonObject::Add(std::string_view key, std::string_view v) {
  (*json_)[std::string(key)] = std::string(v);
  return *this;
}
JsonObject& JsonObject::Add(std::string_view key, const JsonObject& nested) {
  (*json_)[std::string(key)] = *nested.json_;
  return *this;
}
JsonObject& JsonObject::Add(std::string_view key, const std::vector<double>& v) {
  Json array = Json::array();
  for (double x : v) array.push_back(NumberValue(x));
  (*json_)[std::string(key)] = std::move(array);
  return *this;
}
JsonObject& JsonObject::AddRaw(std::string_view key, std::string_view json) {
  Json parsed = Json::parse(json, /*cb=*/nullptr, /*allow_exceptions=*/false);
  SSC_CHECK_MSG(!parsed.is_discarded(), "AddRaw('" + std::string(key) + "'): not valid JSON: " + std::string(json));
  (*json_)[std::string(key)] = std::move(parsed);
  return *this;
}

std::string JsonObject::Str() const { return Dump(*json_); }
bool JsonObject::empty() const { return json_->empty(); }

}  // namespace ssc
