// plot_metrics: learning curves from metrics JSON lines, drawn with OpenCV (axes, ticks,
// labels, a legend in the corner that hides the least of the curves), one panel per --panel.
//
//   plot_metrics --out curve.png [--x frames] --panel "success.eval,success.oracle;loss.policy"
//                runs/exp/solver_learner.metrics.jsonl [more.jsonl=label ...]
// Panels are separated by ';', keys within a panel by ','. Without --x the x axis is env steps
// (`frames`) when every file has them, else learner updates (said on stderr).
// --spread: files given the same label are runs of one condition (one a seed), drawn as one line,
// their mean, over a shaded band from the lowest to the highest run (AcrossRuns: on the span every
// run covers, each run interpolated linearly); deploy/reproduce.sh draws its studies' figures so:
//   plot_metrics --out fig.png --spread --panel success a/eval.jsonl=oracle b/eval.jsonl=oracle ...
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "common/base/flags.h"
#include "deploy/tools/metrics_file.h"

namespace ssc::plot {
namespace {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> lo, hi;  // --spread: the band (empty: none)
};

struct Source {
  std::string label;
  std::vector<Record> records;
};

std::vector<std::string> SplitComma(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t end = std::min(s.find(',', start), s.size());
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks.
double NiceStep(double range, int target) {
  const double raw = range / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double nice = norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10;
  return nice * mag;
}

std::string TickLabel(double v, double step) {
  if (std::abs(v) < step * 1e-6) v = 0.0;
  char buf[32];
  if (std::abs(v) >= 1e5 || (std::abs(v) < 1e-3 && v != 0.0)) std::snprintf(buf, sizeof buf, "%.3g", v);
  else std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

const cv::Scalar kColours[] = {
    {180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148},
    {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23},
};

// The legend's box: of the plot's four corners (8 px in), the one that hides the least of the
// curves, sampled every 4 pixels along each segment; top-left on a tie.
template <class Px, class Py>
cv::Rect LegendBox(const cv::Rect& plot, cv::Size size, const std::vector<Series>& series, const Px& px, const Py& py) {
  const int left = plot.x + 8, right = plot.x + plot.width - 8 - size.width;
  const int top = plot.y + 8, bottom = plot.y + plot.height - 8 - size.height;
  const cv::Rect corners[] = {{left, top, size.width, size.height},
                              {right, top, size.width, size.height},
                              {left, bottom, size.width, size.height},
                              {right, bottom, size.width, size.height}};
  const auto hidden_by = [&](const cv::Rect& box) {
    long hidden = 0;
    const auto at = [&](double x, double y) {
      hidden += box.contains(cv::Point(static_cast<int>(px(x)), static_cast<int>(py(y)))) ? 1 : 0;
    };
    for (const Series& s : series) {
      if (s.x.size() == 1) at(s.x[0], s.y[0]);
      for (size_t i = 0; i + 1 < s.x.size(); ++i) {
        const double len = std::hypot(px(s.x[i + 1]) - px(s.x[i]), py(s.y[i + 1]) - py(s.y[i]));
        const int steps = 1 + static_cast<int>(len / 4.0);
        for (int k = 0; k <= steps; ++k) {
          const double u = static_cast<double>(k) / steps;
          at(s.x[i] + u * (s.x[i + 1] - s.x[i]), s.y[i] + u * (s.y[i + 1] - s.y[i]));
        }
      }
    }
    return hidden;
  };
  const cv::Rect* best = &corners[0];
  long best_hidden = hidden_by(corners[0]);
  for (const cv::Rect& c : corners) {
    if (const long h = hidden_by(c); h < best_hidden) best = &c, best_hidden = h;
  }
  return *best;
}

void DrawPanel(cv::Mat& img, cv::Rect area, const std::vector<Series>& series, const std::string& xlabel,
               const std::string& title) {
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Rect plot(area.x + 80, area.y + 30, area.width - 100, area.height - 80);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min({y0, s.y[i], s.lo.empty() ? s.y[i] : s.lo[i]});
      y1 = std::max({y1, s.y[i], s.hi.empty() ? s.y[i] : s.hi[i]});
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y0 -= 0.5, y1 += 0.5;
  const double ypad = 0.05 * (y1 - y0);
  y0 -= ypad;
  y1 += ypad;
  auto px = [&](double x) { return plot.x + (x - x0) / (x1 - x0) * plot.width; };
  auto py = [&](double y) { return plot.y + plot.height - (y - y0) / (y1 - y0) * plot.height; };

  {  // The title in the panel's width: a smaller font first, then its end elided.
    const int room = area.x + area.width - 10 - plot.x;
    int base = 0;
    const int full = cv::getTextSize(title, font, 0.55, 1, &base).width;
    const double scale = std::clamp(0.55 * room / std::max(1, full), 0.4, 0.55);
    std::string shown = title;
    while (shown.size() > 4 && cv::getTextSize(shown, font, scale, 1, &base).width > room)
      shown = shown.substr(0, shown.size() - 4) + "...";
    cv::putText(img, shown, {plot.x, area.y + 20}, font, scale, {0, 0, 0}, 1, cv::LINE_AA);
  }
  // Grid and ticks.
  const double xs = NiceStep(x1 - x0, 6), ys = NiceStep(y1 - y0, 5);
  for (double t = std::ceil(x0 / xs) * xs; t <= x1 + 1e-9 * xs; t += xs) {
    const int x = static_cast<int>(std::lround(px(t)));
    cv::line(img, {x, plot.y}, {x, plot.y + plot.height}, {230, 230, 230}, 1);
    cv::line(img, {x, plot.y + plot.height}, {x, plot.y + plot.height + 5}, {0, 0, 0}, 1);
    const std::string label = TickLabel(t, xs);
    int base = 0;
    const cv::Size sz = cv::getTextSize(label, font, 0.4, 1, &base);
    // Centred under its tick, but kept inside the panel (the last one at the right edge).
    const int left = std::min(x - sz.width / 2, area.x + area.width - 2 - sz.width);
    cv::putText(img, label, {left, plot.y + plot.height + 20}, font, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  for (double t = std::ceil(y0 / ys) * ys; t <= y1 + 1e-9 * ys; t += ys) {
    const int y = static_cast<int>(std::lround(py(t)));
    cv::line(img, {plot.x, y}, {plot.x + plot.width, y}, {230, 230, 230}, 1);
    cv::line(img, {plot.x - 5, y}, {plot.x, y}, {0, 0, 0}, 1);
    const std::string label = TickLabel(t, ys);
    int base = 0;
    const cv::Size sz = cv::getTextSize(label, font, 0.4, 1, &base);
    cv::putText(img, label, {plot.x - 8 - sz.width, y + sz.height / 2}, font, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::rectangle(img, plot, {0, 0, 0}, 1);
  {
    int base = 0;
    const cv::Size sz = cv::getTextSize(xlabel, font, 0.45, 1, &base);
    cv::putText(img, xlabel, {plot.x + plot.width / 2 - sz.width / 2, plot.y + plot.height + 40}, font, 0.45,
                {0, 0, 0}, 1, cv::LINE_AA);
  }
  // Curves, clipped to the plot rectangle; the bands first, each blended at 20% over what is below.
  cv::Mat roi = img(plot);
  const auto to_roi = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(px(x) - plot.x)), static_cast<int>(std::lround(py(y) - plot.y)));
  };
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    if (s.lo.empty() || s.x.size() < 2) continue;
    std::vector<cv::Point> band;
    for (size_t i = 0; i < s.x.size(); ++i) band.push_back(to_roi(s.x[i], s.hi[i]));
    for (size_t i = s.x.size(); i-- > 0;) band.push_back(to_roi(s.x[i], s.lo[i]));
    cv::Mat layer = roi.clone();
    cv::fillPoly(layer, std::vector<std::vector<cv::Point>>{band}, kColours[k % std::size(kColours)], cv::LINE_AA);
    cv::addWeighted(layer, 0.2, roi, 0.8, 0.0, roi);
  }
  for (size_t k = 0; k < series.size(); ++k) {
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < series[k].x.size(); ++i) {
      pts.emplace_back(static_cast<int>(std::lround(px(series[k].x[i]) - plot.x)),
                       static_cast<int>(std::lround(py(series[k].y[i]) - plot.y)));
    }
    const cv::Scalar colour = kColours[k % std::size(kColours)];
    if (pts.size() == 1) cv::circle(roi, pts[0], 3, colour, cv::FILLED, cv::LINE_AA);
    else cv::polylines(roi, pts, false, colour, 2, cv::LINE_AA);
  }
  // Legend inside the plot, in the corner that hides the least of the curves.
  int width = 0;
  for (const Series& s : series) {
    int base = 0;
    width = std::max(width, cv::getTextSize(s.label + (s.x.empty() ? " (no data)" : ""), font, 0.4, 1, &base).width);
  }
  if (!series.empty()) {
    const cv::Rect box = LegendBox(plot, {width + 40, 18 * static_cast<int>(series.size()) + 6}, series, px, py);
    cv::rectangle(img, box, {255, 255, 255}, cv::FILLED);
    cv::rectangle(img, box, {160, 160, 160}, 1);
    for (size_t k = 0; k < series.size(); ++k) {
      const int y = box.y + 14 + 18 * static_cast<int>(k);
      cv::line(img, {box.x + 6, y - 4}, {box.x + 26, y - 4}, kColours[k % std::size(kColours)], 2, cv::LINE_AA);
      cv::putText(img, series[k].label + (series[k].x.empty() ? " (no data)" : ""), {box.x + 32, y}, font, 0.4,
                  {0, 0, 0}, 1, cv::LINE_AA);
    }
  }
}

// Trailing moving average over `window` points.
void Smooth(std::vector<double>& y, int window) {
  if (window <= 1) return;
  std::vector<double> out(y.size());
  double sum = 0.0;
  for (size_t i = 0; i < y.size(); ++i) {
    sum += y[i];
    if (i >= static_cast<size_t>(window)) sum -= y[i - window];
    out[i] = sum / static_cast<double>(std::min<size_t>(i + 1, window));
  }
  y = std::move(out);
}

Status Run(int argc, char** argv) {
  Flags flags("plot_metrics", "learning curves (PNG) from metrics JSON lines");
  flags.Value("out", "", "output PNG path")
      .Value("x", "", "x-axis key (e.g. frames, updates, t); default: frames where every file has it, else updates")
      .Value("panel", "", "comma-separated y keys of one panel; repeat --panel via commas and ';'")
      .Value("title", "", "title prefix")
      .Value("smooth", "1", "moving-average window in points")
      .Value("width", "900", "image width in pixels")
      .Switch("all-runs", "plot every run appended to a metrics file, not only the newest")
      .Switch("spread", "files with the same label are runs of one condition: one line (their mean) over a band "
                        "from the lowest to the highest run")
      .AllowPositional();
  SSC_RETURN_IF_ERROR(flags.Parse(argc, argv));
  const std::string out = flags.Get("out");
  if (out.empty()) return InvalidArgument("--out is required");
  if (flags.positional().empty()) return InvalidArgument("no metrics file given");
  std::vector<std::vector<std::string>> panels;
  {
    std::string spec = flags.Get("panel");
    size_t start = 0;
    while (start <= spec.size()) {
      const size_t end = std::min(spec.find(';', start), spec.size());
      auto keys = SplitComma(spec.substr(start, end - start));
      if (!keys.empty()) panels.push_back(keys);
      start = end + 1;
    }
  }
  if (panels.empty()) return InvalidArgument("--panel needs at least one y key");
  SSC_ASSIGN_OR_RETURN(const int64_t smooth, ParseInt(flags.Get("smooth")));
  SSC_ASSIGN_OR_RETURN(const int64_t width, ParseInt(flags.Get("width")));
  if (smooth < 1) return InvalidArgument("--smooth must be >= 1");
  if (width < 300 || width > 4000) return InvalidArgument("--width must be in [300, 4000]");

  const bool all_runs = flags.Has("all-runs");
  std::vector<Source> sources;
  std::vector<std::string> paths;
  for (const std::string& arg : flags.positional()) {
    Source src;
    const size_t eq = arg.find('=');
    paths.push_back(eq == std::string::npos ? arg : arg.substr(0, eq));
    src.label = eq == std::string::npos ? "" : arg.substr(eq + 1);
    SSC_ASSIGN_OR_RETURN(src.records, ReadMetricsFile(paths.back()));
    sources.push_back(std::move(src));
  }
  std::string xkey = flags.Get("x");
  if (xkey.empty()) {
    std::vector<std::vector<Record>> files;
    for (const Source& src : sources) files.push_back(src.records);
    std::string note;
    xkey = DefaultXKey(files, paths, &note);
    if (!note.empty()) std::fprintf(stderr, "plot_metrics: %s\n", note.c_str());
  }
  if (!all_runs) {
    for (Source& src : sources) KeepNewestRun(src.records, xkey);
  }
  const bool spread = flags.Has("spread");
  // --spread: the labels in order of first appearance and the sources under each.
  std::vector<std::pair<std::string, std::vector<const Source*>>> groups;
  if (spread) {
    for (const Source& src : sources) {
      if (src.label.empty()) return InvalidArgument("--spread needs every file labelled (FILE=LABEL)");
      auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == src.label; });
      if (it == groups.end()) groups.push_back({src.label, {&src}});
      else it->second.push_back(&src);
    }
  }
  const auto points_of = [&](const Source& src, const std::string& key) {
    Curve c;
    for (const Record& r : src.records) {
      const auto xi = r.find(xkey), yi = r.find(key);
      if (xi == r.end() || yi == r.end() || !std::isfinite(xi->second) || !std::isfinite(yi->second)) continue;
      c.x.push_back(xi->second);
      c.y.push_back(yi->second);
    }
    return c;
  };
  const int panel_h = 320;
  cv::Mat img(panel_h * static_cast<int>(panels.size()), static_cast<int>(width), CV_8UC3, cv::Scalar(255, 255, 255));
  size_t points = 0;
  for (size_t p = 0; p < panels.size(); ++p) {
    std::vector<Series> series;
    if (spread) {
      for (const std::string& key : panels[p]) {
        for (const auto& [label, members] : groups) {
          std::vector<Curve> runs;
          for (const Source* src : members) {
            runs.push_back(points_of(*src, key));
            Smooth(runs.back().y, static_cast<int>(smooth));
          }
          const Spread sp = AcrossRuns(runs);
          series.push_back({panels[p].size() == 1 ? label : label + ": " + key, sp.x, sp.mean, sp.lo, sp.hi});
          points += sp.x.size();
        }
      }
    } else {
      for (const Source& src : sources) {
        for (const std::string& key : panels[p]) {
          Curve c = points_of(src, key);
          Smooth(c.y, static_cast<int>(smooth));
          points += c.x.size();
          series.push_back({src.label.empty() ? key : src.label + ": " + key, std::move(c.x), std::move(c.y), {}, {}});
        }
      }
    }
    std::string title = flags.Get("title");
    std::string keys;
    for (const auto& k : panels[p]) keys += (keys.empty() ? "" : ", ") + k;
    title = title.empty() ? keys : title + " - " + keys;
    DrawPanel(img, cv::Rect(0, panel_h * static_cast<int>(p), static_cast<int>(width), panel_h), series, xkey, title);
  }
  if (points == 0) return InvalidArgument("no record has both '" + xkey + "' and a panel key");
  if (!cv::imwrite(out, img)) return Unavailable("cannot write '" + out + "'");
  std::fprintf(stderr, "plot_metrics: wrote %s (%zu points)\n", out.c_str(), points);
  return Status::Ok();
}

}  // namespace
}  // namespace ssc::plot

int main(int argc, char** argv) {
  const ssc::Status s = ssc::plot::Run(argc, argv);
  return s.ok() ? 0 : ssc::ExitWithError("plot_metrics", s);
}
