#include "env/alchemy/alchemy.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace ssc::env {
namespace {

constexpr int kPx = AlchemyEnv::kGrid * AlchemyEnv::kCellPx;  // 22
constexpr uint8_t kFloor[3] = {40, 40, 40};
constexpr uint8_t kWall[3] = {120, 120, 120};
constexpr uint8_t kAgent[3] = {255, 255, 255};
constexpr int kDr[4] = {-1, 1, 0, 0};  // up, down, left, right
constexpr int kDc[4] = {0, 0, -1, 1};
constexpr int16_t kUnreached = -1;

inline uint8_t ToByte(float v) { return static_cast<uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

}  // namespace

AlchemyEnv::AlchemyEnv(const AlchemyConfig& config)
    : Env(config.Spec()), num_objects_(config.num_objects), epsilon_(config.epsilon), image_(kPx * kPx * 3) {
  SSC_CHECK_GE(num_objects_, 1);
  SSC_CHECK_LE(num_objects_, kMaxObjects);
}

void AlchemyEnv::DoReset(Rng& rng) {
  auto room_cell = [&] { return 1 + static_cast<int>(rng.UniformInt(kGrid - 2)); };
  agent_r_ = room_cell();
  agent_c_ = room_cell();
  object_at_.fill(-1);
  for (int i = 0; i < num_objects_; ++i) {
    int r, c;
    do {
      r = room_cell();
      c = room_cell();
    } while ((r == agent_r_ && c == agent_c_) || object_at_[r * kGrid + c] >= 0);
    obj_r_[i] = r;
    obj_c_[i] = c;
    object_at_[r * kGrid + c] = static_cast<int8_t>(i);
    for (float& v : objects_[i]) v = rng.UniformF();
  }
  picked_mask_ = 0;
  carried_ = {};
  for (int r = 0; r < kGrid; ++r)
    for (int c = 0; c < kGrid; ++c) DrawCell(r, c);
  DrawCarried();
}

void AlchemyEnv::DoStep(int action) {
  const int nr = agent_r_ + kDr[action], nc = agent_c_ + kDc[action];
  if (IsWall(nr, nc)) return;  // walking into the wall is a no-op
  const int old_r = agent_r_, old_c = agent_c_;
  agent_r_ = nr;
  agent_c_ = nc;
  const int cell = nr * kGrid + nc;
  if (const int i = object_at_[cell]; i >= 0) {
    object_at_[cell] = -1;
    if (picked_mask_ == 0) {
      carried_ = objects_[i];
    } else {
      for (int k = 0; k < 4; ++k) carried_[k] = std::max(carried_[k], objects_[i][k]);
    }
    picked_mask_ |= 1u << i;
    DrawCarried();
  }
  DrawCell(old_r, old_c);
  DrawCell(nr, nc);
}

void AlchemyEnv::DrawCell(int r, int c) {
  if (r == 0 && c == 0 && carrying()) {
    DrawCarried();
    return;
  }
  const uint8_t* left;
  const uint8_t* right;
  uint8_t c1[3], c2[3];
  if (r == agent_r_ && c == agent_c_) {
    left = right = kAgent;
  } else if (IsWall(r, c)) {
    left = right = kWall;
  } else if (const int i = object_at_[r * kGrid + c]; i >= 0) {
    c1[0] = ToByte(objects_[i][0]), c1[1] = 0, c1[2] = ToByte(objects_[i][1]);
    c2[0] = ToByte(objects_[i][2]), c2[1] = 0, c2[2] = ToByte(objects_[i][3]);
    left = c1;
    right = c2;
  } else {
    left = right = kFloor;
  }
  for (int dy = 0; dy < kCellPx; ++dy) {
    uint8_t* px = &image_[((r * kCellPx + dy) * kPx + c * kCellPx) * 3];
    px[0] = left[0], px[1] = left[1], px[2] = left[2];
    px[3] = right[0], px[4] = right[1], px[5] = right[2];
  }
}

void AlchemyEnv::DrawCarried() {
  if (!carrying()) {
    for (int dy = 0; dy < kCellPx; ++dy) {
      uint8_t* px = &image_[(dy * kPx) * 3];
      for (int k = 0; k < 6; ++k) px[k] = kWall[k % 3];
    }
    return;
  }
  const uint8_t c1[3] = {ToByte(carried_[0]), 0, ToByte(carried_[1])};
  const uint8_t c2[3] = {ToByte(carried_[2]), 0, ToByte(carried_[3])};
  for (int dy = 0; dy < kCellPx; ++dy) {
    uint8_t* px = &image_[(dy * kPx) * 3];
    px[0] = c1[0], px[1] = c1[1], px[2] = c1[2];
    px[3] = c2[0], px[4] = c2[1], px[5] = c2[2];
  }
}

void AlchemyEnv::DoObserve(std::span<uint8_t> out) const { std::copy(image_.begin(), image_.end(), out.begin()); }

bool AlchemyEnv::DoAchievedGoal(std::span<float> out) const {
  if (!carrying()) return false;
  std::copy(carried_.begin(), carried_.end(), out.begin());
  return true;
}

bool AlchemyEnv::DoGoalMatches(std::span<const float> achieved, std::span<const float> goal) const {
  for (int k = 0; k < 4; ++k)
    if (!(std::fabs(achieved[k] - goal[k]) <= epsilon_)) return false;
  return true;
}

AlchemyEnv::Object AlchemyEnv::Combine(uint32_t mask) const {
  SSC_CHECK_NE(mask, 0u);
  Object out{};
  bool first = true;
  for (int i = 0; i < num_objects_; ++i) {
    if ((mask >> i & 1u) == 0) continue;
    for (int k = 0; k < 4; ++k) out[k] = first ? objects_[i][k] : std::max(out[k], objects_[i][k]);
    first = false;
  }
  return out;
}

void AlchemyEnv::Distances(int from, const std::array<bool, kCells>& blocked,
                           std::array<int16_t, kCells>& dist) const {
  dist.fill(kUnreached);
  std::array<int16_t, kCells> queue;
  int head = 0, tail = 0;
  dist[from] = 0;
  queue[tail++] = static_cast<int16_t>(from);
  while (head < tail) {
    const int cell = queue[head++];
    const int r = cell / kGrid, c = cell % kGrid;
    for (int a = 0; a < 4; ++a) {
      const int nr = r + kDr[a], nc = c + kDc[a];
      if (IsWall(nr, nc)) continue;
      const int n = nr * kGrid + nc;
      if (blocked[n] || dist[n] != kUnreached) continue;
      dist[n] = static_cast<int16_t>(dist[cell] + 1);
      queue[tail++] = static_cast<int16_t>(n);
    }
  }
}

int AlchemyEnv::Plan(uint32_t mask, int* first_target) const {
  if (mask == 0 || (mask & picked_mask_) != 0 || mask >> num_objects_ != 0) return -1;
  // Floor objects outside the mask are obstacles; targets are passable (stepping on one early
  // only picks it up sooner, and max is order-independent).
  std::array<bool, kCells> blocked{};
  int targets[kMaxObjects];
  int k = 0;
  for (int i = 0; i < num_objects_; ++i) {
    if (!object_on_floor(i)) continue;
    if (mask >> i & 1u) {
      targets[k++] = i;
    } else {
      blocked[obj_r_[i] * kGrid + obj_c_[i]] = true;
    }
  }
  std::array<int16_t, kCells> dist;
  Distances(agent_r_ * kGrid + agent_c_, blocked, dist);
  int from_agent[kMaxObjects];
  int between[kMaxObjects][kMaxObjects];
  for (int a = 0; a < k; ++a) {
    from_agent[a] = dist[obj_r_[targets[a]] * kGrid + obj_c_[targets[a]]];
    if (from_agent[a] == kUnreached) return -1;
  }
  for (int a = 0; a < k; ++a) {
    Distances(obj_r_[targets[a]] * kGrid + obj_c_[targets[a]], blocked, dist);
    for (int b = 0; b < k; ++b) between[a][b] = dist[obj_r_[targets[b]] * kGrid + obj_c_[targets[b]]];
  }
  // Held-Karp: rest[S][j] = fewest steps to visit the targets in S starting on target j.
  const int full = (1 << k) - 1;
  std::vector<int> rest((full + 1) * k, 0);
  for (int s = 1; s <= full; ++s) {
    for (int j = 0; j < k; ++j) {
      if (s >> j & 1) continue;
      int best = 1 << 28;
      for (int i = 0; i < k; ++i)
        if (s >> i & 1) best = std::min(best, between[j][i] + rest[(s & ~(1 << i)) * k + i]);
      rest[s * k + j] = best;
    }
  }
  int best = 1 << 28, best_i = -1;
  for (int i = 0; i < k; ++i) {
    const int total = from_agent[i] + rest[(full & ~(1 << i)) * k + i];
    if (total < best) best = total, best_i = i;
  }
  if (first_target != nullptr) *first_target = targets[best_i];
  return best;
}

int AlchemyEnv::CollectSteps(uint32_t mask) const { return Plan(mask, nullptr); }

int AlchemyEnv::CollectFirstAction(uint32_t mask) const {
  int target = -1;
  if (Plan(mask, &target) < 0) return -1;
  std::array<bool, kCells> blocked{};
  for (int i = 0; i < num_objects_; ++i)
    if (object_on_floor(i) && (mask >> i & 1u) == 0) blocked[obj_r_[i] * kGrid + obj_c_[i]] = true;
  std::array<int16_t, kCells> dist;
  Distances(obj_r_[target] * kGrid + obj_c_[target], blocked, dist);
  const int here = dist[agent_r_ * kGrid + agent_c_];
  for (int a = 0; a < 4; ++a) {
    const int nr = agent_r_ + kDr[a], nc = agent_c_ + kDc[a];
    if (!IsWall(nr, nc) && dist[nr * kGrid + nc] == here - 1) return a;
  }
  SSC_CHECK_MSG(false, "alchemy planner: no downhill neighbour");
  return -1;
}

void AlchemyEnv::WriteGoal(uint32_t mask, std::span<float> out) const {
  const Object g = Combine(mask);
  std::copy(g.begin(), g.end(), out.begin());
}

uint32_t AlchemyEnv::UniformMaskOfSize(Rng& rng, int size) const {
  int idx[kMaxObjects];
  for (int i = 0; i < num_objects_; ++i) idx[i] = i;
  uint32_t mask = 0;
  for (int i = 0; i < size; ++i) {
    const int j = i + static_cast<int>(rng.UniformInt(num_objects_ - i));
    std::swap(idx[i], idx[j]);
    mask |= 1u << idx[i];
  }
  return mask;
}

// Oracle: uniform over the non-empty subsets of the floor objects that can be collected
// without stepping on any other object within the remaining steps, combined with whatever
// is already carried (right after Reset: nothing).
bool AlchemyEnv::DoSampleValidGoal(Rng& rng, std::span<float> out) const {
  const int budget = spec().max_steps - steps();
  const uint32_t all = (1u << num_objects_) - 1;
  const uint32_t floor_mask = all & ~picked_mask_;
  if (floor_mask == 0) return false;
  auto valid = [&](uint32_t m) {
    if (m == 0 || (m & ~floor_mask) != 0) return false;
    const int steps = CollectSteps(m);
    return steps >= 0 && steps <= budget;
  };
  auto emit = [&](uint32_t m) {
    Object g = Combine(m | picked_mask_);
    std::copy(g.begin(), g.end(), out.begin());
  };
  // Rejection sampling is uniform over valid masks; the enumeration after 64 misses keeps it
  // uniform and detects the (tiny-step-limit) case where nothing is valid.
  for (int attempt = 0; attempt < 64; ++attempt) {
    const uint32_t m = 1 + static_cast<uint32_t>(rng.UniformInt(all));
    if (valid(m)) {
      emit(m);
      return true;
    }
  }
  std::vector<uint32_t> ok;
  for (uint32_t m = 1; m <= all; ++m)
    if (valid(m)) ok.push_back(m);
  if (ok.empty()) return false;
  emit(ok[rng.UniformInt(ok.size())]);
  return true;
}

// Valid: some non-empty subset of the floor objects, collectable without touching any other
// within the remaining steps, combines (with what is carried) into an object matching the goal:
// the support of the oracle.
std::optional<bool> AlchemyEnv::DoIsValidGoal(std::span<const float> goal) const {
  const int budget = spec().max_steps - steps();
  const uint32_t all = (1u << num_objects_) - 1;
  const uint32_t floor_mask = all & ~picked_mask_;
  for (uint32_t m = 1; m <= all; ++m) {
    if ((m & ~floor_mask) != 0) continue;
    const Object g = Combine(m | picked_mask_);
    if (!DoGoalMatches(g, goal)) continue;
    const int collect = CollectSteps(m);
    if (collect >= 0 && collect <= budget) return true;
  }
  return false;
}

// Desired (paper B.2): the hardest tasks, combining half of the objects (n/2, at least 1),
// uniform over those subsets of this episode's objects.
void AlchemyEnv::DoSampleDesiredGoal(Rng& rng, std::span<float> out) const {
  WriteGoal(UniformMaskOfSize(rng, std::max(1, num_objects_ / 2)), out);
}

// Eval: subset size uniform in 1..n, then a uniform subset of that size.
void AlchemyEnv::DoSampleEvalGoal(Rng& rng, std::span<float> out) const {
  const int size = 1 + static_cast<int>(rng.UniformInt(num_objects_));
  WriteGoal(UniformMaskOfSize(rng, size), out);
}

namespace {

// The scripted expert (env/experts.h): among subsets of the floor objects whose combination
// (with what is carried) matches the goal, the one collectable in the fewest steps without
// touching any other object; walks the first leg of that plan.
Result<int> AlchemyExpertAction(const AlchemyEnv& env) {
  const int budget = env.spec().max_steps - env.steps();
  const uint32_t all = (1u << env.num_objects()) - 1;
  const uint32_t floor_mask = all & ~env.picked_mask();
  int best_steps = budget + 1;
  uint32_t best_mask = 0;
  for (uint32_t m = 1; m <= all; ++m) {
    if ((m & ~floor_mask) != 0) continue;
    const AlchemyEnv::Object result = env.Combine(m | env.picked_mask());
    if (!env.GoalMatches(result, env.goal())) continue;
    const int steps = env.CollectSteps(m);
    if (steps >= 0 && steps < best_steps) best_steps = steps, best_mask = m;
  }
  if (best_mask == 0) {
    return FailedPrecondition("alchemy expert: no collectable subset of the floor objects matches the goal");
  }
  return env.CollectFirstAction(best_mask);
}

}  // namespace

// The factory and expert named by the registration in alchemy_spec.cc (weak references there:
// env/env.h, "One registration per env").
Result<std::unique_ptr<Env>> MakeAlchemyEnv(const EnvParams& params) {
  SSC_ASSIGN_OR_RETURN(AlchemyConfig config, AlchemyConfig::FromParams(params));
  return std::unique_ptr<Env>(new AlchemyEnv(config));
}

Result<int> AlchemyExpert(const Env& env) { return AlchemyExpertAction(EnvAs<AlchemyEnv>(env)); }

}  // namespace ssc::env
