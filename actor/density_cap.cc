#include "actor/density_cap.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/base/check.h"

namespace ssc::actor {

DensityCap::DensityCap(const Options& options)
    : options_(options), log_cap_(std::log(options.cap)), buckets_(static_cast<size_t>(options.buckets)) {
  SSC_CHECK_GT(options.cap, 0.0);
  SSC_CHECK_GE(options.buckets, 1);
  SSC_CHECK_MSG(options.decay > 0.0 && options.decay < 1.0, "DensityCap decay must be in (0, 1)");
  SSC_CHECK_GE(options.warmup, 1);
  SSC_CHECK_GE(options.max_tries, 1);
}

int DensityCap::BucketOf(float f) const {
  const int b = static_cast<int>(std::floor(static_cast<double>(f) * options_.buckets));
  return std::clamp(b, 0, options_.buckets - 1);
}

double DensityCap::entropy(float f) const {
  const Bucket& b = buckets_[static_cast<size_t>(BucketOf(f))];
  return b.seen == 0 ? std::numeric_limits<double>::quiet_NaN() : b.entropy;
}

void DensityCap::Sample(float f, Rng& rng, const Propose& propose, std::span<float> goal) {
  Bucket& b = buckets_[static_cast<size_t>(BucketOf(f))];
  ++counts_.goals;
  for (int tries = 1;; ++tries) {
    const double log_p = propose(goal);
    ++counts_.proposals;
    // The ceiling comes from the estimate before this proposal, so a proposal never votes on
    // its own acceptance.
    const bool clipping = b.seen >= options_.warmup;
    const double log_ceiling = log_cap_ - b.entropy;
    if (std::isfinite(log_p)) {
      ++b.seen;
      // A plain mean over the first proposals, then the moving average.
      const double w = b.seen <= options_.warmup ? 1.0 / static_cast<double>(b.seen) : 1.0 - options_.decay;
      b.entropy += w * (-log_p - b.entropy);
    }
    if (!clipping || !std::isfinite(log_p)) return;
    const double log_accept = std::min(0.0, log_ceiling - log_p);
    if (log_accept >= 0.0 || std::log(rng.Uniform()) < log_accept) return;
    if (tries >= options_.max_tries) {
      ++counts_.exhausted;
      return;
    }
  }
}

}  // namespace ssc::actor
