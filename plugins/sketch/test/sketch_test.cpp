// Shows that sketch draws scenes where an independent pinhole projection says they are (the cup's
// image region, the stereo disparity), shades faces by Lambert's law, resolves occlusion
// independently of primitive order, clips at the near plane, and that its seeded noise is
// reproducible and has the configured statistics, through the real plugin .so.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/renderer.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/simulator.hpp"

namespace skillab {
namespace {

using Eigen::Vector3d;

std::shared_ptr<Renderer> make_renderer(PluginLoader& loader, const std::string& yaml,
                                        std::uint64_t seed = 1) {
  const ConfigNode cfg = yaml.empty() ? ConfigNode::map() : ConfigNode::parse(yaml, "t.yaml");
  PluginArgs a;
  a.config = &cfg;
  a.section = "renderer";
  a.seed = seed;
  return loader.create<Renderer>("sketch", a);
}

Primitive cylinder(const Vector3d& c, double r, double hh, float shade) {
  Primitive p;
  p.shape = Primitive::Shape::Cylinder;
  p.position = c;
  p.size = Vector3d(r, r, hh);
  p.shade = shade;
  p.name = "cup";
  return p;
}

Primitive box(const Vector3d& c, const Vector3d& half, float shade, const char* name) {
  Primitive p;
  p.shape = Primitive::Shape::Box;
  p.position = c;
  p.size = half;
  p.shade = shade;
  p.name = name;
  return p;
}

Camera camera(const char* name, const Vector3d& pos, const Vector3d& target, double fov = 50) {
  Camera c;
  c.name = name;
  c.position = pos;
  c.target = target;
  c.up = Vector3d::UnitZ();
  c.fov_y_deg = fov;
  return c;
}

// The test's own pinhole model: pixel coordinates (x right, y down, pixel centres at +0.5).
Eigen::Vector2d project(const Camera& c, const Vector3d& p, int W, int H) {
  const Vector3d f = (c.target - c.position).normalized();
  const Vector3d r = f.cross(c.up).normalized();
  const Vector3d u = r.cross(f);
  const Vector3d d = p - c.position;
  const double focal = 0.5 * H / std::tan(0.5 * c.fov_y_deg * std::numbers::pi / 180.0);
  return {0.5 * W + focal * d.dot(r) / d.dot(f), 0.5 * H - focal * d.dot(u) / d.dot(f)};
}

struct Box2 {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  double cx = 0, cy = 0;
  int count = 0;
};

// Bounding box and centroid of pixels where two images differ.
Box2 diff_region(const float* a, const float* b, int W, int H) {
  Box2 r;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (std::fabs(a[y * W + x] - b[y * W + x]) > 1e-6f) {
        r.x0 = std::min(r.x0, double(x));
        r.x1 = std::max(r.x1, double(x + 1));
        r.y0 = std::min(r.y0, double(y));
        r.y1 = std::max(r.y1, double(y + 1));
        r.cx += x + 0.5;
        r.cy += y + 0.5;
        ++r.count;
      }
  if (r.count) {
    r.cx /= r.count;
    r.cy /= r.count;
  }
  return r;
}

// Projected bounding box of densely sampled points of a cylinder's surface.
Box2 expected_region(const Camera& c, const Vector3d& centre, double radius, double hh, int W,
                     int H) {
  Box2 r;
  for (int i = 0; i < 360; ++i)
    for (int k = 0; k <= 20; ++k) {
      const double a = 2 * std::numbers::pi * i / 360;
      const Vector3d p =
          centre + Vector3d(radius * std::cos(a), radius * std::sin(a), hh * (k / 10.0 - 1.0));
      const Eigen::Vector2d q = project(c, p, W, H);
      r.x0 = std::min(r.x0, q.x());
      r.x1 = std::max(r.x1, q.x());
      r.y0 = std::min(r.y0, q.y());
      r.y1 = std::max(r.y1, q.y());
    }
  return r;
}

SceneView table_scene(bool with_cup, const Vector3d& cup_at) {
  SceneView s;
  s.primitives.push_back(box({0, 0.3, -0.02}, {0.45, 0.3, 0.02}, 0.45f, "table"));
  if (with_cup) s.primitives.push_back(cylinder(cup_at, 0.03, 0.05, 0.9f));
  s.cameras.push_back(camera("left_eye", {-0.034, -0.10, 0.40}, {0, 0.30, 0}));
  s.cameras.push_back(camera("right_eye", {0.034, -0.10, 0.40}, {0, 0.30, 0}));
  s.background = 0.2f;
  return s;
}

// The cup is drawn exactly where the pinhole projection of its surface falls, in both eyes, and the
// eyes' views of it are offset by the projection's disparity.
TEST(Sketch, CupInExpectedRegion) {
  PluginLoader loader;
  auto r = make_renderer(loader, "noise_stddev: 0");
  const int W = 100, H = 75;
  const Vector3d cup(-0.15, 0.30, 0.05);
  Eigen::VectorXf with(r->spec().size()), without(r->spec().size());
  const SceneView s = table_scene(true, cup);
  r->render(s, with);
  r->render(table_scene(false, cup), without);
  double centre_x[2];
  for (int k = 0; k < 2; ++k) {
    const Box2 got = diff_region(with.data() + k * W * H, without.data() + k * W * H, W, H);
    const Box2 want =
        expected_region(s.cameras[static_cast<std::size_t>(k)], cup, 0.03, 0.05, W, H);
    ASSERT_GT(got.count, 20);
    EXPECT_NEAR(got.x0, want.x0, 1.0);
    EXPECT_NEAR(got.x1, want.x1, 1.0);
    EXPECT_NEAR(got.y0, want.y0, 1.0);
    EXPECT_NEAR(got.y1, want.y1, 1.0);
    centre_x[k] = got.cx;
    const Eigen::Vector2d c = project(s.cameras[static_cast<std::size_t>(k)], cup, W, H);
    EXPECT_NEAR(got.cx, c.x(), 1.0);
    EXPECT_NEAR(got.cy, c.y(), 1.5);
  }
  const double want_disp =
      project(s.cameras[0], cup, W, H).x() - project(s.cameras[1], cup, W, H).x();
  EXPECT_NEAR(centre_x[0] - centre_x[1], want_disp, 0.5);
}

// Parallel eyes 6.8 cm apart see a cup at depth Z shifted by f b / Z pixels.
TEST(Sketch, StereoDisparity) {
  PluginLoader loader;
  auto r = make_renderer(loader, "noise_stddev: 0");
  const int W = 100, H = 75;
  SceneView s;
  s.background = 0.0f;
  const double Z = 0.5, b = 0.068;
  s.primitives.push_back(cylinder({0.0, 0.2, 0.05}, 0.03, 0.05, 0.9f));
  s.cameras.push_back(camera("left_eye", {-b / 2, 0.2 - Z, 0.05}, {-b / 2, 1.0, 0.05}));
  s.cameras.push_back(camera("right_eye", {b / 2, 0.2 - Z, 0.05}, {b / 2, 1.0, 0.05}));
  Eigen::VectorXf img(r->spec().size());
  r->render(s, img);
  const std::vector<float> black(static_cast<std::size_t>(W * H), 0.0f);
  const Box2 left = diff_region(img.data(), black.data(), W, H);
  const Box2 right = diff_region(img.data() + W * H, black.data(), W, H);
  const double f = 0.5 * H / std::tan(25.0 * std::numbers::pi / 180.0);
  ASSERT_GT(left.count, 50);
  EXPECT_NEAR(left.count, right.count, 0.05 * left.count);  // mirror images of each other
  EXPECT_NEAR(left.cx - right.cx, f * b / Z, 0.5);          // about 10.9 px
  EXPECT_NEAR(left.cy, right.cy, 1e-9);
}

// A face's gray level is shade × (ambient + diffuse max(0, −n·l)): the top of a box seen from
// above, lit from above at an angle, and its shadowed side.
TEST(Sketch, LambertShading) {
  PluginLoader loader;
  auto r = make_renderer(
      loader, "noise_stddev: 0\nambient: 0.3\ndiffuse: 0.7\nwidth: 40\nheight: 30\ncameras: 1");
  SceneView s;
  s.light_direction = Vector3d(-0.3, -0.2, -1.0);
  s.primitives.push_back(box({0, 0, 0}, {0.2, 0.2, 0.05}, 0.8f, "slab"));
  s.cameras.push_back(camera("top", {0, -0.01, 1.0}, {0, 0, 0}, 30));
  Eigen::VectorXf img(r->spec().size());
  r->render(s, img);
  const double lambert = 1.0 / s.light_direction.norm();
  EXPECT_NEAR(img[15 * 40 + 20], 0.8 * (0.3 + 0.7 * lambert), 1e-6);
  // Seen from the east, low: the east side (normal +x) gets -n·l = 0.3/|l|.
  SceneView side = s;
  side.cameras[0] = camera("east", {1.0, 0, 0.0}, {0, 0, 0}, 30);
  r->render(side, img);
  EXPECT_NEAR(img[15 * 40 + 20], 0.8 * (0.3 + 0.7 * 0.3 * lambert), 1e-6);
}

// Occlusion follows depth, not the order of the primitives: a cup listed before the table it stands
// on is still drawn, and the image is the same either way.
TEST(Sketch, OcclusionIndependentOfOrder) {
  PluginLoader loader;
  auto r = make_renderer(loader, "noise_stddev: 0");
  SceneView a = table_scene(true, {-0.15, 0.3, 0.05});
  SceneView b = a;
  std::swap(b.primitives[0], b.primitives[1]);
  Eigen::VectorXf ia(r->spec().size()), ib(r->spec().size()), bare(r->spec().size());
  r->render(a, ia);
  r->render(b, ib);
  r->render(table_scene(false, {}), bare);
  EXPECT_EQ(ia, ib);
  EXPECT_GT(diff_region(ib.data(), bare.data(), 100, 75).count, 20);
}

// A floor that extends behind the camera is clipped at the near plane, not dropped or wrapped: the
// bottom of the image shows the floor, the top the background.
TEST(Sketch, NearPlaneClipping) {
  PluginLoader loader;
  auto r = make_renderer(loader, "noise_stddev: 0\ncameras: 1");
  SceneView s;
  s.background = 0.0f;
  s.light_direction = Vector3d(0, 0, -1);
  s.primitives.push_back(box({0, 0, -0.01}, {5, 5, 0.01}, 0.5f, "floor"));
  s.cameras.push_back(camera("eye", {0, 0, 0.3}, {0, 1, 0.3}));  // horizontal view
  Eigen::VectorXf img(r->spec().size());
  r->render(s, img);
  for (int x = 0; x < 100; ++x) {
    EXPECT_NEAR(img[74 * 100 + x], 0.5 * (0.35 + 0.65), 1e-6) << x;  // floor top, lit straight on
    EXPECT_EQ(img[x], 0.0f);                                         // sky
  }
}

// The same seed gives bit-identical noisy images frame after frame; another seed gives other noise.
TEST(Sketch, SeededNoiseIsReproducible) {
  PluginLoader loader;
  auto a = make_renderer(loader, "noise_stddev: 0.02", 42);
  auto b = make_renderer(loader, "noise_stddev: 0.02", 42);
  auto c = make_renderer(loader, "noise_stddev: 0.02", 43);
  const SceneView s = table_scene(true, {-0.15, 0.3, 0.05});
  Eigen::VectorXf ia(a->spec().size()), ib(ia.size()), ic(ia.size()), prev(ia.size());
  for (int frame = 0; frame < 3; ++frame) {
    a->render(s, ia);
    b->render(s, ib);
    c->render(s, ic);
    EXPECT_EQ(0, std::memcmp(ia.data(), ib.data(), sizeof(float) * ia.size()));
    EXPECT_NE(ia, ic);
    if (frame > 0) {
      EXPECT_NE(ia, prev);  // fresh noise every frame
    }
    prev = ia;
  }
}

// The noise has the configured mean and standard deviation and no correlation between neighbouring
// pixels or consecutive frames; both noise models; values are clamped to [0, 1].
TEST(Sketch, NoiseStatistics) {
  PluginLoader loader;
  for (const char* model : {"fast", "exact"}) {
    auto r = make_renderer(loader, std::string("noise_stddev: 0.05\nnoise_model: ") + model, 7);
    SceneView s;
    s.background = 0.5f;
    s.cameras = {camera("l", {0, 0, 0}, {0, 1, 0}), camera("r", {0.1, 0, 0}, {0.1, 1, 0})};
    Eigen::VectorXf f1(r->spec().size()), f2(r->spec().size());
    r->render(s, f1);
    r->render(s, f2);
    const Eigen::ArrayXd n1 = f1.cast<double>().array() - 0.5, n2 = f2.cast<double>().array() - 0.5;
    const double n = static_cast<double>(n1.size());
    EXPECT_NEAR(n1.mean(), 0.0, 0.0015) << model;  // sd of the mean ≈ 0.0004
    const double sd = std::sqrt(n1.square().mean());
    EXPECT_NEAR(sd, 0.05, 0.0015) << model;
    const double frames = (n1 * n2).mean() / (sd * sd);
    const double neighbours = (n1.head(n1.size() - 1) * n1.tail(n1.size() - 1)).mean() / (sd * sd);
    EXPECT_LT(std::fabs(frames), 4 / std::sqrt(n)) << model;
    EXPECT_LT(std::fabs(neighbours), 4 / std::sqrt(n)) << model;
  }
  auto loud = make_renderer(loader, "noise_stddev: 1");
  SceneView s = table_scene(true, {-0.15, 0.3, 0.05});
  Eigen::VectorXf img(loud->spec().size());
  loud->render(s, img);
  EXPECT_GE(img.minCoeff(), 0.0f);
  EXPECT_LE(img.maxCoeff(), 1.0f);
  EXPECT_EQ(img.minCoeff(), 0.0f);
  EXPECT_EQ(img.maxCoeff(), 1.0f);
}

// The configured size is the layout; a scene with the wrong number of cameras or a wrong-sized
// output is refused.
TEST(Sketch, SpecAndErrors) {
  PluginLoader loader;
  auto r = make_renderer(loader, "width: 32\nheight: 24\ncameras: 2");
  EXPECT_EQ(r->spec(), (ImageSpec{32, 24, 2}));
  SceneView s = table_scene(true, {0, 0.3, 0.05});
  Eigen::VectorXf img(32 * 24 * 2);
  EXPECT_NO_THROW(r->render(s, img));
  Eigen::VectorXf small(10);
  EXPECT_THROW(r->render(s, small), std::invalid_argument);
  s.cameras.pop_back();
  EXPECT_THROW(r->render(s, img), std::invalid_argument);
  EXPECT_THROW(make_renderer(loader, "widht: 32"), ConfigError);
}

// The grid world's scene through sketch: toppling the cup changes the image where the cup stands,
// and the closed hand looks different from the open one.
TEST(Sketch, GridWorldEvents) {
  PluginLoader loader;
  const ConfigNode empty = ConfigNode::map();
  PluginArgs a;
  a.config = &empty;
  a.section = "simulator";
  auto sim = loader.create<Simulator>("grid", a);
  a.section = "roadmap";
  auto roadmap = loader.create<RoadmapBuilder>("grid_trm", a)->build(sim->kinematics(), "");
  sim->set_roadmap(roadmap);
  sim->reset({3, 2});
  auto r = make_renderer(loader, "noise_stddev: 0");
  SceneView sv;
  Eigen::VectorXf before(r->spec().size()), after(r->spec().size());
  sim->scene(sv);
  r->render(sv, before);
  const Eigen::Vector2d cup_px = project(sv.cameras[0], {-0.15, 0.30, 0.05}, 100, 75);
  sim->step(Action::West);  // topple (the hand moves too)
  sim->step(Action::East);  // hand back where it was
  sim->scene(sv);
  r->render(sv, after);
  ASSERT_TRUE(sim->ground_truth().cup_toppled);
  const Box2 d = diff_region(before.data(), after.data(), 100, 75);
  ASSERT_GT(d.count, 10);
  EXPECT_NEAR(d.cx, cup_px.x(), 6.0);  // the change is around the cup
  EXPECT_NEAR(d.cy, cup_px.y(), 6.0);
  sim->step(Action::HandClose);
  sim->scene(sv);
  r->render(sv, before);
  EXPECT_NE(before, after);
}

}  // namespace
}  // namespace skillab
