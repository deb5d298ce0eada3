#include "common/base/json.h"

#include <cmath>
#include <cstdio>

namespace ssc {

std::string JsonEscape(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  // 10 significant digits: unix times keep sub-second resolution, losses stay readable.
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

void JsonObject::Key(std::string_view key) {
  if (!body_.empty()) body_ += ",";
  body_ += JsonEscape(key);
  body_ += ":";
}

JsonObject& JsonObject::Add(std::string_view key, double v) { Key(key); body_ += JsonNumber(v); return *this; }
JsonObject& JsonObject::Add(std::string_view key, int64_t v) { Key(key); body_ += std::to_string(v); return *this; }
JsonObject& JsonObject::Add(std::string_view key, bool v) { Key(key); body_ += v ? "true" : "false"; return *this; }
JsonObject& JsonObject::Add(std::string_view key, std::string_view v) { Key(key); body_ += JsonEscape(v); return *this; }
JsonObject& JsonObject::Add(std::string_view key, const JsonObject& nested) { Key(key); body_ += nested.Str(); return *this; }
JsonObject& JsonObject::AddRaw(std::string_view key, std::string_view json) { Key(key); body_ += json; return *this; }
JsonObject& JsonObject::Add(std::string_view key, const std::vector<double>& v) {
  Key(key);
  body_ += "[";
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) body_ += ",";
    body_ += JsonNumber(v[i]);
  }
  body_ += "]";
  return *this;
}

}  // namespace ssc
