// setter_learner with setter.algorithm goal_gan: the Goal GAN baseline's learner (paper appendix
// D) in the same process runtime and learner loop as the setter (setter_role.h). It takes the
// actors' goal_gan episode results, labels each goal once all goal_gan.attempts of it have
// arrived (by actor, actor run and EpisodeResult.goal_id), keeps the newest
// goal_gan.label_capacity labelled goals and takes goal_gan.replay_ratio GAN steps
// (goal_gan_trainer.h) per newly labelled one; publishes the generator on the setter's parameter
// topic under its own model name (models::GoalGanConfig::ParamsModel; version = GAN steps,
// continuing across --resume) every setter.publish_every steps, checkpoints into
// runs/<name>/checkpoints/setter/ every setter.checkpoint_interval_s and at the end, stops at
// setter.max_updates or on SIGINT/SIGTERM.
#pragma once

#include "common/base/config.h"
#include "common/base/status.h"
#include "setter_learner/learner.h"

namespace ssc::setter {

Status RunGoalGanLearner(const Config& cfg, const LearnerFlags& flags);

}  // namespace ssc::setter
