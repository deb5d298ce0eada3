#include "deploy/tools/metrics_file.h"

#include <algorithm>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

namespace ssc::plot {
namespace {

using Json = nlohmann::json;

// Numbers and booleans (1/0) under their dotted key; objects recurse; strings, arrays and
// null carry no curve point and are skipped.
void Flatten(const Json& j, const std::string& key, Record* out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) Flatten(v, key.empty() ? k : key + "." + k, out);
  } else if (j.is_boolean()) {
    (*out)[key] = j.get<bool>() ? 1.0 : 0.0;
  } else if (j.is_number()) {
    (*out)[key] = j.get<double>();
  }
}

// nlohmann's "[json.exception.parse_error.101] parse error at line 1, column 7: ..." as
// "parse error at column 7: ..." (the caller adds file and line).
std::string ParseErrorText(std::string what) {
  if (what.rfind("[json.exception.", 0) == 0) {
    if (const size_t close = what.find("] "); close != std::string::npos) what.erase(0, close + 2);
  }
  if (const size_t at = what.find(" at line 1, column "); at != std::string::npos) what.replace(at, 19, " at column ");
  return what;
}

// The parse, and whether a failure ran into the end of the line (the line was cut short).
struct Parsed {
  Result<Record> record;
  bool truncated = false;
};

Parsed Parse(std::string_view line) {
  Json j;
  try {
    j = Json::parse(line);
  } catch (const Json::parse_error& e) {
    // e.byte is 1-based; the end of input reads as the character after the last one.
    return {InvalidArgument(ParseErrorText(e.what())), e.byte > line.size()};
  }
  if (!j.is_object()) {
    return {InvalidArgument("not a JSON object: '" + std::string(line.substr(0, 40)) + (line.size() > 40 ? "...'" : "'")),
            false};
  }
  Record r;
  Flatten(j, "", &r);
  return {std::move(r), false};
}

}  // namespace

Result<Record> ParseMetricsLine(std::string_view line) { return Parse(line).record; }

Result<std::vector<Record>> ReadMetricsFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot open metrics file '" + path + "'");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::vector<Record> records;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].find_first_not_of(" \t\r") == std::string::npos) continue;
    Parsed p = Parse(lines[i]);
    if (!p.record.ok()) {
      if (p.truncated && i + 1 == lines.size()) break;  // the writer was killed mid-line
      return p.record.status().WithContext(path + ":" + std::to_string(i + 1));
    }
    records.push_back(std::move(p.record).value());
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

std::string DefaultXKey(const std::vector<std::vector<Record>>& files, const std::vector<std::string>& names,
                        std::string* note) {
  std::string without;
  for (size_t i = 0; i < files.size(); ++i) {
    const bool has = std::any_of(files[i].begin(), files[i].end(), [](const Record& r) { return r.count("frames") > 0; });
    if (!has) without += (without.empty() ? "" : ", ") + (i < names.size() ? names[i] : std::to_string(i));
  }
  note->clear();
  if (without.empty()) return "frames";
  *note = "no 'frames' (env steps) in " + without + ": x is learner updates";
  return "updates";
}

namespace {

// y of a curve at x inside its span (x sorted increasing).
double InterpolateAt(const Curve& c, double x) {
  const auto it = std::lower_bound(c.x.begin(), c.x.end(), x);
  const size_t i = static_cast<size_t>(it - c.x.begin());
  if (i == 0) return c.y.front();
  if (i == c.x.size()) return c.y.back();
  if (c.x[i] == x) return c.y[i];
  const double w = (x - c.x[i - 1]) / (c.x[i] - c.x[i - 1]);
  return c.y[i - 1] + w * (c.y[i] - c.y[i - 1]);
}

}  // namespace

Spread AcrossRuns(const std::vector<Curve>& runs) {
  Spread out;
  if (runs.empty()) return out;
  double first = -std::numeric_limits<double>::infinity(), last = std::numeric_limits<double>::infinity();
  for (const Curve& c : runs) {
    if (c.x.empty()) return out;
    first = std::max(first, c.x.front());
    last = std::min(last, c.x.back());
  }
  if (first > last) return out;
  for (const Curve& c : runs) {
    for (double x : c.x) {
      if (x >= first && x <= last) out.x.push_back(x);
    }
  }
  std::sort(out.x.begin(), out.x.end());
  out.x.erase(std::unique(out.x.begin(), out.x.end()), out.x.end());
  for (double x : out.x) {
    double sum = 0.0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Curve& c : runs) {
      const double y = InterpolateAt(c, x);
      sum += y;
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    out.mean.push_back(sum / static_cast<double>(runs.size()));
    out.lo.push_back(lo);
    out.hi.push_back(hi);
  }
  return out;
}

}  // namespace ssc::plot
