#include "env/trivial/trivial.h"

#include <cmath>
#include <cstring>

namespace ssc::env {
namespace {
constexpr uint8_t kFloor = 96;
constexpr uint8_t kAgent = 255;
}  // namespace

TrivialEnv::TrivialEnv(int size, int max_steps)
    : Env(EnvSpec{/*name=*/"trivial", /*height=*/1, /*width=*/size, /*channels=*/3, /*num_actions=*/2,
                  /*goal=*/GoalSpace{1, {0.0f}, {static_cast<float>(size - 1)}}, /*max_steps=*/max_steps}),
      size_(size) {}

void TrivialEnv::DoReset(Rng& rng) { pos_ = static_cast<int>(rng.UniformInt(size_)); }

void TrivialEnv::DoStep(int action) {
  if (action == 0 && pos_ > 0) --pos_;
  if (action == 1 && pos_ < size_ - 1) ++pos_;
}

void TrivialEnv::DoObserve(std::span<uint8_t> out) const {
  std::memset(out.data(), kFloor, out.size());
  std::memset(out.data() + 3 * pos_, kAgent, 3);
}

bool TrivialEnv::DoAchievedGoal(std::span<float> out) const {
  out[0] = static_cast<float>(pos_);
  return true;
}

bool TrivialEnv::DoGoalMatches(std::span<const float> achieved, std::span<const float> goal) const {
  return std::fabs(achieved[0] - goal[0]) <= 0.5f;
}

bool TrivialEnv::DoSampleValidGoal(Rng& rng, std::span<float> out) const {
  out[0] = static_cast<float>(rng.UniformInt(size_));
  return true;
}

// Desired: the far end of the corridor.
void TrivialEnv::DoSampleDesiredGoal(Rng& rng, std::span<float> out) const {
  out[0] = static_cast<float>(size_ - 1);
}

// Eval: uniform over cells.
void TrivialEnv::DoSampleEvalGoal(Rng& rng, std::span<float> out) const {
  out[0] = static_cast<float>(rng.UniformInt(size_));
}

EnvRegistration TrivialRegistration() {
  return {/*name=*/"trivial",
          /*doc=*/"smoke test: 1D corridor, goal = a cell index, 2 actions",
          /*params=*/{{"size", "5", "corridor length in cells (2..64)"},
                      {"max_steps", "10", "step limit"}},
          /*factory=*/[](const EnvParams& p) -> Result<std::unique_ptr<Env>> {
            SSC_ASSIGN_OR_RETURN(int64_t size, p.Int("size", 2, 64));
            SSC_ASSIGN_OR_RETURN(int64_t max_steps, p.Int("max_steps", 1, 1000000));
            return std::unique_ptr<Env>(new TrivialEnv(static_cast<int>(size), static_cast<int>(max_steps)));
          }};
}

}  // namespace ssc::env
