// A minimal JSON object builder for metrics lines and benchmark output (one object per line).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ssc {

class JsonObject {
 public:
  JsonObject& Add(std::string_view key, double v);
  JsonObject& Add(std::string_view key, float v) { return Add(key, static_cast<double>(v)); }
  JsonObject& Add(std::string_view key, int64_t v);
  JsonObject& Add(std::string_view key, int v) { return Add(key, static_cast<int64_t>(v)); }
  JsonObject& Add(std::string_view key, uint64_t v) { return Add(key, static_cast<int64_t>(v)); }
  JsonObject& Add(std::string_view key, bool v);
  JsonObject& Add(std::string_view key, std::string_view v);
  JsonObject& Add(std::string_view key, const char* v) { return Add(key, std::string_view(v)); }
  JsonObject& Add(std::string_view key, const JsonObject& nested);
  JsonObject& Add(std::string_view key, const std::vector<double>& v);
  // Inserts already-serialised JSON (an array of objects, say).
  JsonObject& AddRaw(std::string_view key, std::string_view json);
  std::string Str() const { return "{" + body_ + "}"; }
  bool empty() const { return body_.empty(); }

 private:
  void Key(std::string_view key);
  std::string body_;
};

std::string JsonEscape(std::string_view s);
std::string JsonNumber(double v);  // non-finite values become null

}  // namespace ssc
