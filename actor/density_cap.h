// Peak clipping of a learned goal density. A small smooth flow rounds off a room's convex
// corners: on 2D location finding the calibrated setter (3 couplings, 32 hidden units) gave the
// ends of the L's arms 0.2-0.8 of the uniform law's share of goals and the cells where the arms
// meet 1.2-1.7, and the solver learned the arms' ends last. DensityCap draws instead from
//   q(g | f) proportional to min(p(g | f), cap * exp(-H(f))),
// by rejection from p: a proposal g ~ p(. | f) is kept with probability
// min(1, cap * exp(-H(f)) / p(g | f)). exp(-H) is the density of a uniform law with p's
// entropy, so a flat setter is left as it is for cap >= 1 and only its peaks are cut, without
// knowing where the room is; its low-density tails are not raised. H(f) is estimated online per
// f bucket from the proposals' -log p (they are draws from p), as an exponential moving average.
// For a setter conditioned on the episode, the buckets pool every episode's law, and episodes
// whose law is peaked make more proposals, so H is then a rough, low estimate.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "common/base/rng.h"

namespace ssc::actor {

class DensityCap {
 public:
  struct Options {
    double cap = 1.0;       // > 0: the density ceiling in units of exp(-H(f))
    int buckets = 10;       // f buckets of width 1 / buckets, each with its own H estimate
    double decay = 0.98;    // moving-average decay per proposal in a bucket
    int warmup = 20;        // proposals in a bucket before it clips (all are kept before)
    int max_tries = 32;     // proposals per goal; the last is kept when all are refused
  };
  // Writes a proposal g ~ p(. | f) into its argument and returns log p(g | f).
  using Propose = std::function<float(std::span<float>)>;

  explicit DensityCap(const Options& options);

  // A goal from q(. | f) into `goal`; `rng` gives the acceptance draws (`propose` may draw
  // from it as well).
  void Sample(float f, Rng& rng, const Propose& propose, std::span<float> goal);

  // The estimate (nats) of the bucket holding f, NaN before its first proposal.
  double entropy(float f) const;

  struct Counts {
    int64_t goals = 0, proposals = 0, exhausted = 0;  // exhausted: goals kept after max_tries refusals
  };
  const Counts& counts() const { return counts_; }
  void ResetCounts() { counts_ = {}; }

 private:
  struct Bucket {
    double entropy = 0.0;
    int64_t seen = 0;
  };
  int BucketOf(float f) const;

  Options options_;
  double log_cap_ = 0.0;
  std::vector<Bucket> buckets_;
  Counts counts_;
};

}  // namespace ssc::actor
