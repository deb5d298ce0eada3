// The setter at inference (the actor's side of paper section 3.3 and appendix A.1): the
// RealNVP flow and, for observation-conditioned setters, the conditioning ResNet that the
// setter shares with the judge, in one ParamStore that loads the setter learner's published
// parameters by layout hash.
//
// Published blob ("setter parameters"): the values of this store, in its entry order:
//   [conditioning ResNet "conditioning/..." (setter.conditioning = resnet only)]
//   [RealNVP flow "setter/..."]
// The judge and the desirability critic are not in it: only the setter learner needs them.
// setter_learner/setter_trainer.h builds the same entries in the same order (its
// PublishBlob() / publish_layout_hash()), so a blob loads here iff the configs agree.
//
// Conditioning kinds (setter.conditioning): "none" (the setter sees only f), "resize4" (the
// env's 4x4x3 float resize of the first observation, conditioning_size floats), "resnet" (a
// ResNet over the first observation, uint8 HWC of the given shape). The features are scaled
// by setter.feature_scale inside the flow (appendix A.1: 0.1).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/models/layers.h"
#include "common/models/real_nvp.h"
#include "common/models/setter_models.h"
#include "common/nn/nn.h"
#include "env/env_spec.h"

namespace ssc::models {

enum class SetterConditioningKind { kNone, kResize4, kResnet };
// Its setter.conditioning value (inline: the key table names the kinds without linking models).
inline const char* SetterConditioningName(SetterConditioningKind kind) {
  switch (kind) {
    case SetterConditioningKind::kNone: return "none";
    case SetterConditioningKind::kResize4: return "resize4";
    case SetterConditioningKind::kResnet: return "resnet";
  }
  return "?";
}

// What the environment tells the setter: its goal box and the shape of the per-episode
// conditioning.
struct SetterEnvSpec {
  std::vector<float> goal_low, goal_high;
  int conditioning_size = 0;                            // resize4: floats per episode
  int obs_height = 0, obs_width = 0, obs_channels = 0;  // resnet: first observation, uint8 HWC

  // The one place an env's spec becomes the setter's (actor, setter learner, benches): its goal
  // box, env::kConditioningSize floats (Env::ConditioningObservation) and its observation shape.
  // models reads env/env_spec.h only, a header of plain data over common/base; this function is
  // inline, so ssc::models links nothing of env, and env still never sees models or nn.
  static SetterEnvSpec Of(const env::EnvSpec& spec) {
    return SetterEnvSpec{spec.goal.low, spec.goal.high, env::kConditioningSize, spec.height, spec.width,
                         spec.channels};
  }
};

struct SetterNetConfig {
  SetterConditioningKind conditioning = SetterConditioningKind::kNone;  // setter.conditioning
  int conditioning_size = 0;  // resize4: floats per episode
  // resnet: the conditioning ResNet (input shape = the observation; channels, blocks and torso:
  // setter.conditioning_{channels,blocks,torso})
  ResNetConfig resnet;
  RealNvpConfig flow;  // flow.feature_dim == feature_dim()

  // Width of the feature vector setter and judge see: 0, conditioning_size or resnet.torso.
  int feature_dim() const;
  int goal_dim() const { return flow.goal_dim; }
  // Bytes of one first observation (resnet), else 0.
  int64_t observation_size() const;
  // The keys above (SetterNetKeys) and the flow's (RealNvpKeys); goal box and conditioning shape
  // from `spec`.
  static Result<SetterNetConfig> FromConfig(const Config& config, const SetterEnvSpec& spec);
  // The conditioning's shapes, the keyed members against their ranges (the same tables as a
  // config) and the flow's Validate.
  Status Validate() const;
  // The model name the setter learner publishes its parameters under and an actor expects:
  // "setter", the flow's ConstantsText() and the goal box ("goal_box=0:16,0:16"). Under
  // another name the same blob is another density for this net, whatever its layout.
  std::string ParamsModel() const;
};

// The setter net's setter.conditioning* keys (setter_net_keys.cc; the flow's: RealNvpKeys).
const ConfigTable<SetterNetConfig>& SetterNetKeys();

// The conditioning features of setter and judge for a batch of episodes. Registers the
// ResNet (resnet only) in `store` under `prefix` at construction.
class SetterFeatures {
 public:
  SetterFeatures(const SetterNetConfig& config, nn::ParamStore& store, const std::string& prefix = "conditioning");
  int dim() const { return dim_; }
  // n episodes: `floats` holds n * conditioning_size values (resize4), `observations`
  // n * observation_size() bytes (resnet); the input the kind does not use is ignored and may
  // be empty. Returns [n, dim()], or an invalid tensor for "none". Wrong sizes: SSC_CHECK.
  nn::Tensor Compute(nn::Graph& g, int64_t n, std::span<const float> floats,
                     std::span<const uint8_t> observations) const;

 private:
  SetterNetConfig config_;
  std::unique_ptr<ConditioningNet> net_;
  int dim_ = 0;
};

class SetterNet {
 public:
  // Parameters start at zero: load the learner's blob before sampling.
  explicit SetterNet(const SetterNetConfig& config);
  SetterNet(const SetterNet&) = delete;
  SetterNet& operator=(const SetterNet&) = delete;

  // Loads a published blob; InvalidArgument (store unchanged) on a layout-hash or size
  // mismatch, naming both hashes.
  Status Load(std::span<const float> blob, uint64_t layout_hash);
  uint64_t layout_hash() const { return store_.layout_hash(); }
  size_t num_params() const { return static_cast<size_t>(store_.num_floats()); }

  // One goal g = S(z, f) with z ~ N(0, I) drawn from `rng`. conditioning_floats: resize4
  // (conditioning_size floats); first_observation: resnet (uint8 HWC); the unused one may be
  // empty. goal_out.size() == goal_dim.
  void Sample(float f, std::span<const float> conditioning_floats, std::span<const uint8_t> first_observation,
              Rng& rng, std::span<float> goal_out);
  // The same for a given latent z (goal_dim values); returns log p(goal | f).
  float Generate(float f, std::span<const float> z, std::span<const float> conditioning_floats,
                 std::span<const uint8_t> first_observation, std::span<float> goal_out);

  const SetterNetConfig& config() const { return config_; }
  nn::ParamStore& store() { return store_; }
  const nn::ParamStore& store() const { return store_; }

 private:
  SetterNetConfig config_;
  nn::ParamStore store_;  // before features_ and flow_: they register into it
  SetterFeatures features_;
  RealNvp flow_;
  nn::Graph graph_;
  std::vector<float> z_;
};

// A desired feasibility f = u^(1/power), u ~ U(0,1) (density power f^(power-1); power 1 is the
// paper's f ~ U(0,1), appendix A), kept within 1e-6 of (0, 1) so that logit f stays finite for
// the setter. Drawn by the actor per episode (actor.feasibility_power) and by the setter
// trainer per loss sample (power 1). power >= 1.
float SampleFeasibility(Rng& rng, double power = 1.0);

}  // namespace ssc::models
