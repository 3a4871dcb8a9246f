#include "render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "common/error.h"
#include "render/meshes.h"
#include "render/mission_log.h"

namespace tstsim::render {
namespace {

namespace fs = std::filesystem;

fs::path out_dir() {
  const fs::path d = fs::path(TSTSIM_BINARY_DIR) / "render-test-out";
  fs::create_directories(d);
  return d;
}

// A fixed tiny scene on flat ground: a red helicopter hovering 30 m up, a yellow one further
// away, a depot, a survivor, a carrier with a box in it, seen from a fixed camera.
Timeline tiny_scene() {
  Timeline tl;
  tl.append(nlohmann::json::parse(R"({"t_ns":0,"type":"header","format":"tstsim-mission/1",
      "scenario":"tiny","places":[{"name":"depot","kind":"depot","pos":[20,60,0]},
      {"name":"S1","kind":"survivor","pos":[80,70,0]}],
      "areas":[{"name":"A1","polygon":[[60,40],[90,40],[90,60],[60,60]]}],
      "platforms":[{"name":"P1","color":[1,0,0]},{"name":"P2","color":[1,0.9,0]}],
      "boxes":[{"name":"B1"}],"carriers":[{"name":"C1","slots":4}]})"),
            "tiny:1", "");
  tl.append(nlohmann::json::parse(
                R"({"t_ns":0,"type":"pose","platform":"P1","pos":[50,50,30],"quat":[1,0,0,0]})"),
            "tiny:2", "");
  tl.append(
      nlohmann::json::parse(
          R"({"t_ns":0,"type":"pose","platform":"P2","pos":[75,90,20],"quat":[0.7071,0,0,0.7071]})"),
      "tiny:3", "");
  tl.append(
      nlohmann::json::parse(
          R"({"t_ns":0,"type":"carrier_pose","carrier":"C1","pos":[35,55,0.6],"attached_to":null})"),
      "tiny:4", "");
  tl.append(nlohmann::json::parse(
                R"({"t_ns":0,"type":"custody","box":"B1","kind":"slot","where":"C1:0"})"),
            "tiny:5", "");
  tl.append(
      nlohmann::json::parse(R"({"t_ns":1000000000,"type":"event","kind":"info","text":"hello"})"),
      "tiny:6", "");
  return tl;
}

RenderOptions tiny_options(int w, int h) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.hud = false;
  o.labels = false;
  o.min_object_fraction = 0.0;  // true scale: the pixel test knows where the fuselage is
  o.camera.mode = CameraMode::kScripted;
  CameraKey k;
  k.u = 0.0;
  k.eye = {50.0, 22.0, 38.0};
  k.target = {50.0, 50.0, 30.0};
  o.camera.keys = {k};
  return o;
}

TEST(Renderer, HelicopterPixelHasItsColourAndSkyIsSky) {
  const Timeline tl = tiny_scene();
  SceneRenderer r(tl, scene_terrain(tl), tiny_options(320, 240));
  r.render(0, 0.0);
  const Image img = r.read_image();
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  const auto px = r.project({50.0, 50.0, 30.0}, 0);
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x(), 160.0, 1.0);  // the camera looks straight at it
  const std::uint8_t* c = img.pixel(static_cast<int>(px->x()), static_cast<int>(px->y()));
  EXPECT_GT(c[0], 110) << "fuselage should be red-lit";
  EXPECT_LT(c[1], 50);
  EXPECT_LT(c[2], 50);
  // The top row looks above the horizon: the clear colour exactly.
  const std::uint8_t* sky = img.pixel(160, 0);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(sky[i], std::lround(SceneRenderer::kSky[i] * 255.f), 1) << "channel " << i;
  // Bottom centre is the ground (not sky).
  const std::uint8_t* ground = img.pixel(160, 239);
  EXPECT_GT(std::abs(ground[2] - sky[2]), 40);
}

TEST(Renderer, SameTimeAndOptionsGiveIdenticalFrames) {
  const Timeline tl = tiny_scene();
  RenderOptions o = tiny_options(160, 120);
  o.hud = true;
  o.labels = true;
  SceneRenderer r(tl, scene_terrain(tl), o);
  r.render(0, 0.25);
  const Image a = r.read_image();
  r.render(0, 1.0);  // a different frame in between (rotors moved)
  const Image between = r.read_image();
  r.render(0, 0.25);
  const Image b = r.read_image();
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_NE(a.rgb, between.rgb);
  SceneRenderer r2(tl, scene_terrain(tl), o);
  r2.render(0, 0.25);
  EXPECT_EQ(r2.read_image().rgb, a.rgb);
}

// Golden image of the fixed scene with the HUD on. Regenerate with TSTSIM_UPDATE_GOLDEN=1 after
// an intended change, then look at the image before committing it.
TEST(Renderer, FixedSceneMatchesGoldenImage) {
  const Timeline tl = tiny_scene();
  RenderOptions o = tiny_options(160, 120);
  o.hud = true;
  o.labels = true;
  SceneRenderer r(tl, scene_terrain(tl), o);
  r.render(1'000'000'000, 0.5);
  const Image actual = r.read_image();
  const fs::path golden =
      fs::path(TSTSIM_SOURCE_DIR) / "tests/render/data/golden_scene_160x120.png";
  if (std::getenv("TSTSIM_UPDATE_GOLDEN") != nullptr) write_png(golden.string(), actual);
  ASSERT_TRUE(fs::exists(golden)) << golden;
  const Image expected = read_png(golden.string());
  ASSERT_EQ(expected.width, actual.width);
  ASSERT_EQ(expected.height, actual.height);
  double sum = 0.0;
  int far_off = 0;
  for (std::size_t i = 0; i < actual.rgb.size(); ++i) {
    const int d = std::abs(int(actual.rgb[i]) - int(expected.rgb[i]));
    sum += d;
    if (d > 48) ++far_off;
  }
  const double mean = sum / static_cast<double>(actual.rgb.size());
  if (mean > 1.5 || far_off > static_cast<int>(actual.rgb.size() / 200))
    write_png((out_dir() / "golden_scene_actual.png").string(), actual);
  EXPECT_LT(mean, 1.5) << "see render-test-out/golden_scene_actual.png";
  EXPECT_LE(far_off, static_cast<int>(actual.rgb.size() / 200));
}

TEST(Renderer, HelicopterModelHasSeparateSpinningRotors) {
  const HelicopterModel m = load_default_helicopter_model();
  EXPECT_GT(m.body.triangle_count(), 300u);
  EXPECT_GT(m.main_rotor.triangle_count(), 20u);
  EXPECT_GT(m.tail_rotor.triangle_count(), 10u);
  EXPECT_LT(m.body.triangle_count() + m.main_rotor.triangle_count() + m.tail_rotor.triangle_count(),
            2000u);
  // The main rotor spins about the mast above the fuselage; the tail rotor sits at the tail.
  EXPECT_NEAR(m.main_pivot.x(), 0.5f, 0.1f);
  EXPECT_GT(m.main_pivot.z(), 1.2f);
  EXPECT_LT(m.tail_pivot.x(), -6.5f);
  const auto [lo, hi] = m.main_rotor.bounds();
  EXPECT_GT(hi.x() - lo.x(), 10.f);  // ~11 m disc
  bool tinted = false;
  for (const Vertex& v : m.body.vertices) tinted |= v.tint > 0.5f;
  EXPECT_TRUE(tinted) << "the fuselage takes the platform colour";
}

TEST(Renderer, OptionsAreValidated) {
  EXPECT_EQ(parse_size("1280x720"), (std::pair<int, int>(1280, 720)));
  EXPECT_THROW((void)parse_size("1280"), InputError);
  EXPECT_THROW((void)parse_size("1280x"), InputError);
  EXPECT_THROW((void)parse_size("1281x720"), InputError);
  EXPECT_THROW((void)parse_size("8x8"), InputError);
  EXPECT_THROW((void)parse_size("100x100junk"), InputError);
  EXPECT_EQ(parse_camera_spec("chase:P2").platform, "P2");
  EXPECT_EQ(parse_camera_spec("scripted").mode, CameraMode::kScripted);
  EXPECT_THROW((void)parse_camera_spec("orbit"), InputError);
  EXPECT_THROW((void)parse_camera_spec("chase:"), InputError);
  EXPECT_THROW((void)parse_camera_spec("scripted:/nonexistent.json"), InputError);
  const Timeline tl = tiny_scene();
  RenderOptions o = tiny_options(64, 48);
  o.camera = parse_camera_spec("chase:P9");
  EXPECT_THROW(SceneRenderer(tl, scene_terrain(tl), o), InputError);
}

}  // namespace
}  // namespace tstsim::render
