#include "deploy/plot/metrics_file.h"

#include <cctype>
#include <charconv>
#include <fstream>

namespace ssc::plot {
namespace {

class Parser {
 public:
  explicit Parser(std::string_view s) : s_(s) {}

  Status ParseTop(Record* out) {
    SkipSpace();
    SSC_RETURN_IF_ERROR(Object("", out));
    SkipSpace();
    if (pos_ != s_.size()) return Error("trailing characters");
    return Status::Ok();
  }

 private:
  Status Error(const std::string& what) const {
    return InvalidArgument(what + " at column " + std::to_string(pos_ + 1));
  }
  void SkipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool Consume(char c) {
    SkipSpace();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  Status String(std::string* out) {
    if (!Consume('"')) return Error("expected '\"'");
    out->clear();
    while (pos_ < s_.size() && s_[pos_] != '"') {
      if (s_[pos_] == '\\') {
        ++pos_;
        if (pos_ >= s_.size()) break;
        if (s_[pos_] == 'u') pos_ += 4;  // keys and labels are ASCII; skip escaped code points
        else out->push_back(s_[pos_]);
        ++pos_;
      } else {
        out->push_back(s_[pos_++]);
      }
    }
    if (pos_ >= s_.size()) return Error("unterminated string");
    ++pos_;
    return Status::Ok();
  }
  Status Value(const std::string& key, Record* out) {
    SkipSpace();
    if (pos_ >= s_.size()) return Error("expected a value");
    const char c = s_[pos_];
    if (c == '{') return Object(key, out);
    if (c == '[') return Array();
    if (c == '"') {
      std::string ignored;
      return String(&ignored);
    }
    for (std::string_view word : {"true", "false", "null"}) {
      if (s_.substr(pos_, word.size()) == word) {
        pos_ += word.size();
        if (word == "true") (*out)[key] = 1.0;
        if (word == "false") (*out)[key] = 0.0;
        return Status::Ok();
      }
    }
    double v = 0.0;
    const auto [end, ec] = std::from_chars(s_.data() + pos_, s_.data() + s_.size(), v);
    if (ec != std::errc()) return Error("expected a number");
    pos_ = static_cast<size_t>(end - s_.data());
    (*out)[key] = v;
    return Status::Ok();
  }
  Status Array() {
    Consume('[');
    if (Consume(']')) return Status::Ok();
    Record ignored;
    do {
      SSC_RETURN_IF_ERROR(Value("", &ignored));
    } while (Consume(','));
    if (!Consume(']')) return Error("expected ']'");
    return Status::Ok();
  }
  Status Object(const std::string& prefix, Record* out) {
    if (!Consume('{')) return Error("expected '{'");
    if (Consume('}')) return Status::Ok();
    do {
      std::string key;
      SkipSpace();
      SSC_RETURN_IF_ERROR(String(&key));
      if (!Consume(':')) return Error("expected ':'");
      SSC_RETURN_IF_ERROR(Value(prefix.empty() ? key : prefix + "." + key, out));
    } while (Consume(','));
    if (!Consume('}')) return Error("expected '}'");
    return Status::Ok();
  }

  std::string_view s_;
  size_t pos_ = 0;
};

}  // namespace

Result<Record> ParseMetricsLine(std::string_view line) {
  Record r;
  SSC_RETURN_IF_ERROR(Parser(line).ParseTop(&r));
  return r;
}

Result<std::vector<Record>> ReadMetricsFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot open metrics file '" + path + "'");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::vector<Record> records;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].find_first_not_of(" \t\r") == std::string::npos) continue;
    Result<Record> r = ParseMetricsLine(lines[i]);
    if (!r.ok()) {
      if (i + 1 == lines.size()) break;  // truncated by a kill mid-write
      return r.status().WithContext(path + ":" + std::to_string(i + 1));
    }
    records.push_back(std::move(r).value());
  }
  return records;
}

void KeepNewestRun(std::vector<Record>& records, const std::string& xkey) {
  size_t start = 0;
  double prev = 0.0;
  bool have_prev = false;
  for (size_t i = 0; i < records.size(); ++i) {
    auto it = records[i].find(xkey);
    if (it == records[i].end()) continue;
    if (have_prev && it->second < prev) start = i;
    prev = it->second;
    have_prev = true;
  }
  records.erase(records.begin(), records.begin() + static_cast<std::ptrdiff_t>(start));
}

}  // namespace ssc::plot
