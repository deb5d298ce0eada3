// OpenGL 1.x fixed function on OSMesa/llvmpipe. Each frame the visible faces of the scene's
// boxes go to GL as one client-side vertex array of quads with a flat colour per face, worked
// out here (ShadedColour) rather than by GL lighting, so the documented formula and the pixels
// cannot drift apart. Choices measured on Mesa 22.3 by instructions per 72x96 frame of the
// bench's 40-box room (valgrind; the shared machine's timings are too noisy to rank them):
// quads by glDrawArrays 820k, the same as indexed triangles 863k; an RGBA framebuffer copied
// to RGB here 820k, OSMesa writing OSMESA_RGB itself 962k; skipping OSMesaMakeCurrent when the
// context is already current saved 0.3%, so Render always makes it current; one interleaved
// array instead of two saved nothing. Leaving out boxes outside the frustum (-11%) and faces
// turned away from the eye (-7%) brought it to 660k, about 19,000 frames per CPU second.
#include "env/room3d/render/render.h"

#include <GL/osmesa.h>
#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "common/base/check.h"

namespace ssc::env::room3d {
namespace {

constexpr int kMaxSide = 4096;
constexpr float kPi = 3.14159265358979f;

using Vec3 = std::array<float, 3>;

Vec3 Normalised(const Vec3& v) {
  const float n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  SSC_CHECK_GT(n, 0.0f);
  return {v[0] / n, v[1] / n, v[2] / n};
}

Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// The box frame's axes in the world frame: the columns of the rotation matrix of the unit
// quaternion q = (x, y, z, w).
std::array<Vec3, 3> Axes(const std::array<float, 4>& q) {
  const float x = q[0], y = q[1], z = q[2], w = q[3];
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)},
           {2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w)},
           {2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)}}};
}

uint8_t ToByte(float c) { return static_cast<uint8_t>(std::clamp(c, 0.0f, 1.0f) * 255.0f + 0.5f); }

// The six faces in the order of FaceNormals (+x, -x, +y, -y, +z, -z), each as four of the
// box's corners counter-clockwise seen from outside, so back-face culling keeps the faces a
// camera outside the box can see. Corner k has sign (k & 1, k & 2, k & 4 ? + : -) on x, y, z.
constexpr int kFaceCorners[6][4] = {
    {1, 3, 7, 5}, {2, 0, 4, 6}, {3, 2, 6, 7}, {0, 1, 5, 4}, {4, 5, 7, 6}, {2, 3, 1, 0},
};

Vec3 Light() {
  static const Vec3 kLight = Normalised(kLightDirection);
  return kLight;
}

float Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// ShadedColour given the cosine between a unit normal and the light.
Vec3 Shade(const Vec3& rgb, float cosine) {
  const float s = kAmbient + kDiffuse * std::max(0.0f, cosine);
  return {rgb[0] * s, rgb[1] * s, rgb[2] * s};
}

// Column-major 4x4 matrices, as glLoadMatrixf takes them.
using Mat4 = std::array<float, 16>;

Mat4 Perspective(float vertical_fov_degrees, float aspect, float near_plane, float far_plane) {
  const float f = 1.0f / std::tan(vertical_fov_degrees * kPi / 360.0f);
  Mat4 m{};
  m[0] = f / aspect;
  m[5] = f;
  m[10] = (far_plane + near_plane) / (near_plane - far_plane);
  m[11] = -1.0f;
  m[14] = 2.0f * far_plane * near_plane / (near_plane - far_plane);
  return m;
}

Mat4 Orthographic(float left, float right, float bottom, float top, float near_plane, float far_plane) {
  Mat4 m{};
  m[0] = 2.0f / (right - left);
  m[5] = 2.0f / (top - bottom);
  m[10] = -2.0f / (far_plane - near_plane);
  m[12] = -(right + left) / (right - left);
  m[13] = -(top + bottom) / (top - bottom);
  m[14] = -(far_plane + near_plane) / (far_plane - near_plane);
  m[15] = 1.0f;
  return m;
}

// World -> eye for a camera at `eye` with right, up and forward axes (eye looks along -z).
Mat4 View(const Vec3& eye, const Vec3& right, const Vec3& up, const Vec3& forward) {
  Mat4 m{};
  for (int i = 0; i < 3; ++i) {
    m[i * 4 + 0] = right[i];
    m[i * 4 + 1] = up[i];
    m[i * 4 + 2] = -forward[i];
  }
  auto dot = [&](const Vec3& a) { return a[0] * eye[0] + a[1] * eye[1] + a[2] * eye[2]; };
  m[12] = -dot(right);
  m[13] = -dot(up);
  m[14] = dot(forward);
  m[15] = 1.0f;
  return m;
}

// llvmpipe reads LP_NUM_THREADS once, when the first context of the process is made; 0 keeps
// rasterisation on the thread that calls Render.
void PinLlvmpipeToCallingThread() {
  static const bool kDone = [] {
    setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
    return true;
  }();
  (void)kDone;
}

}  // namespace

std::array<float, 3> ShadedColour(const std::array<float, 3>& rgb, const std::array<float, 3>& normal) {
  return Shade(rgb, Dot(Normalised(normal), Light()));
}

std::array<std::array<float, 3>, 6> FaceNormals(const Box& box) {
  const auto axes = Axes(box.rotation);
  std::array<Vec3, 6> out;
  for (int a = 0; a < 3; ++a) {
    out[2 * a] = axes[a];
    out[2 * a + 1] = {-axes[a][0], -axes[a][1], -axes[a][2]};
  }
  return out;
}

std::array<std::array<float, 3>, 6> FaceColours(const Box& box) {
  const auto normals = FaceNormals(box);
  std::array<Vec3, 6> out;
  for (int f = 0; f < 6; ++f) out[f] = ShadedColour(box.rgb, normals[f]);
  return out;
}

struct Renderer::State {
  int height = 0;
  int width = 0;
  OSMesaContext context = nullptr;
  // GL draws into this RGBA buffer (llvmpipe's native 4-byte layout); Render copies RGB out.
  std::vector<uint8_t> framebuffer;
  // Per-frame vertex arrays, kept between frames (they grow only when the box count does).
  std::vector<float> positions;   // 3 floats per vertex
  std::vector<uint8_t> colours;   // RGBA per vertex
  int vertex_count = 0;

  ~State() {
    if (context == nullptr) return;
    // Unbound first, so this thread does not keep a destroyed context as its current one.
    if (OSMesaGetCurrentContext() == context) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context);
  }

  void MakeCurrent() {
    const bool ok = OSMesaMakeCurrent(context, framebuffer.data(), GL_UNSIGNED_BYTE, width, height);
    SSC_CHECK_MSG(ok, "OSMesaMakeCurrent failed");
  }

  void Reserve(size_t boxes) {
    const size_t vertices = boxes * 24;
    if (positions.size() < vertices * 3) {
      positions.resize(vertices * 3);
      colours.resize(vertices * 4);
    }
  }

  // Appends the box's faces, 4 vertices each with the face's colour on each corner: all six,
  // or with `eye` only those the eye is in front of (the ones back-face culling would keep; at
  // most three of a box's six, so at most half the vertices go through GL).
  void AddBox(const Box& box, const Vec3* eye = nullptr) {
    const auto axes = Axes(box.rotation);
    const Vec3 light = Light();
    Vec3 half[3];
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < 3; ++k) half[a][k] = axes[a][k] * box.half_extents[a];
    float corners[8][3];
    for (int c = 0; c < 8; ++c)
      for (int k = 0; k < 3; ++k)
        corners[c][k] = box.center[k] + ((c & 1) ? half[0][k] : -half[0][k]) + ((c & 2) ? half[1][k] : -half[1][k]) +
                        ((c & 4) ? half[2][k] : -half[2][k]);
    float* p = &positions[static_cast<size_t>(vertex_count) * 3];
    uint8_t* q = &colours[static_cast<size_t>(vertex_count) * 4];
    for (int f = 0; f < 6; ++f) {
      if (eye != nullptr) {
        // Face f lies in the plane through centre + sign * half[f / 2] with outward normal
        // sign * axes[f / 2].
        const float sign = (f & 1) ? -1.0f : 1.0f;
        float side = 0;
        for (int k = 0; k < 3; ++k) side += ((*eye)[k] - box.center[k] - sign * half[f / 2][k]) * sign * axes[f / 2][k];
        if (side <= 0) continue;
      }
      // The axes are unit vectors, so their dot with the light is the Lambert cosine.
      const float cosine = Dot(axes[f / 2], light);
      const Vec3 shown = Shade(box.rgb, (f & 1) ? -cosine : cosine);
      const uint8_t rgba[4] = {ToByte(shown[0]), ToByte(shown[1]), ToByte(shown[2]), 255};
      for (const int c : kFaceCorners[f]) {
        std::copy(corners[c], corners[c] + 3, p);
        std::copy(rgba, rgba + 4, q);
        p += 3;
        q += 4;
      }
      vertex_count += 4;
    }
  }

  void Draw(const Mat4& projection, const Mat4& view) {
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(projection.data());
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixf(view.data());
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (vertex_count == 0) return;
    glVertexPointer(3, GL_FLOAT, 0, positions.data());
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, colours.data());
    glDrawArrays(GL_QUADS, 0, vertex_count);
  }

  void CopyOut(std::span<uint8_t> out) {
    glFinish();
    // RGBA -> RGB by whole 4-byte words, each overlapping the next pixel's first byte
    // (rewritten by the next word); the last pixel by its three bytes. A tenth of a frame's
    // instructions byte by byte, a third of that so.
    const uint8_t* src = framebuffer.data();
    uint8_t* dst = out.data();
    const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
    for (size_t i = 0; i + 1 < pixels; ++i) {
      std::memcpy(dst, src, 4);
      src += 4;
      dst += 3;
    }
    std::memcpy(dst, src, 3);
  }
};

Result<std::unique_ptr<Renderer>> Renderer::Create(int height, int width) {
  if (height < 1 || height > kMaxSide)
    return InvalidArgument("renderer height " + std::to_string(height) + " is outside [1, " + std::to_string(kMaxSide) + "]");
  if (width < 1 || width > kMaxSide)
    return InvalidArgument("renderer width " + std::to_string(width) + " is outside [1, " + std::to_string(kMaxSide) + "]");
  PinLlvmpipeToCallingThread();
  auto state = std::make_unique<State>();
  state->height = height;
  state->width = width;
  state->framebuffer.resize(static_cast<size_t>(height) * static_cast<size_t>(width) * 4);
  state->context = OSMesaCreateContextExt(OSMESA_RGBA, /*depthBits=*/24, /*stencilBits=*/0, /*accumBits=*/0, nullptr);
  if (state->context == nullptr) return Unavailable("OSMesaCreateContextExt failed (is libOSMesa's llvmpipe usable?)");
  if (!OSMesaMakeCurrent(state->context, state->framebuffer.data(), GL_UNSIGNED_BYTE, width, height))
    return Unavailable("OSMesaMakeCurrent failed for a " + std::to_string(height) + "x" + std::to_string(width) + " buffer");
  // Row 0 of the buffer is the top of the image, as the observation wants it.
  OSMesaPixelStore(OSMESA_Y_UP, 0);
  glViewport(0, 0, width, height);
  glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glDisable(GL_LIGHTING);  // shading is computed per face on the CPU (ShadedColour)
  glDisable(GL_DITHER);
  glShadeModel(GL_FLAT);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    return Internal("GL error " + std::to_string(e) + " while setting up the renderer");
  // Left unbound: the env's own thread (an actor's env thread, say) binds it at each Render,
  // and a context is current in one thread at a time.
  OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  return std::unique_ptr<Renderer>(new Renderer(std::move(state)));
}

Renderer::Renderer(std::unique_ptr<State> state) : state_(std::move(state)) {}
Renderer::~Renderer() = default;

int Renderer::height() const { return state_->height; }
int Renderer::width() const { return state_->width; }

void Renderer::Render(const Scene& scene, std::span<uint8_t> out) {
  State& s = *state_;
  SSC_CHECK_EQ(out.size(), static_cast<size_t>(s.height) * static_cast<size_t>(s.width) * 3);
  const Camera& c = scene.camera;
  SSC_CHECK(c.vertical_fov_degrees > 0.0f && c.vertical_fov_degrees < 180.0f);
  SSC_CHECK(c.near_plane > 0.0f && c.near_plane < c.far_plane);
  s.MakeCurrent();
  const Vec3 forward{std::cos(c.pitch) * std::cos(c.yaw), std::cos(c.pitch) * std::sin(c.yaw), std::sin(c.pitch)};
  // Right from yaw alone (no roll), so looking straight up or down stays well defined.
  const Vec3 right{std::sin(c.yaw), -std::cos(c.yaw), 0.0f};
  const Vec3 up = Cross(right, forward);
  const float aspect = static_cast<float>(s.width) / static_cast<float>(s.height);

  // Boxes whose bounding sphere lies wholly outside the view frustum are left out (GL would
  // clip them to nothing, after transforming their vertices). The planes through the eye make
  // half-angles hx, hy with the view axis; a sphere (x, y, z) in eye axes (z ahead) of radius
  // r is outside the right plane when x cos hx - z sin hx > r.
  const float tan_hy = std::tan(c.vertical_fov_degrees * kPi / 360.0f);
  const float hy = std::atan(tan_hy), hx = std::atan(tan_hy * aspect);
  const float cos_hx = std::cos(hx), sin_hx = std::sin(hx), cos_hy = std::cos(hy), sin_hy = std::sin(hy);
  s.Reserve(scene.boxes.size());
  s.vertex_count = 0;
  for (const Box& b : scene.boxes) {
    const Vec3 d{b.center[0] - c.position[0], b.center[1] - c.position[1], b.center[2] - c.position[2]};
    const float r = std::sqrt(Dot(b.half_extents, b.half_extents));
    const float x = Dot(d, right), y = Dot(d, up), z = Dot(d, forward);
    if (z < c.near_plane - r || z > c.far_plane + r) continue;
    if (std::abs(x) * cos_hx - z * sin_hx > r || std::abs(y) * cos_hy - z * sin_hy > r) continue;
    s.AddBox(b, &c.position);
  }
  s.Draw(Perspective(c.vertical_fov_degrees, aspect, c.near_plane, c.far_plane), View(c.position, right, up, forward));
  s.CopyOut(out);
}

void Renderer::RenderTopDown(const Scene& scene, float x_min, float x_max, float y_min, float y_max,
                             float cut_height, std::span<uint8_t> out) {
  State& s = *state_;
  SSC_CHECK_EQ(out.size(), static_cast<size_t>(s.height) * static_cast<size_t>(s.width) * 3);
  SSC_CHECK_LT(x_min, x_max);
  SSC_CHECK_LT(y_min, y_max);
  s.MakeCurrent();
  s.Reserve(scene.boxes.size() + 1);
  s.vertex_count = 0;
  float z_top = cut_height, z_bottom = cut_height;
  for (const Box& b : scene.boxes) {
    // The box's lowest point: its centre less the z-extent of its rotated half extents.
    const auto axes = Axes(b.rotation);
    float dz = 0;
    for (int a = 0; a < 3; ++a) dz += std::abs(axes[a][2]) * b.half_extents[a];
    if (b.center[2] - dz > cut_height) continue;
    z_top = std::max(z_top, b.center[2] + dz);
    z_bottom = std::min(z_bottom, b.center[2] - dz);
    s.AddBox(b);
  }
  // The camera marker: a flat white arrowhead above everything, pointing along the heading,
  // 8% of the area's larger side long.
  const Camera& c = scene.camera;
  const float len = 0.08f * std::max(x_max - x_min, y_max - y_min);
  const float z = z_top + 1.0f;
  const Vec3 head{std::cos(c.yaw), std::sin(c.yaw), 0}, side{-std::sin(c.yaw), std::cos(c.yaw), 0};
  const Vec3 p = c.position;
  const Vec3 quad[4] = {
      {p[0] - head[0] * len * 0.5f - side[0] * len * 0.6f, p[1] - head[1] * len * 0.5f - side[1] * len * 0.6f, z},
      {p[0] + head[0] * len, p[1] + head[1] * len, z},
      {p[0] + head[0] * len, p[1] + head[1] * len, z},
      {p[0] - head[0] * len * 0.5f + side[0] * len * 0.6f, p[1] - head[1] * len * 0.5f + side[1] * len * 0.6f, z},
  };
  for (const Vec3& v : quad) {
    float* dst = &s.positions[static_cast<size_t>(s.vertex_count) * 3];
    std::copy(v.begin(), v.end(), dst);
    std::fill_n(&s.colours[static_cast<size_t>(s.vertex_count) * 4], 4, uint8_t{255});
    ++s.vertex_count;
  }
  // Looking straight down: right is +x, up is +y, so north is at the top of the image.
  const Vec3 eye{0, 0, z + 1.0f};
  const Mat4 view = View(eye, {1, 0, 0}, {0, 1, 0}, {0, 0, -1});
  s.Draw(Orthographic(x_min, x_max, y_min, y_max, 0.5f, eye[2] - z_bottom + 1.0f), view);
  s.CopyOut(out);
}

}  // namespace ssc::env::room3d
