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
//   goal_out_of_box  a goal (episode result, or any step of a trajectory) outside the env's goal
//                    box by more than kGoalBoxMargin of the box's width
//   achieved_goal_out_of_box, desired_goal_out_of_box   the same for those goals
//   conditioning_out_of_range   a conditioning value outside [0, 1] (it is a resized image)
//   bad_feasibility  a feasibility outside [0, 1]
//   bad_goal_source  a goal_source that names no GoalSource
//   bad_goal_id      a goal_gan episode result without a goal id (0), or another source's with one
//   bad_version      a parameter version < 0, or a policy / setter / solver version < -1
//                    (-1: no parameters yet)
//   bad_episode_length  an episode of 0 steps or more than the env's step limit
//   bad_value        another out-of-range scalar (a negative uptime)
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
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/base/json.h"
#include "common/dds/messages.h"
#include "common/trajectory/trajectory.h"

namespace ssc::dds {

// How far outside the env's goal box a received goal may lie, as a fraction of the box's width
// in each dimension. Goals the system produces lie inside it (setter flow and Goal GAN squash
// into the box, envs report achieved goals inside it); the margin only absorbs float rounding
// and an env whose reachable positions touch the box's edge. A goal far outside (1e30) would
// still be finite and train the judge on a point no setter can propose.
inline constexpr float kGoalBoxMargin = 0.05f;

// The env's goal box (env::GoalSpace low/high); empty: goals are not checked against a box.
struct GoalBox {
  std::vector<float> low, high;

  bool empty() const { return low.empty(); }
  // The first of `goals` (a multiple of low.size() values, one goal after another) outside the
  // box widened by kGoalBoxMargin, as an index into `goals`; -1 if all lie inside (or the box
  // is empty). Non-finite values count as outside.
  int64_t FirstOutside(std::span<const float> goals) const;
};

struct EpisodeShape {
  int height = 0, width = 0, channels = 0;  // of first_observation; 0: never sent
  int cond_size = 0;                        // conditioning length; 0: never sent
  int goal_dim = 0;                         // G
  GoalBox goal_box{};                       // of goal, achieved_goal and desired_goal
  int max_episode_length = 0;               // the env's step limit; 0: not checked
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

// Ordering state is kept for at most this many writers (actor, run) or learner runs per
// validator: a writer that sends valid samples under ever new run ids cannot grow a receiver's
// memory without bound. Past it the state of an arbitrary writer is forgotten (its next sample
// is accepted whatever its sequence); a real experiment has a few hundred writers at most.
inline constexpr size_t kMaxTrackedWriters = 4096;

// A validator returns the reject reason ("" = accepted). Check() updates the ordering state
// only for accepted samples. Accept() = Check() + count + log. A trajectory must have the
// shape the receiver was configured with (from the env spec and the config).
class TrajectoryValidator {
 public:
  // `goal_box` (size goal_dim, or empty: unchecked): where every step's goal must lie.
  TrajectoryValidator(TrajectoryShape shape, std::shared_ptr<RejectCounters> counters, GoalBox goal_box = {});
  std::string_view Check(const Trajectory& t, std::string* detail = nullptr);
  bool Accept(const Trajectory& t);
  const TrajectoryShape& shape() const { return shape_; }

 private:
  TrajectoryShape shape_;
  std::shared_ptr<RejectCounters> counters_;
  GoalBox goal_box_;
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
