#include "tests/bench/fuzz/cdr_fuzz_entry.h"

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "common/base/check.h"
#include "common/dds/cdr_view.h"
#include "common/dds/trajectory_sample.h"
#include "deploy/tools/synthetic.h"

namespace ssc::dds::fuzz {
namespace {

// Everything a consumer reads: under ASan a view that reaches past the input is a finding.
template <class T>
double Touch(std::span<const T> values) {
  double sum = 0;
  for (const T& v : values) sum += static_cast<double>(v);
  return sum;
}

bool AllFinite(std::span<const float> v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

void CheckInBox(std::span<const float> goals, const GoalBox& box) {
  SSC_CHECK_EQ(goals.size() % box.low.size(), 0u);
  SSC_CHECK_EQ(box.FirstOutside(goals), -1);
}

Verdict RunTrajectory(const uint8_t* p, size_t n) {
  Trajectory t;
  if (!ParseTrajectoryCdr(p, n, &t).ok()) return Verdict::kMalformed;
  const TrajectoryView v = ViewOf(t);
  volatile double sink = Touch(v.observations) + Touch(v.rewards) + Touch(v.goals) + Touch(v.initial_state);
  (void)sink;
  TrajectoryValidator validator(FuzzTrajectoryShape(), std::make_shared<RejectCounters>(), FuzzGoalBox());
  if (!validator.Check(t).empty()) return Verdict::kRejected;
  // Accepted: the shapes a learner copies by, finite values, ranges.
  const TrajectoryShape s = FuzzTrajectoryShape();
  SSC_CHECK(v.shape == s);
  SSC_CHECK(LengthMismatch(v).empty());
  SSC_CHECK(AllFinite(v.rewards) && AllFinite(v.discounts) && AllFinite(v.behaviour_logits) &&
            AllFinite(v.goals) && AllFinite(v.initial_state));
  for (int32_t a : v.actions) SSC_CHECK(a >= 0 && a < s.num_actions);
  for (float d : v.discounts) SSC_CHECK(d >= 0.f && d <= 1.f);
  CheckInBox(v.goals, FuzzGoalBox());
  // The same sample again is a replay.
  SSC_CHECK_EQ(validator.Check(t), "old_sequence");
  return Verdict::kAccepted;
}

Verdict RunEpisodeResult(const uint8_t* p, size_t n) {
  EpisodeResult e;
  if (!ParseEpisodeResultCdr(p, n, &e).ok()) return Verdict::kMalformed;
  volatile double sink = Touch(AsSpan(e.first_observation)) + Touch(AsSpan(e.conditioning)) + Touch(AsSpan(e.goal)) +
                         Touch(AsSpan(e.achieved_goal)) + Touch(AsSpan(e.desired_goal));
  (void)sink;
  const EpisodeShape s = FuzzEpisodeShape();
  EpisodeValidator validator(s, std::make_shared<RejectCounters>());
  if (!validator.Check(e).empty()) return Verdict::kRejected;
  SSC_CHECK(IsKnownGoalSource(static_cast<int>(e.goal_source)));
  SSC_CHECK_EQ(e.goal._length, uint32_t(s.goal_dim));
  SSC_CHECK(e.first_observation._length == 0 ||
            e.first_observation._length == uint32_t(s.height * s.width * s.channels));
  SSC_CHECK(e.conditioning._length == 0 || e.conditioning._length == uint32_t(s.cond_size));
  SSC_CHECK(e.achieved_goal._length == 0 || e.achieved_goal._length == uint32_t(s.goal_dim));
  SSC_CHECK(e.desired_goal._length == 0 || e.desired_goal._length == uint32_t(s.goal_dim));
  SSC_CHECK(std::isfinite(e.reward) && e.feasibility >= 0.f && e.feasibility <= 1.f);
  SSC_CHECK(AllFinite(AsSpan(e.conditioning)));
  for (const auto& g : {AsSpan(e.goal), AsSpan(e.achieved_goal), AsSpan(e.desired_goal)}) CheckInBox(g, s.goal_box);
  SSC_CHECK(e.setter_version >= -1 && e.solver_version >= -1);
  SSC_CHECK(e.episode_length >= 1 && e.episode_length <= uint32_t(s.max_episode_length));
  SSC_CHECK_EQ(validator.Check(e), "old_sequence");
  return Verdict::kAccepted;
}

Verdict RunParameters(const uint8_t* p, size_t n) {
  Parameters m;
  if (!ParseParametersCdr(p, n, &m).ok()) return Verdict::kMalformed;
  SSC_CHECK(m.model != nullptr);
  const size_t len = std::strlen(m.model);  // must stop inside the input
  SSC_CHECK(reinterpret_cast<const uint8_t*>(m.model) + len < p + n);
  volatile double sink = Touch(AsSpan(m.blob));
  (void)sink;
  ParametersValidator validator(kFuzzLayoutHash, kFuzzBlobSize, std::make_shared<RejectCounters>(), kFuzzModel);
  if (!validator.Check(m).empty()) return Verdict::kRejected;
  SSC_CHECK_EQ(std::string(m.model), kFuzzModel);
  SSC_CHECK_EQ(m.blob._length, kFuzzBlobSize);
  SSC_CHECK(AllFinite(AsSpan(m.blob)));
  SSC_CHECK(m.version >= 0);
  SSC_CHECK_EQ(validator.Check(m), "old_version");
  return Verdict::kAccepted;
}

}  // namespace

TrajectoryShape FuzzTrajectoryShape() {
  return {.unroll_length = 4, .height = 3, .width = 2, .channels = 3, .num_actions = 5, .goal_dim = 2,
          .state_size = 4};
}

// SyntheticTrajectory's goals lie in [0, 1], SyntheticEpisode's in [-1, 1].
GoalBox FuzzGoalBox() { return {{-1.f, -1.f}, {1.f, 1.f}}; }

EpisodeShape FuzzEpisodeShape() {
  return {.height = 2, .width = 2, .channels = 3, .cond_size = 48, .goal_dim = 2, .goal_box = FuzzGoalBox(),
          .max_episode_length = 64};
}

Verdict RunCdrInputVerdict(const uint8_t* data, size_t size) {
  if (size < 1) return Verdict::kMalformed;
  // A copy of exactly the sample's size on the heap: ASan sees any read past its end. The
  // parser needs the alignment a received serdata has (operator new gives 16).
  const size_t n = size - 1;
  std::unique_ptr<uint8_t[]> bytes(new uint8_t[n > 0 ? n : 1]);
  if (n > 0) std::memcpy(bytes.get(), data + 1, n);
  switch (static_cast<InputType>(data[0] % 3)) {
    case InputType::kTrajectory: return RunTrajectory(bytes.get(), n);
    case InputType::kEpisodeResult: return RunEpisodeResult(bytes.get(), n);
    case InputType::kParameters: return RunParameters(bytes.get(), n);
  }
  return Verdict::kMalformed;
}

int RunCdrInput(const uint8_t* data, size_t size) {
  (void)RunCdrInputVerdict(data, size);
  return 0;
}

std::vector<std::vector<uint8_t>> SeedInputs(int domain_id) {
  std::vector<std::vector<uint8_t>> out;
  const auto add = [&](InputType type, std::vector<uint8_t> bytes) {
    if (bytes.empty()) return false;
    bytes.insert(bytes.begin(), static_cast<uint8_t>(type));
    out.push_back(std::move(bytes));
    return true;
  };
  SyntheticTrajectory traj(FuzzTrajectoryShape(), /*actor_id=*/3);
  SyntheticEpisode episode(FuzzEpisodeShape(), /*actor_id=*/3);
  SyntheticParameters params(kFuzzBlobSize);
  params.model = kFuzzModel;
  for (bool xcdr2 : {false, true}) {
    // Sequences 0..2: a truncated step, achieved goal or not, desired goal or not.
    for (uint64_t seq = 0; seq < 3; ++seq) {
      if (!add(InputType::kTrajectory, GeneratedTypeBytes(traj.Make(1, seq), domain_id, xcdr2))) return {};
      if (!add(InputType::kEpisodeResult, GeneratedTypeBytes(episode.Make(1, seq), domain_id, xcdr2))) return {};
    }
    if (!add(InputType::kParameters, GeneratedTypeBytes(params.Make(1, 1, kFuzzLayoutHash), domain_id, xcdr2))) return {};
  }
  return out;
}

}  // namespace ssc::dds::fuzz
