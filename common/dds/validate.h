// Validation of every received sample before it touches a learner: the
// schema version, every sequence length against the configured shapes, finite floats, value
// ranges, and ordering per writer. A bad sample is counted by reason, logged once per reason
// and dropped; nothing here aborts on bad input.
//
// Reject reasons (RejectCounters keys):
//   wrong_schema     schema field != kSchemaVersion
//   bad_shape        header dims (T, H, W, C, A, G, S) differ from the configured shape
//   bad_length       a sequence is shorter than the shape requires (or has a length it never has)
//   oversized        a sequence is longer than the shape allows
//   non_finite       NaN or Inf in a float field
//   bad_discount     a discount outside [0, 1]
//   bad_truncation   a step cut by the step limit whose discount is not 0 or whose next
//                    observation does not start an episode
//   bad_action       an action outside [0, A)
//   bad_value        another out-of-range scalar (feasibility, goal_source, ...)
//   old_sequence     sequence not strictly increasing for this (actor_id, run_id)
//   old_version      parameter version not increasing for this learner_run_id
//   layout_mismatch  parameter layout_hash differs from the expected one
//   missing_field    a null string
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "common/base/json.h"
#include "common/dds/messages.h"
#include "common/trajectory/trajectory.h"

namespace ssc::dds {

struct EpisodeShape {
  int height = 0, width = 0, channels = 0;  // of first_observation; 0: never sent
  int cond_size = 0;                        // conditioning length; 0: never sent
  int goal_dim = 0;                         // G
};

// Thread-safe counts of dropped samples by reason.
class RejectCounters {
 public:
  // Counts one drop; the first drop of each reason is logged (ssc::log::Warn) with `detail`.
  void Count(std::string_view topic, std::string_view reason, std::string_view detail);
  uint64_t Get(std::string_view reason) const;
  uint64_t Total() const;
  std::map<std::string, uint64_t> Snapshot() const;
  JsonObject ToJson() const;  // {"old_sequence": 3, ...}

 private:
  mutable std::mutex mu_;
  std::map<std::string, uint64_t, std::less<>> counts_;
};

// A validator returns the reject reason ("" = accepted). Check() updates the ordering state
// only for accepted samples. Accept() = Check() + count + log. A trajectory must have the
// shape the receiver was configured with (from the env spec and the config).
class TrajectoryValidator {
 public:
  TrajectoryValidator(TrajectoryShape shape, std::shared_ptr<RejectCounters> counters);
  std::string_view Check(const Trajectory& t, std::string* detail = nullptr);
  bool Accept(const Trajectory& t);
  const TrajectoryShape& shape() const { return shape_; }

 private:
  TrajectoryShape shape_;
  std::shared_ptr<RejectCounters> counters_;
  std::map<std::pair<uint32_t, uint64_t>, uint64_t> last_sequence_;  // (actor_id, run_id)
};

class EpisodeValidator {
 public:
  EpisodeValidator(EpisodeShape shape, std::shared_ptr<RejectCounters> counters);
  std::string_view Check(const EpisodeResult& e, std::string* detail = nullptr);
  bool Accept(const EpisodeResult& e);

 private:
  EpisodeShape shape_;
  std::shared_ptr<RejectCounters> counters_;
  std::map<std::pair<uint32_t, uint64_t>, uint64_t> last_sequence_;
};

class ParametersValidator {
 public:
  // expected_layout_hash 0: any layout accepted; expected_size 0: any blob size; expected_model
  // empty: any model name. The model name carries what the layout hash cannot see (the
  // setter's fixed constants, see models::SetterNetConfig::ParamsModel).
  ParametersValidator(uint64_t expected_layout_hash, size_t expected_size,
                      std::shared_ptr<RejectCounters> counters, std::string expected_model = {});
  std::string_view Check(const Parameters& p, std::string* detail = nullptr);
  bool Accept(const Parameters& p);

 private:
  uint64_t expected_hash_;
  size_t expected_size_;
  std::shared_ptr<RejectCounters> counters_;
  std::string expected_model_;
  std::map<uint64_t, int64_t> last_version_;  // learner_run_id -> version
};

class StatusValidator {
 public:
  explicit StatusValidator(std::shared_ptr<RejectCounters> counters);
  std::string_view Check(const StatusMessage& s, std::string* detail = nullptr);
  bool Accept(const StatusMessage& s);

 private:
  std::shared_ptr<RejectCounters> counters_;
};

}  // namespace ssc::dds
