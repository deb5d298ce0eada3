#include "env/room3d/render/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace ssc::env::room3d {
namespace {

constexpr float kPi = 3.14159265358979f;

std::unique_ptr<Renderer> MakeRenderer(int height, int width) {
  auto r = Renderer::Create(height, width);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return std::move(r).value();
}

// Mean colour in [0, 1] of the size x size patch whose top-left pixel is (row, col).
std::array<float, 3> PatchMean(const std::vector<uint8_t>& image, int width, int row, int col, int size) {
  std::array<double, 3> sum{};
  for (int r = row; r < row + size; ++r)
    for (int c = col; c < col + size; ++c)
      for (int k = 0; k < 3; ++k) sum[k] += image[(static_cast<size_t>(r) * width + c) * 3 + k];
  const double n = 255.0 * size * size;
  return {static_cast<float>(sum[0] / n), static_cast<float>(sum[1] / n), static_cast<float>(sum[2] / n)};
}

std::array<float, 3> CentrePatch(const std::vector<uint8_t>& image, int height, int width) {
  return PatchMean(image, width, height / 2 - 4, width / 2 - 4, 8);
}

float L2(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

std::array<float, 4> AboutZ(float angle) { return {0, 0, std::sin(angle / 2), std::cos(angle / 2)}; }

// A camera at (0, 0, 1) with the given heading and pitch, and a box 3 m ahead of it.
Scene BoxAhead(float yaw, float pitch, const std::array<float, 4>& rotation, const std::array<float, 3>& rgb) {
  Scene scene;
  scene.camera.position = {0, 0, 1};
  scene.camera.yaw = yaw;
  scene.camera.pitch = pitch;
  const float d = 3.0f;
  Box box;
  box.center = {d * std::cos(pitch) * std::cos(yaw), d * std::cos(pitch) * std::sin(yaw), 1 + d * std::sin(pitch)};
  box.half_extents = {0.6f, 0.6f, 0.6f};
  box.rotation = rotation;
  box.rgb = rgb;
  scene.boxes.push_back(box);
  return scene;
}

// The colour of the face of `box` that faces the camera most directly: the one whose outward
// normal is most opposed to the viewing direction.
std::array<float, 3> FacingColour(const Box& box, const Camera& camera) {
  const std::array<float, 3> view{std::cos(camera.pitch) * std::cos(camera.yaw),
                                  std::cos(camera.pitch) * std::sin(camera.yaw), std::sin(camera.pitch)};
  const auto normals = FaceNormals(box);
  const auto colours = FaceColours(box);
  int best = 0;
  float best_dot = 2;
  for (int f = 0; f < 6; ++f) {
    const float d = normals[f][0] * view[0] + normals[f][1] * view[1] + normals[f][2] * view[2];
    if (d < best_dot) best_dot = d, best = f;
  }
  return colours[best];
}

// About 40 boxes like the room: floor, ceiling, four walls, furniture and pillows.
Scene RoomLike(float yaw) {
  Scene scene;
  auto add = [&](std::array<float, 3> c, std::array<float, 3> h, std::array<float, 3> rgb, float angle = 0) {
    scene.boxes.push_back(Box{c, h, AboutZ(angle), rgb});
  };
  add({0, 0, -0.05f}, {5, 5, 0.05f}, {0.6f, 0.5f, 0.4f});
  add({0, 0, 3.05f}, {5, 5, 0.05f}, {0.9f, 0.9f, 0.9f});
  add({5.05f, 0, 1.5f}, {0.05f, 5, 1.5f}, {0.2f, 0.6f, 0.9f});
  add({-5.05f, 0, 1.5f}, {0.05f, 5, 1.5f}, {0.9f, 0.6f, 0.2f});
  add({0, 5.05f, 1.5f}, {5, 0.05f, 1.5f}, {0.3f, 0.9f, 0.3f});
  add({0, -5.05f, 1.5f}, {5, 0.05f, 1.5f}, {0.9f, 0.3f, 0.6f});
  for (int i = 0; i < 34; ++i) {
    const float a = 0.37f * static_cast<float>(i);
    const float radius = 1.5f + 0.09f * static_cast<float>(i);
    add({radius * std::cos(a), radius * std::sin(a), 0.2f + 0.04f * static_cast<float>(i % 7)}, {0.2f, 0.15f, 0.2f},
        {std::fmod(0.13f * i, 1.0f), std::fmod(0.31f * i + 0.2f, 1.0f), std::fmod(0.57f * i + 0.4f, 1.0f)}, a);
  }
  scene.camera.position = {0, 0, 1.2f};
  scene.camera.yaw = yaw;
  scene.camera.pitch = -0.2f;
  return scene;
}

TEST(ShadedColourTest, FollowsTheDocumentedFormula) {
  const std::array<float, 3> albedo{0.8f, 0.5f, 0.2f};
  // A face turned away from the light shows the ambient share only.
  const auto away = ShadedColour(albedo, {-kLightDirection[0], -kLightDirection[1], -kLightDirection[2]});
  EXPECT_NEAR(away[0], kAmbient * 0.8f, 1e-6);
  // One facing the light shows its albedo (kAmbient + kDiffuse == 1).
  const auto facing = ShadedColour(albedo, kLightDirection);
  EXPECT_NEAR(facing[0], 0.8f, 1e-6);
  EXPECT_NEAR(facing[2], 0.2f, 1e-6);
  // The normal's length does not matter; in between the Lambert cosine does.
  const auto up = ShadedColour(albedo, {0, 0, 5});
  const float cos_up = kLightDirection[2] / std::sqrt(kLightDirection[0] * kLightDirection[0] +
                                                      kLightDirection[1] * kLightDirection[1] +
                                                      kLightDirection[2] * kLightDirection[2]);
  EXPECT_NEAR(up[1], 0.5f * (kAmbient + kDiffuse * cos_up), 1e-6);
  // The axis faces differ, so a box shows several shades of its colour.
  const auto colours = FaceColours(Box{{0, 0, 0}, {1, 1, 1}, {0, 0, 0, 1}, albedo});
  EXPECT_GT(colours[4][0], colours[0][0]);  // +z brighter than +x
  EXPECT_GT(colours[0][0], colours[2][0]);  // +x brighter than +y
  EXPECT_GT(colours[2][0], colours[1][0]);  // +y brighter than -x (ambient only)
}

TEST(ShadedColourTest, FaceNormalsFollowTheRotation) {
  const auto n = FaceNormals(Box{{0, 0, 0}, {1, 1, 1}, AboutZ(kPi / 2), {1, 1, 1}});
  EXPECT_NEAR(n[0][1], 1.0f, 1e-6);   // local +x now points along world +y
  EXPECT_NEAR(n[2][0], -1.0f, 1e-6);  // local +y along world -x
  EXPECT_NEAR(n[4][2], 1.0f, 1e-6);   // +z unchanged
}

TEST(Room3dRenderTest, CentrePatchShowsTheShadedColourOfTheBoxAhead) {
  const int h = 72, w = 96;
  auto renderer = MakeRenderer(h, w);
  std::vector<uint8_t> image(h * w * 3);
  struct Case {
    float yaw, pitch, box_angle;
  };
  // Each axis face in turn (the camera looking along +x, -x, +y, -y, down, up), then rotated
  // boxes whose facing side is lit at other angles.
  const Case cases[] = {{0, 0, 0},         {kPi, 0, 0},   {kPi / 2, 0, 0}, {-kPi / 2, 0, 0},
                        {0, -kPi / 2, 0},  {0, kPi / 2, 0}, {kPi, 0, 0.5f}, {-kPi / 2, 0, -0.6f},
                        {kPi / 4, -0.3f, 0.2f}};
  const std::array<float, 3> albedo{0.9f, 0.35f, 0.6f};
  std::vector<std::array<float, 3>> seen;
  for (const Case& c : cases) {
    const Scene scene = BoxAhead(c.yaw, c.pitch, AboutZ(c.box_angle), albedo);
    renderer->Render(scene, image);
    const auto expected = FacingColour(scene.boxes[0], scene.camera);
    const auto got = CentrePatch(image, h, w);
    // One face fills the patch: its flat colour, rounded to 8 bits.
    EXPECT_LT(L2(got, expected), std::sqrt(3.0f) / 255.0f)
        << "yaw " << c.yaw << " pitch " << c.pitch << ": got " << got[0] << "," << got[1] << "," << got[2]
        << " expected " << expected[0] << "," << expected[1] << "," << expected[2];
    seen.push_back(got);
  }
  // Shading makes the faces differ well beyond the goal tolerance (L2 0.1) for some pairs.
  float widest = 0;
  for (const auto& a : seen)
    for (const auto& b : seen) widest = std::max(widest, L2(a, b));
  EXPECT_GT(widest, 0.3f);
}

TEST(Room3dRenderTest, ABoxBehindTheCameraIsNotSeen) {
  const int h = 72, w = 96;
  auto renderer = MakeRenderer(h, w);
  std::vector<uint8_t> image(h * w * 3, 7);
  Scene scene = BoxAhead(0, 0, {0, 0, 0, 1}, {1, 1, 1});
  scene.camera.yaw = kPi;  // the box is now 3 m behind
  renderer->Render(scene, image);
  for (size_t i = 0; i < image.size(); ++i) ASSERT_EQ(image[i], 0) << "byte " << i;
  // Turned back, the camera sees it (the view is not simply empty).
  scene.camera.yaw = 0;
  renderer->Render(scene, image);
  EXPECT_GT(CentrePatch(image, h, w)[0], 0.3f);
}

TEST(Room3dRenderTest, ABoxCentredOutOfViewButReachingIntoItIsDrawn) {
  // Boxes outside the view are skipped by their bounding sphere; a long one whose centre is
  // well outside the field of view (53 degrees left of the axis; the half-width is 38) but
  // which crosses the view's centre must still be drawn, as must a wall around the camera.
  const int h = 72, w = 96;
  auto renderer = MakeRenderer(h, w);
  std::vector<uint8_t> image(h * w * 3);
  Scene scene;
  scene.camera.position = {0, 0, 1};
  scene.boxes.push_back(Box{{3, 4, 1}, {0.2f, 4.5f, 0.2f}, {0, 0, 0, 1}, {0.9f, 0.8f, 0.1f}});
  renderer->Render(scene, image);
  EXPECT_LT(L2(CentrePatch(image, h, w), FacingColour(scene.boxes[0], scene.camera)), 0.01f);
  scene.boxes[0] = Box{{-4, 0, 0}, {5, 5, 0.02f}, {0, 0, 0, 1}, {0.3f, 0.3f, 0.9f}};  // a floor, centre behind
  scene.camera.pitch = -1.2f;
  renderer->Render(scene, image);
  EXPECT_LT(L2(CentrePatch(image, h, w), ShadedColour({0.3f, 0.3f, 0.9f}, {0, 0, 1})), 0.01f);
}

TEST(Room3dRenderTest, RowZeroIsTheTopAndColumnZeroTheLeft) {
  const int h = 72, w = 96;
  auto renderer = MakeRenderer(h, w);
  std::vector<uint8_t> image(h * w * 3);
  // Looking along +x: a red box high up, a green one to the left (+y), nothing elsewhere.
  Scene scene;
  scene.camera.position = {0, 0, 1};
  scene.boxes.push_back(Box{{3, 0, 2.2f}, {0.1f, 0.4f, 0.4f}, {0, 0, 0, 1}, {1, 0, 0}});
  scene.boxes.push_back(Box{{3, 2.2f, 1}, {0.1f, 0.4f, 0.4f}, {0, 0, 0, 1}, {0, 1, 0}});
  renderer->Render(scene, image);
  double top_red = 0, bottom_red = 0, left_green = 0, right_green = 0;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const uint8_t* p = &image[(static_cast<size_t>(r) * w + c) * 3];
      (r < h / 2 ? top_red : bottom_red) += p[0];
      (c < w / 2 ? left_green : right_green) += p[1];
    }
  EXPECT_GT(top_red, 0);
  EXPECT_EQ(bottom_red, 0);
  EXPECT_GT(left_green, 0);
  EXPECT_EQ(right_green, 0);
}

TEST(Room3dRenderTest, SameSceneGivesTheSameBytes) {
  const int h = 72, w = 96;
  auto a = MakeRenderer(h, w);
  auto b = MakeRenderer(h, w);
  std::vector<uint8_t> first(h * w * 3), again(h * w * 3), other(h * w * 3), from_b(h * w * 3);
  const Scene scene = RoomLike(0.7f);
  a->Render(scene, first);
  a->Render(RoomLike(2.0f), other);  // a different view in between
  b->Render(scene, from_b);          // another context in the same thread
  a->Render(scene, again);
  EXPECT_EQ(first, again);
  EXPECT_EQ(first, from_b);
  EXPECT_NE(first, other);
  // The room-like view is not a blank image: several distinct colours are in it.
  std::vector<uint32_t> colours;
  for (size_t i = 0; i < first.size(); i += 3)
    colours.push_back(first[i] << 16 | first[i + 1] << 8 | first[i + 2]);
  std::sort(colours.begin(), colours.end());
  EXPECT_GT(std::unique(colours.begin(), colours.end()) - colours.begin(), 10);
}

TEST(Room3dRenderTest, RenderersMadeInOneThreadRenderInOthersAtOnce) {
  // The actor's layout: envs created by the main thread, each stepped by its own thread.
  const int h = 72, w = 96;
  std::vector<uint8_t> reference(h * w * 3);
  MakeRenderer(h, w)->Render(RoomLike(1.3f), reference);
  std::vector<std::unique_ptr<Renderer>> renderers;
  for (int t = 0; t < 3; ++t) renderers.push_back(MakeRenderer(h, w));
  std::vector<std::vector<uint8_t>> images(3, std::vector<uint8_t>(h * w * 3));
  std::vector<int> mismatches(3, 0);
  {
    std::vector<std::jthread> threads;
    for (int t = 0; t < 3; ++t)
      threads.emplace_back([&, t] {
        for (int i = 0; i < 20; ++i) {
          renderers[t]->Render(RoomLike(1.3f), images[t]);
          mismatches[t] += images[t] != reference;
          renderers[t]->Render(RoomLike(0.1f * i), images[t]);
        }
      });
  }
  for (int t = 0; t < 3; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
  // And back on this thread, after the others used them.
  renderers[0]->Render(RoomLike(1.3f), images[0]);
  EXPECT_EQ(images[0], reference);
}

TEST(Room3dRenderTest, ResolutionIsHonoured) {
  for (const auto& [h, w] : {std::pair{72, 96}, std::pair{24, 32}}) {
    auto renderer = MakeRenderer(h, w);
    EXPECT_EQ(renderer->height(), h);
    EXPECT_EQ(renderer->width(), w);
    std::vector<uint8_t> image(static_cast<size_t>(h) * w * 3);
    const Scene scene = BoxAhead(kPi, 0, {0, 0, 0, 1}, {0.2f, 0.7f, 0.9f});
    renderer->Render(scene, image);
    EXPECT_LT(L2(CentrePatch(image, h, w), FacingColour(scene.boxes[0], scene.camera)), 0.01f) << h << "x" << w;
    // The box (1.2 m wide at 3 m, 60 degrees vertical field) spans the same share of rows.
    int rows_with_box = 0;
    for (int r = 0; r < h; ++r) rows_with_box += image[(static_cast<size_t>(r) * w + w / 2) * 3 + 2] != 0;
    const float expected = 0.6f / (3.0f - 0.6f) / std::tan(kPi / 6);  // half height / distance / tan(fov/2)
    EXPECT_NEAR(static_cast<float>(rows_with_box) / h, expected, 2.0f / h) << h << "x" << w;
  }
}

TEST(Room3dRenderTest, BadSizeIsAnErrorNamingIt) {
  auto zero = Renderer::Create(0, 96);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.status().message().find("height"), std::string::npos) << zero.status().message();
  auto negative = Renderer::Create(72, -4);
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(negative.status().message().find("width"), std::string::npos) << negative.status().message();
  EXPECT_FALSE(Renderer::Create(72, 100000).ok());
}

TEST(Room3dRenderTest, TopDownCutsTheCeilingAndMarksTheCamera) {
  const int h = 64, w = 64;
  auto renderer = MakeRenderer(h, w);
  std::vector<uint8_t> image(h * w * 3);
  Scene scene;
  scene.boxes.push_back(Box{{0, 0, -0.05f}, {4, 4, 0.05f}, {0, 0, 0, 1}, {0, 0, 1}});     // floor, blue
  scene.boxes.push_back(Box{{0, 0, 3.05f}, {4, 4, 0.05f}, {0, 0, 0, 1}, {1, 1, 0}});      // ceiling
  scene.boxes.push_back(Box{{-3, 3, 0.5f}, {0.5f, 0.5f, 0.5f}, {0, 0, 0, 1}, {1, 0, 0}});  // north-west
  scene.camera.position = {2, -2, 1.5f};
  renderer->RenderTopDown(scene, -4, 4, -4, 4, /*cut_height=*/2.5f, image);
  auto pixel = [&](float x, float y) {
    const int c = static_cast<int>((x + 4) / 8 * w), r = static_cast<int>((4 - y) / 8 * h);
    return PatchMean(image, w, r, c, 1);
  };
  const auto floor_top = ShadedColour({0, 0, 1}, {0, 0, 1});
  const auto red_top = ShadedColour({1, 0, 0}, {0, 0, 1});
  EXPECT_LT(L2(pixel(0, 1), floor_top), 0.01f);  // the floor, not the ceiling
  EXPECT_LT(L2(pixel(-3, 3), red_top), 0.01f);   // north-west is the top left
  EXPECT_LT(L2(pixel(2, -2), {1, 1, 1}), 0.01f);  // the marker
  // The marker points along the heading: ahead of the camera is white, behind is floor.
  scene.camera.yaw = kPi / 2;
  renderer->RenderTopDown(scene, -4, 4, -4, 4, 2.5f, image);
  EXPECT_LT(L2(pixel(2, -2 + 0.25f), {1, 1, 1}), 0.01f);
  EXPECT_LT(L2(pixel(2, -2 - 0.5f), floor_top), 0.01f);
}

TEST(Room3dRenderTest, RendersOnTheCallingThreadOnly) {
  // llvmpipe would start one rasteriser thread per core (named llvmpipe-N) and as many for
  // compute unless LP_NUM_THREADS=0 reaches it before the first context; whichever test runs
  // first, no thread but this one may render. Mesa's on-disk shader cache writes from its own
  // threads (named <process>:disk$N; idle once the shaders are compiled), which the renderer
  // keeps: a new context then costs ~40 ms instead of ~200 ms of shader compilation.
  auto thread_names = [] {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator("/proc/self/task")) {
      std::ifstream comm(e.path() / "comm");
      std::string name;
      std::getline(comm, name);
      names.push_back(name);
    }
    return names;
  };
  auto renderer = MakeRenderer(72, 96);
  std::vector<uint8_t> image(72 * 96 * 3);
  for (int i = 0; i < 3; ++i) renderer->Render(RoomLike(0.3f * i), image);
  auto second = MakeRenderer(24, 32);
  std::vector<uint8_t> small(24 * 32 * 3);
  second->Render(RoomLike(1.0f), small);
  const auto names = thread_names();
  std::string listed;
  int others = 0;
  for (const auto& n : names) {
    listed += " '" + n + "'";
    others += n.find("disk$") == std::string::npos;
  }
  EXPECT_EQ(others, 1) << "threads:" << listed;
  ASSERT_NE(std::getenv("LP_NUM_THREADS"), nullptr);
  EXPECT_STREQ(std::getenv("LP_NUM_THREADS"), "0");
}

}  // namespace
}  // namespace ssc::env::room3d
