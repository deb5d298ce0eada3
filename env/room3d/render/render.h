// Off-screen rendering of the 3D room (paper section 4, appendix B.3): OSMesa on llvmpipe,
// no X server, one GL context per renderer (so one per env instance), one rendering thread
// per process.
//
// The room is drawn from a Scene: a list of coloured boxes (walls, floor, ceiling, furniture,
// pillows; every object of the room is a box or a union of boxes) and a camera. The physics
// side (env/room3d) builds the Scene from its Bullet world each step; this library knows no
// physics. Lighting is a fixed directional light plus ambient, so the colour an object shows
// varies with the face seen and with how the object is turned to the light, as in the paper's
// room (the formula is below).
//
// World frame: x east, y north, z up, metres.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/base/status.h"

namespace ssc::env::room3d {

struct Box {
  std::array<float, 3> center{};
  std::array<float, 3> half_extents{};
  std::array<float, 4> rotation{0, 0, 0, 1};  // unit quaternion (x, y, z, w), box frame -> world
  std::array<float, 3> rgb{};                 // albedo in [0, 1]
};

// A pinhole camera at `position`, looking along yaw (about +z, 0 = +x, counter-clockwise) and
// pitch (positive looks up), no roll.
struct Camera {
  std::array<float, 3> position{};
  float yaw = 0.0f;
  float pitch = 0.0f;
  float vertical_fov_degrees = 60.0f;
  float near_plane = 0.05f;
  float far_plane = 30.0f;
};

struct Scene {
  std::vector<Box> boxes;
  Camera camera;
};

// Lighting (the same on every face of every box, camera and top-down views alike): a
// directional light shining along -kLightDirection plus ambient, Lambertian, no specular, no
// attenuation, so a face's colour depends only on its albedo and its world-frame normal n:
//   shown = albedo * (kAmbient + kDiffuse * max(0, n . kLightDirection))
// kAmbient + kDiffuse = 1, so a face turned straight to the light shows its albedo and one
// turned away shows kAmbient * albedo; nothing saturates. The pixel is 255 * shown rounded per
// channel, the same for every pixel of the face (flat shading, no dithering, no fog), so the
// mean colour of a patch inside one face is ShadedColour to within 1 / 255 per channel.
inline constexpr std::array<float, 3> kLightDirection{0.5f, 0.3f, 0.8f};  // towards the light; not unit
inline constexpr float kAmbient = 0.4f;
inline constexpr float kDiffuse = 0.6f;

// The colour a face of albedo `rgb` shows when its outward normal is `normal` (world frame,
// any non-zero length), as rendered.
std::array<float, 3> ShadedColour(const std::array<float, 3>& rgb, const std::array<float, 3>& normal);

// A box's six outward face normals in the world frame, in the order +x, -x, +y, -y, +z, -z of
// the box's own frame, and the colours ShadedColour gives them: the colours the box can show.
std::array<std::array<float, 3>, 6> FaceNormals(const Box& box);
std::array<std::array<float, 3>, 6> FaceColours(const Box& box);

class Renderer {
 public:
  // A renderer producing height x width RGB images (each in [1, 4096]). Errors (no OSMesa
  // context, bad size) are returned, naming the problem. The first call in a process pins
  // llvmpipe to the calling thread (no rendering worker threads): an actor runs one env thread
  // per core already. It does so by setting LP_NUM_THREADS=0 in the environment unless the
  // user has set LP_NUM_THREADS, which llvmpipe reads once, when OSMesa makes its first context.
  // Each Render makes this renderer's context current on the calling thread, so several
  // renderers may be used in turn from one thread; one renderer must not be used from two
  // threads at once.
  static Result<std::unique_ptr<Renderer>> Create(int height, int width);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int height() const;
  int width() const;

  // The camera's view: uint8 HWC RGB, row 0 at the top, out.size() == height * width * 3
  // (checked). Deterministic: the same scene gives the same bytes.
  void Render(const Scene& scene, std::span<uint8_t> out);

  // An orthographic view from above of the area [x_min, x_max] x [y_min, y_max] (the viewer's
  // overview), ceiling boxes (those whose bottom is above `cut_height`) left out and the camera
  // drawn as a marker with its heading; same output format, at this renderer's size. North is
  // up: x_min is the left column, y_max the top row; the area is stretched to the image's
  // shape. The marker is a white arrowhead, 8% of the area's larger side long, pointing along
  // the camera's yaw, drawn over everything. Shading as in Render (tops show their +z shade).
  void RenderTopDown(const Scene& scene, float x_min, float x_max, float y_min, float y_max, float cut_height,
                     std::span<uint8_t> out);

 private:
  struct State;
  explicit Renderer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace ssc::env::room3d
