#include "actor/goal_source.h"

#include "common/base/check.h"
#include "common/base/registry.h"

namespace ssc::actor {

void RegisterGoalSource(GoalSourceRegistration registration) {
  SSC_CHECK_MSG(registration.name == dds::GoalSourceName(registration.kind),
                "goal source '" + registration.name + "' registered under a name that is not its kind's ('" +
                    dds::GoalSourceName(registration.kind) + "')");
  SSC_CHECK_MSG(registration.kind != dds::kGoalEval, "'eval' names the eval episodes, not a goal source");
  SSC_CHECK_MSG(static_cast<bool>(registration.factory),
                "goal source '" + registration.name + "' registered without a factory");
  const std::string name = registration.name;
  SSC_CHECK_MSG(NamedRegistry<GoalSourceRegistration>::Get().Add(std::move(registration)),
                "goal source '" + name + "' registered twice");
}

std::vector<std::string> RegisteredGoalSources() { return NamedRegistry<GoalSourceRegistration>::Get().Names(); }

const GoalSourceRegistration* FindGoalSource(const std::string& name) {
  return NamedRegistry<GoalSourceRegistration>::Get().Find(name);
}

Result<std::unique_ptr<GoalSource>> MakeGoalSource(const std::string& name, env::Env& probe,
                                                   const GoalSourceDeps& deps) {
  const GoalSourceRegistration* reg = FindGoalSource(name);
  if (reg == nullptr) {
    return NotFound("unknown goal source '" + name + "' (registered: " + JoinNames(RegisteredGoalSources()) + ")");
  }
  SSC_ASSIGN_OR_RETURN(std::unique_ptr<GoalSource> source, reg->factory(probe, deps));
  SSC_CHECK(source != nullptr);
  SSC_CHECK_MSG(source->kind() == reg->kind, "goal source '" + name + "' made a source of kind '" +
                                                 dds::GoalSourceName(source->kind()) + "'");
  return source;
}

}  // namespace ssc::actor
