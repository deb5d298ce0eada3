// "room3d": the paper's 3D room (section 4, appendix B.3) on Bullet physics and the OSMesa
// renderer. See env/README.md (room3d) for the rules, the action table and the goal
// distributions.
//
// The world (room3d_world.h) holds the physics; this env renders it after every step (so
// Observe is a copy), reads the centre patch(es) of the frame as the achieved colour goal, and
// gives the goal distributions and the scripted experts.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "env/env.h"
#include "env/room3d/render/render.h"
#include "env/room3d/room3d_spec.h"
#include "env/room3d/room3d_world.h"

namespace ssc::env {

class Room3dEnv : public Env {
 public:
  Room3dEnv(const Room3dConfig& config, std::unique_ptr<room3d::Renderer> renderer);

  const Room3dConfig& config() const { return config_; }
  const room3d::World& world() const { return world_; }

  // The patches whose mean colours are the achieved goal: rows [row0, row0 + rows), the centre
  // patch's columns, and the pair's left and right patches' (adjacent, meeting at the centre).
  struct Patches {
    int row0, rows, centre_col0, left_col0, right_col0, cols;
  };
  const Patches& patches() const { return patches_; }
  // The current frame's patch colours in [0, 1]: centre (3), left (3), right (3).
  const std::array<float, 9>& patch_colours() const { return patch_colours_; }

  // The colour pillow i's upward face shows (the face whose normal points most upwards), as the
  // renderer shades it: what the oracle asks for and the experts show.
  std::array<float, 3> PillowTopColour(int i) const;
  // The 12 bright colours of the desired distribution (paper B.3).
  static const std::array<std::array<float, 3>, 12>& BrightColours();

  // The pillows the expert can walk to and grab from the current state (cached per state).
  std::vector<int> ReachablePillows() const;

  // The viewer's overview: the room from above (ceiling cut away), the agent as a marker, at
  // the observation's size.
  void RenderTopDown(std::span<uint8_t> out) const;

 protected:
  void DoReset(Rng& rng) override;
  void DoStep(int action) override;
  void DoObserve(std::span<uint8_t> out) const override;
  bool DoAchievedGoal(std::span<float> out) const override;
  bool DoGoalMatches(std::span<const float> achieved, std::span<const float> goal) const override;
  bool DoSampleValidGoal(Rng& rng, std::span<float> out) const override;
  std::optional<bool> DoIsValidGoal(std::span<const float> goal) const override;
  void DoSampleDesiredGoal(Rng& rng, std::span<float> out) const override;
  void DoSampleEvalGoal(Rng& rng, std::span<float> out) const override;

 private:
  void RenderFrame();
  // The oracle's kViews goal: the centre patch (pair: left and right patches) of a random view
  // from the agent's eye, where each patch lies inside one face; false when no try found one.
  bool SampleViewGoal(Rng& rng, std::span<float> out) const;

  Room3dConfig config_;
  std::unique_ptr<room3d::Renderer> renderer_;
  room3d::World world_;
  Patches patches_{};
  std::vector<uint8_t> image_;
  mutable std::vector<uint8_t> view_;  // SampleViewGoal's frame
  std::array<float, 9> patch_colours_{};
  int64_t reset_count_ = 0;
  mutable std::pair<int64_t, int> reachable_key_{-1, -1};
  mutable std::vector<int> reachable_;
};

}  // namespace ssc::env
