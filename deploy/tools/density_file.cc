#include "deploy/tools/density_file.h"

#include <nlohmann/json.hpp>

#include <fstream>

namespace ssc::plot {

Result<std::vector<DensitySnapshot>> ReadDensityFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot read '" + path + "'");
  std::vector<DensitySnapshot> out;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) {
      if (in.peek() == EOF) break;  // the last line, still being written
      return InvalidArgument(path + ":" + std::to_string(lineno) + ": not a JSON object");
    }
    try {
      DensitySnapshot s;
      s.step = j.at("step").get<int64_t>();
      s.received = j.value("received", int64_t{0});
      s.n = j.at("n").get<int>();
      s.low = j.at("low").get<std::vector<double>>();
      s.high = j.at("high").get<std::vector<double>>();
      for (const auto& [f, values] : j.at("density").items()) {
        s.fs.push_back(f);
        s.density.push_back(values.get<std::vector<double>>());
        if (s.density.back().size() != static_cast<size_t>(s.n) * static_cast<size_t>(s.n)) {
          return InvalidArgument(path + ":" + std::to_string(lineno) + ": density '" + f + "' is not n x n");
        }
      }
      if (s.low.size() != 2 || s.high.size() != 2) {
        return InvalidArgument(path + ":" + std::to_string(lineno) + ": goal box is not 2-D");
      }
      out.push_back(std::move(s));
    } catch (const nlohmann::json::exception& e) {
      return InvalidArgument(path + ":" + std::to_string(lineno) + ": " + e.what());
    }
  }
  if (out.empty()) return InvalidArgument("'" + path + "' holds no density snapshot");
  return out;
}

size_t KeepNewestDensityRun(std::vector<DensitySnapshot>& snaps) {
  size_t start = 0;
  for (size_t i = 1; i < snaps.size(); ++i)
    if (snaps[i].step <= snaps[i - 1].step) start = i;
  snaps.erase(snaps.begin(), snaps.begin() + static_cast<std::ptrdiff_t>(start));
  return start;
}

}  // namespace ssc::plot
