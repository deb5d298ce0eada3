// The setter net's setter.* keys: the conditioning of SetterNetConfig (setter_net.h) and the
// flow's sizes and constants of RealNvpConfig (real_nvp.h); the structs' member initializers
// are the defaults (paper appendix A.1).
#include "common/base/config_table.h"
#include "common/models/real_nvp.h"
#include "common/models/setter_net.h"

namespace ssc::models {

const ConfigTable<SetterNetConfig>& SetterNetKeys() {
  using C = SetterNetConfig;
  using R = ResNetConfig;
  using K = SetterConditioningKind;
  static const ConfigTable<C> table =
      ConfigTable<C>("the setter net's conditioning (common/models/setter_net_keys.cc)")
          .Enum("setter.conditioning", &C::conditioning,
                {{SetterConditioningName(K::kNone), K::kNone},
                 {SetterConditioningName(K::kResize4), K::kResize4},
                 {SetterConditioningName(K::kResnet), K::kResnet}},
                "what setter and judge see of the episode: none | resize4 (the env's 4x4x3 resize of the first "
                "observation, 48 floats) | resnet (a ResNet over the first observation, shared by setter and judge)")
          .Field("setter.conditioning_channels", Member(&C::resnet, &R::channels), InRange("[1,1024]"),
                 "resnet conditioning: channels per ResNet section")
          .Field("setter.conditioning_blocks", Member(&C::resnet, &R::blocks), InRange("[0,64]"),
                 "resnet conditioning: residual blocks per section")
          .Field("setter.conditioning_torso", Member(&C::resnet, &R::torso), InRange("[1,65536]"),
                 "resnet conditioning: width of the feature vector after the ResNet");
  return table;
}

const ConfigTable<RealNvpConfig>& RealNvpKeys() {
  using C = RealNvpConfig;
  static const ConfigTable<C> table =
      ConfigTable<C>("the setter's RealNVP flow (common/models/setter_net_keys.cc)")
          .Field("setter.blocks", &C::blocks, InRange("[1,64]"), "RealNVP blocks (each: up to 3 affine couplings)")
          .Field("setter.hidden", &C::hidden, InRange("[1,65536]"),
                 "hidden width of every coupling's highway networks (paper: 32 / 128 / 512)")
          .Field("setter.highway_layers", &C::highway_layers, InRange("[0,64]"),
                 "highway layers in every coupling's scale and shift networks")
          .Field("setter.feature_scale", &C::feature_scale, InRange("[0,inf)"),
                 "constant multiplying the conditioning features before the setter sees them")
          .Field("setter.edge_margin", &C::edge_margin, InRange("(0,0.5)"),
                 "the setter's inverse clamps goals to this fraction of the half-range inside the goal box, so goals on "
                 "a bound keep a finite log-density");
  return table;
}

namespace {
const ConfigRegistrar kSetterNetKeys(SetterNetKeys());
const ConfigRegistrar kRealNvpKeys(RealNvpKeys());
}  // namespace

}  // namespace ssc::models
