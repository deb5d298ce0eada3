// A JSON object builder for metrics lines, counters and benchmark output (one object per line),
// over nlohmann::json. Keys keep their insertion order; numbers are written with at most 10
// significant digits (unix times keep sub-second resolution, losses stay readable) and
// integral values without a fraction ("2", not "2.0"); non-finite numbers become null.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace ssc {

class JsonObject {
 public:
  JsonObject();
  ~JsonObject();
  JsonObject(const JsonObject& other);
  JsonObject& operator=(const JsonObject& other);
  JsonObject(JsonObject&& other) noexcept;
  JsonObject& operator=(JsonObject&& other) noexcept;

  // Adding a key that is already present replaces its value (the key keeps its place).
  JsonObject& Add(std::string_view key, double v);
  JsonObject& Add(std::string_view key, float v) { return Add(key, static_cast<double>(v)); }
  JsonObject& Add(std::string_view key, int64_t v);
  JsonObject& Add(std::string_view key, int v) { return Add(key, static_cast<int64_t>(v)); }
  JsonObject& Add(std::string_view key, uint64_t v);
  JsonObject& Add(std::string_view key, bool v);
  JsonObject& Add(std::string_view key, std::string_view v);
  JsonObject& Add(std::string_view key, const char* v) { return Add(key, std::string_view(v)); }
  JsonObject& Add(std::string_view key, const JsonObject& nested);
  JsonObject& Add(std::string_view key, const std::vector<double>& v);
  // Inserts already-serialised JSON (an array of objects, say). Text that is not valid JSON
  // is a programmer error (aborts, naming the key).
  JsonObject& AddRaw(std::string_view key, std::string_view json);
  // Compact serialisation; invalid UTF-8 in strings is replaced by U+FFFD.
  std::string Str() const;
  bool empty() const;

 private:
  std::unique_ptr<nlohmann::ordered_json> json_;
};

// A JSON string literal (quotes included) of s.
std::string JsonEscape(std::string_view s);
// A JSON number as JsonObject writes it; non-finite values become null.
std::string JsonNumber(double v);

}  // namespace ssc
