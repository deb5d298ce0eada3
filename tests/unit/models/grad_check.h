// Gradient-check harness for the models: central differences (accumulated in double) of a
// float32 loss against the analytic gradient from Graph::Backward. ssc::nn is float-only,
// so the step and tolerances are chosen for float round-off. Kinks (relu, leaky relu, max
// pool) are handled explicitly: a coordinate whose left and right one-sided differences
// disagree straddles a kink and is skipped (and counted; too many skips fail the check).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "common/base/rng.h"
#include "common/nn/nn.h"

namespace ssc::models::testing {

struct GradCheckOptions {
  double eps = 2e-3;
  double rtol = 3e-2;      // per coordinate, relative to max(|numeric|, |analytic|)
  double atol = 2e-4;      // per coordinate, absolute (float round-off of the loss / eps)
  double global_rtol = 2e-2;  // ||numeric - analytic|| / ||analytic|| over the checked coordinates
  int max_coords = 40;
  double max_skip_fraction = 0.3;
  bool kinks = true;  // the function has kinks (relu, max pool): skip coordinates that straddle one
  uint64_t seed = 11;
};

// Checks d loss / d buffer[i] == analytic[i] on a sample of coordinates: `coords`, or if empty
// up to max_coords random ones. `loss` re-evaluates the loss with the current buffer.
inline void ExpectGradientsMatch(const std::string& what, std::span<float> buffer, std::span<const float> analytic,
                                 const std::function<double()>& loss, std::vector<int64_t> coords = {},
                                 const GradCheckOptions& opt = {}) {
  ASSERT_EQ(buffer.size(), analytic.size()) << what;
  if (coords.empty()) {
    Rng rng(opt.seed);
    const int64_t n = static_cast<int64_t>(buffer.size());
    if (n <= opt.max_coords) {
      for (int64_t i = 0; i < n; ++i) coords.push_back(i);
    } else {
      for (int k = 0; k < opt.max_coords; ++k) coords.push_back(static_cast<int64_t>(rng.UniformInt(static_cast<uint64_t>(n))));
    }
  }
  const double l0 = loss();
  ASSERT_TRUE(std::isfinite(l0)) << what << ": loss is not finite";
  int skipped = 0, checked = 0;
  double diff2 = 0, ref2 = 0;
  for (int64_t i : coords) {
    float& v = buffer[static_cast<size_t>(i)];
    const float saved = v;
    v = static_cast<float>(saved + opt.eps);
    const double lp = loss();
    v = static_cast<float>(saved - opt.eps);
    const double lm = loss();
    v = saved;
    // The float step actually taken.
    const double hp = static_cast<double>(static_cast<float>(saved + opt.eps)) - saved;
    const double hm = saved - static_cast<double>(static_cast<float>(saved - opt.eps));
    const double right = (lp - l0) / hp, left = (l0 - lm) / hm;
    const double numeric = (lp - lm) / (hp + hm);
    // One-sided slopes that disagree by more than half the tolerance: a kink between
    // saved - eps and saved + eps (or curvature too high to judge at this step).
    if (opt.kinks && std::abs(right - left) > 0.5 * (opt.atol + opt.rtol * std::max(std::abs(right), std::abs(left)))) {
      ++skipped;
      continue;
    }
    const double a = analytic[static_cast<size_t>(i)];
    ++checked;
    diff2 += (numeric - a) * (numeric - a);
    ref2 += a * a;
    EXPECT_LE(std::abs(numeric - a), opt.atol + opt.rtol * std::max(std::abs(numeric), std::abs(a)))
        << what << ": coordinate " << i << " numeric " << numeric << " analytic " << a;
  }
  EXPECT_GT(checked, 0) << what << ": every coordinate straddled a kink";
  EXPECT_LE(skipped, opt.max_skip_fraction * static_cast<double>(coords.size()))
      << what << ": " << skipped << " of " << coords.size() << " coordinates straddled a kink";
  if (ref2 > 1e-12) {
    EXPECT_LE(std::sqrt(diff2 / ref2), opt.global_rtol) << what << ": relative gradient error over " << checked
                                                       << " coordinates";
  }
}

// Coordinates covering every parameter entry of `store` (`per_entry` random ones each), so
// every weight tensor of a model is checked.
inline std::vector<int64_t> CoordsPerEntry(const nn::ParamStore& store, int per_entry, uint64_t seed) {
  Rng rng(seed);
  std::vector<int64_t> coords;
  for (const nn::ParamEntry& e : store.entries()) {
    const int64_t n = e.shape.size();
    for (int k = 0; k < std::min<int64_t>(per_entry, n); ++k)
      coords.push_back(e.offset + static_cast<int64_t>(rng.UniformInt(static_cast<uint64_t>(n))));
  }
  return coords;
}

inline std::vector<float> RandomVector(size_t n, Rng& rng, double lo = -1, double hi = 1) {
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(rng.Uniform(lo, hi));
  return v;
}

// sum(x * w) for a fixed random weight tensor: a scalar loss that reaches every output.
inline nn::Tensor WeightedSum(nn::Graph& g, nn::Tensor x, uint64_t seed) {
  Rng rng(seed);
  const std::vector<float> w = RandomVector(static_cast<size_t>(x.size()), rng);
  return nn::Sum(x * g.Constant(x.shape(), w));
}

}  // namespace ssc::models::testing
