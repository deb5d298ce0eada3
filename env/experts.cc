#include "env/experts.h"

#include "common/base/check.h"

namespace ssc::env {
namespace {

ExpertFunction FindExpert(const Env& env) {
  const EnvRegistration* reg = FindEnv(env.spec().name);
  return reg != nullptr ? reg->expert : nullptr;
}

}  // namespace

bool HasExpert(const Env& env) { return FindExpert(env) != nullptr; }

Result<int> ExpertAction(const Env& env) {
  SSC_CHECK_MSG(env.has_goal(), "ExpertAction without a goal");
  SSC_CHECK_MSG(!env.episode_done(), "ExpertAction after the episode ended");
  const ExpertFunction expert = FindExpert(env);
  if (expert == nullptr) return NotFound("no scripted expert for env '" + env.spec().name + "'");
  return expert(env);
}

}  // namespace ssc::env
