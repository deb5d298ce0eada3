// The 3D room's renderer alone on one core (llvmpipe on the calling thread): frames per second
// at the paper's 72x96 and the small 24x32, for a room-like scene of 40 boxes (an L-shaped
// room's floor, ceiling and walls, furniture, pillows) seen from a camera that turns and moves
// every frame while the pillows move, as physics would move them (the timed loop edits the
// Scene in place, which is cheap next to rendering). Also the cost of creating a renderer and
// rendering its first frame (a context; its shaders come from Mesa's disk cache once warm).
// Prints one JSON line. frames_per_cpu_s divides by the process's CPU time, which a loaded
// machine does not inflate; frames_per_s by wall time.
//   bench_render [--frames N]   (default 20,000 per size)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "common/base/json.h"
#include "env/room3d/render/render.h"

namespace {

using ssc::env::room3d::Box;
using ssc::env::room3d::Renderer;
using ssc::env::room3d::Scene;

std::array<float, 4> AboutZ(float angle) { return {0, 0, std::sin(angle / 2), std::cos(angle / 2)}; }

// An L-shaped room (an 8 x 8 m square less its 4 x 4 m north-east quarter), 3 m high: 1 floor,
// 1 ceiling, 6 walls, 4 furniture boxes (bookshelf, table top, chair seat and back), 4 wall
// shelves and 24 pillows: 40 boxes.
Scene RoomScene() {
  Scene scene;
  auto add = [&](std::array<float, 3> c, std::array<float, 3> h, std::array<float, 3> rgb, float angle = 0) {
    scene.boxes.push_back(Box{c, h, AboutZ(angle), rgb});
  };
  add({0, 0, -0.05f}, {4, 4, 0.05f}, {0.55f, 0.45f, 0.35f});
  add({0, 0, 3.05f}, {4, 4, 0.05f}, {0.9f, 0.9f, 0.85f});
  add({-4.05f, 0, 1.5f}, {0.05f, 4, 1.5f}, {0.2f, 0.5f, 0.8f});    // west
  add({0, -4.05f, 1.5f}, {4, 0.05f, 1.5f}, {0.8f, 0.3f, 0.5f});    // south
  add({4.05f, -2, 1.5f}, {0.05f, 2, 1.5f}, {0.3f, 0.8f, 0.4f});    // east, southern half
  add({-2, 4.05f, 1.5f}, {2, 0.05f, 1.5f}, {0.8f, 0.7f, 0.2f});    // north, western half
  add({2, -0.05f, 1.5f}, {2, 0.05f, 1.5f}, {0.6f, 0.2f, 0.8f});    // inner corner, east-west
  add({-0.05f, 2, 1.5f}, {0.05f, 2, 1.5f}, {0.2f, 0.7f, 0.7f});    // inner corner, north-south
  add({-3.7f, 1, 1}, {0.3f, 0.8f, 1}, {0.5f, 0.3f, 0.1f});         // bookshelf
  add({1.5f, -3, 0.75f}, {0.8f, 0.5f, 0.04f}, {0.7f, 0.5f, 0.3f}); // table top
  add({-2, -3.4f, 0.45f}, {0.25f, 0.25f, 0.04f}, {0.1f, 0.4f, 0.9f});  // chair seat
  add({-2, -3.67f, 0.8f}, {0.25f, 0.03f, 0.35f}, {0.1f, 0.4f, 0.9f});  // chair back
  for (int i = 0; i < 4; ++i) add({-3.85f, -3 + 1.2f * i, 1.6f}, {0.15f, 0.4f, 0.03f}, {0.9f, 0.9f, 0.2f * i});
  for (int i = 0; i < 24; ++i) {
    const float a = 0.61f * static_cast<float>(i);
    add({-3 + 0.27f * i, -3 + 0.13f * (i % 11), 0.12f}, {0.15f, 0.1f, 0.1f},
        {std::fmod(0.13f * i, 1.0f), std::fmod(0.31f * i + 0.2f, 1.0f), std::fmod(0.57f * i + 0.4f, 1.0f)}, a);
  }
  scene.camera.position = {-1, -1, 1.2f};
  return scene;
}

double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Figures {
  double frames_per_s = 0;
  double frames_per_cpu_s = 0;  // per second of the process's CPU time: robust to a loaded machine
  double create_ms = 0;
  uint64_t checksum = 0;  // every frame's bytes feed it, so no frame can be skipped
};

ssc::Result<Figures> Run(int height, int width, int64_t frames) {
  Figures f;
  const auto c0 = std::chrono::steady_clock::now();
  SSC_ASSIGN_OR_RETURN(auto renderer, Renderer::Create(height, width));
  std::vector<uint8_t> image(static_cast<size_t>(height) * static_cast<size_t>(width) * 3);
  Scene scene = RoomScene();
  renderer->Render(scene, image);
  f.create_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
  const size_t first_pillow = scene.boxes.size() - 24;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();
  for (int64_t i = 0; i < frames; ++i) {
    const float t = static_cast<float>(i) / 15.0f;  // 15 agent steps per simulated second
    scene.camera.yaw = 0.4f * t;
    scene.camera.pitch = 0.3f * std::sin(0.7f * t);
    scene.camera.position = {-1.5f + std::sin(0.2f * t), -1.5f + std::cos(0.3f * t), 1.2f};
    for (size_t b = first_pillow; b < scene.boxes.size(); ++b) {
      scene.boxes[b].rotation = AboutZ(0.05f * t + static_cast<float>(b));
      scene.boxes[b].center[2] = 0.12f + 0.05f * std::abs(std::sin(t + static_cast<float>(b)));
    }
    renderer->Render(scene, image);
    f.checksum = f.checksum * 1099511628211ull + image[(static_cast<size_t>(i) * 37) % image.size()];
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.frames_per_s = static_cast<double>(frames) / s;
  f.frames_per_cpu_s = static_cast<double>(frames) / (CpuSeconds() - cpu0);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  int64_t frames = 20'000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = std::stoll(argv[++i]);
    } else {
      std::fprintf(stderr, "bench_render: error: unknown argument '%s' (usage: bench_render [--frames N])\n", argv[i]);
      return 2;
    }
  }
  ssc::JsonObject out;
  out.Add("bench", "render").Add("frames_per_size", frames).Add("boxes", static_cast<int>(RoomScene().boxes.size()));
  for (const auto& [height, width] : {std::pair{72, 96}, std::pair{24, 32}}) {
    auto f = Run(height, width, frames);
    if (!f.ok()) {
      std::fprintf(stderr, "bench_render: error: %s\n", f.status().message().c_str());
      return 1;
    }
    ssc::JsonObject e;
    e.Add("frames_per_s", f->frames_per_s).Add("frames_per_cpu_s", f->frames_per_cpu_s).Add("create_ms", f->create_ms).Add("checksum", f->checksum);
    out.Add(std::to_string(height) + "x" + std::to_string(width), e);
  }
  std::printf("%s\n", out.Str().c_str());
  return 0;
}
