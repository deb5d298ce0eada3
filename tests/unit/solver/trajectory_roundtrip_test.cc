// One trajectory from the actor to the learner batch through the one shape and view
// (common/trajectory/trajectory.h): an unroll recorded by UnrollBuffer, turned into a topic
// sample by dds::TrajectorySample, serialized as WriteShared sends it (and as the generated
// type writes it), read back in place by the CDR view and stacked by SetColumn equals the
// recording, field by field; and FirstDifference, which the DDS tools compare with, names
// every field that differs.
#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "actor/unroll.h"
#include "common/base/rng.h"
#include "common/dds/cdr_view.h"
#include "common/dds/trajectory_sample.h"
#include "common/dds/trajectory_sertype.h"
#include "solver_learner/batch.h"
#include "tests/unit/dds/generated_bytes.h"

namespace ssc {
namespace {

// 15-byte frames, so the fields after the observations start at an odd offset.
const TrajectoryShape kShape{.unroll_length = 5, .height = 3, .width = 5, .channels = 1,
                             .num_actions = 3, .goal_dim = 2, .state_size = 4};
constexpr dds_domainid_t kDomain = 207;

// Records one unroll of random content, as the actor does (the second one of a run, so the
// initial state and observation 0 come from StartNext).
void Record(actor::UnrollBuffer& u, Rng& rng) {
  const int T = kShape.unroll_length;
  std::vector<float> logits(static_cast<size_t>(kShape.num_actions));
  for (int t = 0; t <= T; ++t) {
    for (uint8_t& b : u.ObsSlot(t)) b = static_cast<uint8_t>(rng.UniformInt(256));
    for (float& g : u.GoalSlot(t)) g = static_cast<float>(rng.Uniform(-1.0, 1.0));
    u.SetEpisodeStart(t, rng.Uniform() < 0.3);
    if (t == T) break;
    for (float& l : logits) l = static_cast<float>(rng.Uniform(-2.0, 2.0));
    const bool done = rng.Uniform() < 0.3;
    const bool cut = done && rng.Uniform() < 0.5;
    u.RecordStep(static_cast<int>(rng.UniformInt(static_cast<uint64_t>(kShape.num_actions))),
                 static_cast<float>(rng.Uniform()), done ? 0.f : 1.f, cut, logits);
  }
}

template <class A, class B>
bool Same(std::span<A> a, std::span<B> b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end());
}

// Field by field, without FirstDifference (which is under test below).
void ExpectEqual(const TrajectoryView& got, const TrajectoryView& want) {
  EXPECT_EQ(got.shape, want.shape);
  EXPECT_EQ(got.policy_version, want.policy_version);
  EXPECT_TRUE(Same(got.observations, want.observations));
  EXPECT_TRUE(Same(got.actions, want.actions));
  EXPECT_TRUE(Same(got.rewards, want.rewards));
  EXPECT_TRUE(Same(got.discounts, want.discounts));
  EXPECT_TRUE(Same(got.behaviour_logits, want.behaviour_logits));
  EXPECT_TRUE(Same(got.goals, want.goals));
  EXPECT_TRUE(Same(got.episode_start, want.episode_start));
  EXPECT_TRUE(Same(got.truncated, want.truncated));
  EXPECT_TRUE(Same(got.initial_state, want.initial_state));
}

struct SertypeDeleter {
  void operator()(ddsi_sertype* t) const { t->ops->free(t); }
};
struct SerdataDeleter {
  void operator()(ddsi_serdata* d) const { ddsi_serdata_unref(d); }
};

class TrajectoryRoundTrip : public ::testing::Test {
 protected:
  TrajectoryRoundTrip() {
    Rng rng(11);
    Record(unroll_, rng);
    const std::vector<float> state = {0.25f, -0.5f, 0.75f, -1.f};
    unroll_.StartNext(state);
    Record(unroll_, rng);
    unroll_.policy_version = 42;
  }
  actor::UnrollBuffer unroll_{kShape};
};

TEST_F(TrajectoryRoundTrip, UnrollSentAndReadInPlaceEqualsTheRecordingAndItsBatchColumn) {
  ASSERT_TRUE(unroll_.full());
  const TrajectoryView sent = unroll_.view();
  ASSERT_EQ(LengthMismatch(sent), "");
  const dds::Trajectory sample = dds::TrajectorySample(sent, {/*actor_id=*/7, /*env_index=*/2, /*run_id=*/99,
                                                              /*sequence=*/3});
  // The sample borrows the unroll's memory: nothing is copied to build it.
  EXPECT_EQ(sample.observations._buffer, sent.observations.data());
  EXPECT_EQ(static_cast<const void*>(sample.episode_start._buffer), sent.episode_start.data());

  // As WriteShared sends it: one piece of the unroll's own observation buffer.
  std::unique_ptr<ddsi_sertype, SertypeDeleter> type(dds::NewTrajectorySertype());
  std::unique_ptr<ddsi_serdata, SerdataDeleter> gathered(dds::NewGatheredTrajectory(
      type.get(), sample, unroll_.observations_owner(), unroll_.room_before(), unroll_.room_after()));
  ASSERT_TRUE(dds::IsGatheredTrajectory(gathered.get()));
  std::vector<uint8_t> bytes(ddsi_serdata_size(gathered.get()));
  ddsi_serdata_to_ser(gathered.get(), 0, bytes.size(), bytes.data());
  // The generated type writes the same bytes (the wire format did not change).
  EXPECT_EQ(bytes, dds::GeneratedTypeBytesOrFail(sample, kDomain));

  dds::Trajectory received;
  ASSERT_TRUE(dds::ParseTrajectoryCdr(bytes.data(), bytes.size(), &received).ok());
  EXPECT_EQ(received.actor_id, 7u);
  EXPECT_EQ(received.env_index, 2);
  EXPECT_EQ(received.run_id, 99u);
  EXPECT_EQ(received.sequence, 3u);
  EXPECT_EQ(received.schema, dds::kSchemaVersion);
  const TrajectoryView got = dds::ViewOf(received);
  ExpectEqual(got, sent);
  EXPECT_EQ(FirstDifference(got, sent), "");
  // In place: the view's spans are in the received bytes.
  const auto inside = [&](const void* p) { return p >= bytes.data() && p < bytes.data() + bytes.size(); };
  EXPECT_TRUE(inside(got.observations.data()));
  EXPECT_TRUE(inside(got.initial_state.data()));

  // Column 1 of a batch of 3 holds the unroll, time-major.
  solver::TrajectoryBatch batch(solver::BatchShape{kShape, 3});
  batch.SetColumn(1, got);
  const size_t B = 3, O = kShape.obs_size(), A = 3, G = 2, S = 4;
  for (size_t t = 0; t <= kShape.steps(); ++t) {
    const size_t row = t * B + 1;
    EXPECT_TRUE(Same(std::span<const uint8_t>(batch.observations).subspan(row * O, O),
                     sent.observations.subspan(t * O, O))) << t;
    EXPECT_TRUE(Same(std::span<const float>(batch.goals).subspan(row * G, G), sent.goals.subspan(t * G, G))) << t;
    EXPECT_EQ(batch.episode_start[row], sent.episode_start[t]) << t;
    if (t == kShape.steps()) break;
    EXPECT_EQ(batch.actions[row], sent.actions[t]) << t;
    EXPECT_EQ(batch.rewards[row], sent.rewards[t]) << t;
    EXPECT_EQ(batch.discounts[row], sent.discounts[t]) << t;
    EXPECT_EQ(batch.truncated[row], sent.truncated[t]) << t;
    EXPECT_TRUE(Same(std::span<const float>(batch.behaviour_logits).subspan(row * A, A),
                     sent.behaviour_logits.subspan(t * A, A))) << t;
  }
  EXPECT_TRUE(Same(std::span<const float>(batch.initial_state).subspan(1 * S, S), sent.initial_state));
  EXPECT_EQ(batch.policy_versions[1], 42);
}

// Owned copies of a view's fields, to change one at a time.
struct Owned {
  explicit Owned(const TrajectoryView& v)
      : shape(v.shape), policy_version(v.policy_version), observations(v.observations.begin(), v.observations.end()),
        actions(v.actions.begin(), v.actions.end()), rewards(v.rewards.begin(), v.rewards.end()),
        discounts(v.discounts.begin(), v.discounts.end()),
        behaviour_logits(v.behaviour_logits.begin(), v.behaviour_logits.end()), goals(v.goals.begin(), v.goals.end()),
        episode_start(v.episode_start.begin(), v.episode_start.end()),
        truncated(v.truncated.begin(), v.truncated.end()),
        initial_state(v.initial_state.begin(), v.initial_state.end()) {}
  TrajectoryView view() const {
    return {shape,           policy_version, observations, actions,   rewards,      discounts,
            behaviour_logits, goals,         episode_start, truncated, initial_state};
  }
  TrajectoryShape shape;
  int64_t policy_version;
  std::vector<uint8_t> observations;
  std::vector<int32_t> actions;
  std::vector<float> rewards, discounts, behaviour_logits, goals;
  std::vector<uint8_t> episode_start, truncated;
  std::vector<float> initial_state;
};

TEST_F(TrajectoryRoundTrip, FirstDifferenceNamesEveryField) {
  const TrajectoryView v = unroll_.view();
  EXPECT_EQ(FirstDifference(Owned(v).view(), v), "");
  const auto changed = [&](auto change) {
    Owned o(v);
    change(o);
    return std::string(FirstDifference(o.view(), v));
  };
  EXPECT_EQ(changed([](Owned& o) { o.shape.goal_dim += 1; }), "shape");
  EXPECT_EQ(changed([](Owned& o) { o.policy_version += 1; }), "policy_version");
  EXPECT_EQ(changed([](Owned& o) { o.observations.back() ^= 1; }), "observations");
  EXPECT_EQ(changed([](Owned& o) { o.actions.back() += 1; }), "actions");
  EXPECT_EQ(changed([](Owned& o) { o.rewards.back() += 1.f; }), "rewards");
  EXPECT_EQ(changed([](Owned& o) { o.discounts.back() = 0.5f; }), "discounts");
  EXPECT_EQ(changed([](Owned& o) { o.behaviour_logits.back() += 1.f; }), "behaviour_logits");
  EXPECT_EQ(changed([](Owned& o) { o.goals.back() += 1.f; }), "goals");
  EXPECT_EQ(changed([](Owned& o) { o.episode_start.back() ^= 1; }), "episode_start");
  EXPECT_EQ(changed([](Owned& o) { o.truncated.back() ^= 1; }), "truncated");
  EXPECT_EQ(changed([](Owned& o) { o.initial_state.back() += 1.f; }), "initial_state");
  EXPECT_EQ(changed([](Owned& o) { o.rewards.pop_back(); }), "rewards");  // a length differs
  // ...which LengthMismatch names too.
  Owned short_goals(v);
  short_goals.goals.pop_back();
  EXPECT_EQ(LengthMismatch(short_goals.view()), "goals");
}

}  // namespace
}  // namespace ssc
