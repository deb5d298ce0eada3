// env_view: run episodes of an env and write what the agent sees, scaled up with
// nearest-neighbour, as an animated GIF (--out x.gif) or PNG frames (--out dir/).
//   env_view alchemy --seed 3 --policy expert --out episode.gif --scale 8
//   env_view location2d --set env.params.room=12 --out frames/
//   env_view room3d --policy expert --out room.gif   (the agent's view beside the room from above)
//   env_view --list
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/base/flags.h"
#include "env/env.h"
#include "env/experts.h"
#include "env/room3d/room3d.h"
#include "env/tools/gif_writer.h"

namespace ssc::env {
namespace {

constexpr char kProgram[] = "env_view";

std::string Join(std::span<const float> v) {
  std::string out;
  char buf[32];
  for (float x : v) {
    std::snprintf(buf, sizeof buf, "%s%.3f", out.empty() ? "" : ",", x);
    out += buf;
  }
  return out;
}

Status ListEnvs() {
  for (const auto& name : RegisteredEnvSpecs()) {
    const EnvRegistration* reg = FindEnv(name);
    const char* note =
        reg->factory == nullptr ? " [spec only: not linked into env_view]" : (reg->expert ? " [expert]" : "");
    std::printf("%s: %s%s\n", name.c_str(), reg->doc.c_str(), note);
    for (const auto& p : reg->params)
      std::printf("  env.params.%s (default %s): %s\n", p.name.c_str(), p.default_value.c_str(), p.doc.c_str());
  }
  return Status::Ok();
}

Status Run(int argc, char** argv) {
  Flags flags(kProgram, "Writes the observations of env episodes as a GIF or PNG frames.\n"
                        "usage: env_view [ENV] [flags]  (ENV defaults to the config's env.name)");
  flags.AllowPositional()
      .Value("seed", "0", "seed of the first episode (episode i uses seed + i)")
      .Value("episodes", "1", "number of episodes")
      .Value("policy", "random", "random | expert")
      .Value("goal", "valid", "goal distribution: valid | desired | eval")
      .Value("out", "episode.gif", "FILE.gif, or a directory for PNG frames")
      .Value("scale", "8", "nearest-neighbour upscaling factor (1..64)")
      .Value("delay", "15", "GIF frame delay in 1/100 s")
      .Switch("list", "list registered envs and their params");
  SSC_RETURN_IF_ERROR(flags.Parse(argc, argv));
  if (flags.Has("list")) return ListEnvs();
  SSC_ASSIGN_OR_RETURN(Config config, flags.LoadConfig());
  if (flags.positional().size() > 1) return InvalidArgument("expected one env name, got several");
  const std::string name = flags.positional().empty() ? config.Str("env.name") : flags.positional()[0];
  SSC_ASSIGN_OR_RETURN(std::unique_ptr<Env> env, MakeEnv(name, config.Map("env.params")));

  SSC_ASSIGN_OR_RETURN(int64_t seed, ParseInt(flags.Get("seed")));
  SSC_ASSIGN_OR_RETURN(int64_t episodes, ParseInt(flags.Get("episodes")));
  SSC_ASSIGN_OR_RETURN(int64_t scale, ParseInt(flags.Get("scale")));
  SSC_ASSIGN_OR_RETURN(int64_t delay, ParseInt(flags.Get("delay")));
  if (episodes < 1) return InvalidArgument("--episodes must be >= 1");
  if (scale < 1 || scale > 64) return InvalidArgument("--scale must be in [1, 64], got " + flags.Get("scale"));
  const std::string policy = flags.Get("policy");
  if (policy != "random" && policy != "expert") {
    return InvalidArgument("--policy must be random or expert, got '" + policy + "'");
  }
  if (policy == "expert" && !HasExpert(*env)) return InvalidArgument("no scripted expert for env '" + name + "'");
  const std::string goal_kind = flags.Get("goal");
  if (goal_kind != "valid" && goal_kind != "desired" && goal_kind != "eval") {
    return InvalidArgument("--goal must be valid, desired or eval, got '" + goal_kind + "'");
  }

  const EnvSpec& spec = env->spec();
  // The 3D room: each frame is the agent's camera beside an overview of the room from above.
  const auto* room = dynamic_cast<const Room3dEnv*>(env.get());
  const int panels = room != nullptr ? 2 : 1;
  const int out_w = panels * spec.width * static_cast<int>(scale), out_h = spec.height * static_cast<int>(scale);
  const std::string out = flags.Get("out");
  const bool gif = out.size() > 4 && out.substr(out.size() - 4) == ".gif";
  GifWriter writer;
  if (gif) {
    SSC_RETURN_IF_ERROR(writer.Open(out, out_w, out_h, static_cast<int>(delay)));
  } else {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) return InvalidArgument("cannot create frame directory '" + out + "': " + ec.message());
  }

  std::vector<uint8_t> obs(spec.obs_size()), overview(room != nullptr ? spec.obs_size() : 0);
  std::vector<float> goal(spec.goal.dim), achieved(spec.goal.dim);
  Rng rng(DeriveSeed(static_cast<uint64_t>(seed), 1));
  int frame = 0;
  auto emit = [&]() -> Status {
    env->Observe(obs);
    cv::Mat img(spec.height, spec.width, CV_8UC(spec.channels), obs.data());
    cv::Mat rgb;
    if (room != nullptr) {
      room->RenderTopDown(overview);
      cv::hconcat(img, cv::Mat(spec.height, spec.width, CV_8UC3, overview.data()), rgb);
    } else if (spec.channels == 1) {
      cv::cvtColor(img, rgb, cv::COLOR_GRAY2RGB);
    } else {
      rgb = img;
    }
    cv::Mat big;
    cv::resize(rgb, big, cv::Size(out_w, out_h), 0, 0, cv::INTER_NEAREST);
    if (gif) {
      SSC_RETURN_IF_ERROR(writer.AddFrame({big.data, big.total() * 3}));
    } else {
      cv::Mat bgr;
      cv::cvtColor(big, bgr, cv::COLOR_RGB2BGR);
      char file[64];
      std::snprintf(file, sizeof file, "/frame_%05d.png", frame);
      if (!cv::imwrite(out + file, bgr)) return Unavailable("cannot write '" + out + file + "'");
    }
    ++frame;
    return Status::Ok();
  };

  for (int64_t e = 0; e < episodes; ++e) {
    env->Reset(static_cast<uint64_t>(seed + e));
    if (goal_kind == "valid") {
      if (!env->SampleValidGoal(rng, goal)) return FailedPrecondition("env '" + name + "' has no valid goal this episode");
    } else if (goal_kind == "desired") {
      env->SampleDesiredGoal(rng, goal);
    } else {
      env->SampleEvalGoal(rng, goal);
    }
    env->SetGoal(goal);
    SSC_RETURN_IF_ERROR(emit());
    float reward = 0;
    while (!env->episode_done()) {
      int action;
      if (policy == "expert") {
        SSC_ASSIGN_OR_RETURN(action, ExpertAction(*env));
      } else {
        action = static_cast<int>(rng.UniformInt(spec.num_actions));
      }
      reward += env->Step(action).reward;
      SSC_RETURN_IF_ERROR(emit());
    }
    const bool has = env->AchievedGoal(achieved);
    std::printf("episode %lld seed %lld: goal [%s] steps %d reward %.0f achieved %s\n", static_cast<long long>(e),
                static_cast<long long>(seed + e), Join(goal).c_str(), env->steps(), reward,
                has ? ("[" + Join(achieved) + "]").c_str() : "none");
  }
  if (gif) SSC_RETURN_IF_ERROR(writer.Close());
  std::printf("wrote %d frames (%dx%d) to %s\n", frame, out_w, out_h, out.c_str());
  if (writer.quantised_frames() > 0) {
    std::printf("note: %d frames had more than 256 colours and were quantised to RGB 3-3-2\n",
                writer.quantised_frames());
  }
  return Status::Ok();
}

}  // namespace
}  // namespace ssc::env

int main(int argc, char** argv) { return ssc::ExitWithError(ssc::env::kProgram, ssc::env::Run(argc, argv)); }
