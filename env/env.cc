#include "env/env.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/base/check.h"

namespace ssc::env {

// ---------------------------------------------------------------------------------------------
// Env base.

Env::Env(EnvSpec spec) : spec_(std::move(spec)) {
  SSC_CHECK_GT(spec_.height, 0);
  SSC_CHECK_GT(spec_.width, 0);
  SSC_CHECK_GT(spec_.channels, 0);
  SSC_CHECK_GT(spec_.num_actions, 0);
  SSC_CHECK_GT(spec_.max_steps, 0);
  SSC_CHECK_GT(spec_.goal.dim, 0);
  SSC_CHECK_EQ(static_cast<int>(spec_.goal.low.size()), spec_.goal.dim);
  SSC_CHECK_EQ(static_cast<int>(spec_.goal.high.size()), spec_.goal.dim);
  goal_.assign(spec_.goal.dim, 0.0f);
  achieved_scratch_.assign(spec_.goal.dim, 0.0f);
  first_obs_.assign(spec_.obs_size(), 0);
}

void Env::Reset(uint64_t seed) {
  steps_ = 0;
  done_ = false;
  success_ = false;
  has_goal_ = false;
  episode_seed_ = seed;
  Rng rng(seed);
  DoReset(rng);
  reset_ = true;
  DoObserve(first_obs_);
}

void Env::SetGoal(std::span<const float> goal) {
  SSC_CHECK_MSG(reset_, "SetGoal before the first Reset");
  SSC_CHECK_MSG(steps_ == 0, "SetGoal after the first step of the episode");
  SSC_CHECK_EQ(static_cast<int>(goal.size()), spec_.goal.dim);
  for (float g : goal) SSC_CHECK_MSG(std::isfinite(g), "goal value is not finite");
  std::copy(goal.begin(), goal.end(), goal_.begin());
  has_goal_ = true;
}

StepResult Env::Step(int action) {
  SSC_CHECK_MSG(has_goal_, "Step without a goal: call SetGoal after Reset");
  SSC_CHECK_MSG(!done_, "Step after the episode ended: call Reset");
  SSC_CHECK_GE(action, 0);
  SSC_CHECK_LT(action, spec_.num_actions);
  DoStep(action);
  ++steps_;
  StepResult r;
  if (DoAchievedGoal(achieved_scratch_) && DoGoalMatches(achieved_scratch_, goal_)) {
    r.reward = 1.0f;
    r.done = true;
    success_ = true;
  } else if (steps_ >= spec_.max_steps) {
    r.done = true;
    r.truncated = true;
  }
  done_ = r.done;
  return r;
}

void Env::Observe(std::span<uint8_t> out) const {
  SSC_CHECK_MSG(reset_, "Observe before the first Reset");
  SSC_CHECK_EQ(static_cast<int>(out.size()), spec_.obs_size());
  DoObserve(out);
}

void Env::FirstObservation(std::span<uint8_t> out) const {
  SSC_CHECK_MSG(reset_, "FirstObservation before the first Reset");
  SSC_CHECK_EQ(static_cast<int>(out.size()), spec_.obs_size());
  std::copy(first_obs_.begin(), first_obs_.end(), out.begin());
}

void Env::ConditioningObservation(std::span<float> out) const {
  SSC_CHECK_MSG(reset_, "ConditioningObservation before the first Reset");
  SSC_CHECK_EQ(static_cast<int>(out.size()), kConditioningSize);
  // Single-channel envs are replicated to 3 channels; more than 3 channels keep the first 3.
  cv::Mat src(spec_.height, spec_.width, CV_8UC(spec_.channels), const_cast<uint8_t*>(first_obs_.data()));
  cv::Mat rgb;
  if (spec_.channels == 3) {
    rgb = src;
  } else if (spec_.channels == 1) {
    cv::cvtColor(src, rgb, cv::COLOR_GRAY2RGB);
  } else {
    std::vector<cv::Mat> planes;
    cv::split(src, planes);
    planes.resize(3);
    cv::merge(planes, rgb);
  }
  cv::Mat small;
  cv::resize(rgb, small, cv::Size(kConditioningWidth, kConditioningHeight), 0, 0, cv::INTER_AREA);
  cv::Mat dst(kConditioningHeight, kConditioningWidth, CV_32FC3, out.data());
  small.convertTo(dst, CV_32FC3, 1.0 / 255.0);
  SSC_CHECK(dst.data == reinterpret_cast<uchar*>(out.data()));  // written in place
}

bool Env::AchievedGoal(std::span<float> out) const {
  SSC_CHECK_MSG(reset_, "AchievedGoal before the first Reset");
  SSC_CHECK_EQ(static_cast<int>(out.size()), spec_.goal.dim);
  return DoAchievedGoal(out);
}

bool Env::GoalMatches(std::span<const float> achieved, std::span<const float> goal) const {
  SSC_CHECK_EQ(static_cast<int>(achieved.size()), spec_.goal.dim);
  SSC_CHECK_EQ(static_cast<int>(goal.size()), spec_.goal.dim);
  return DoGoalMatches(achieved, goal);
}

bool Env::SampleValidGoal(Rng& rng, std::span<float> out) const {
  SSC_CHECK_MSG(reset_, "SampleValidGoal before the first Reset");
  SSC_CHECK_EQ(static_cast<int>(out.size()), spec_.goal.dim);
  return DoSampleValidGoal(rng, out);
}

std::optional<bool> Env::IsValidGoal(std::span<const float> goal) const {
  SSC_CHECK_MSG(reset_, "IsValidGoal before the first Reset");
  SSC_CHECK_EQ(static_cast<int>(goal.size()), spec_.goal.dim);
  return DoIsValidGoal(goal);
}

void Env::SampleDesiredGoal(Rng& rng, std::span<float> out) const {
  SSC_CHECK_MSG(reset_, "SampleDesiredGoal before the first Reset");
  SSC_CHECK_EQ(static_cast<int>(out.size()), spec_.goal.dim);
  DoSampleDesiredGoal(rng, out);
}

void Env::SampleEvalGoal(Rng& rng, std::span<float> out) const {
  SSC_CHECK_MSG(reset_, "SampleEvalGoal before the first Reset");
  SSC_CHECK_EQ(static_cast<int>(out.size()), spec_.goal.dim);
  DoSampleEvalGoal(rng, out);
}

// ---------------------------------------------------------------------------------------------
// Making registered envs (the registry is env_spec.cc's).

std::vector<std::string> RegisteredEnvs() {
  std::vector<std::string> names;
  for (const std::string& name : RegisteredEnvSpecs())
    if (FindEnv(name)->factory != nullptr) names.push_back(name);
  return names;
}

Result<std::unique_ptr<Env>> MakeEnv(const std::string& name, const std::map<std::string, std::string>& params) {
  SSC_ASSIGN_OR_RETURN(EnvParams resolved, ResolveEnvParams(name, params));
  const EnvRegistration* reg = FindEnv(name);
  if (reg->factory == nullptr) {
    return NotFound("env '" + name + "' is not linked into this binary (learners read specs only; can make: " +
                    JoinNames(RegisteredEnvs()) + ")");
  }
  SSC_ASSIGN_OR_RETURN(std::unique_ptr<Env> env, reg->factory(resolved));
  SSC_CHECK(env != nullptr);
  // HasExpert/ExpertAction find the registration through spec().name.
  SSC_CHECK_MSG(env->spec().name == name, "env '" + name + "' made an env named '" + env->spec().name + "'");
  return env;
}

Result<std::unique_ptr<Env>> MakeEnv(std::string_view spec_string) {
  SSC_ASSIGN_OR_RETURN(auto parsed, ParseEnvString(spec_string));
  return MakeEnv(parsed.first, parsed.second);
}

}  // namespace ssc::env
