// Tests of renderer `osmesa` (through the real plugin .so): pixels of known scenes against the
// pinhole camera model and Lambert's law computed by hand, stereo disparity, seeded noise, and
// input checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/plugin.hpp"
#include "skillab/renderer.hpp"
#include "skillab/scene.hpp"

namespace skillab {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kLsb = 1.0f / 255.0f;  // one step of the 8-bit colour buffer

struct Made {
  std::shared_ptr<PluginLoader> loader;
  std::shared_ptr<Renderer> renderer;
  Renderer* operator->() const { return renderer.get(); }
};

Made make_renderer(const std::string& yaml, std::uint64_t seed = 1) {
  Made m;
  m.loader = std::make_shared<PluginLoader>();
  const ConfigNode node = ConfigNode::parse(yaml.empty() ? "{}" : yaml, "osmesa_test.yaml");
  PluginArgs args;
  args.config = &node;
  args.section = "renderer";
  args.seed = seed;
  m.renderer = m.loader->create<Renderer>("osmesa", args);
  return m;
}

/// A camera at `pos` looking along world +x, image up = world +z (so image right = world -y).
Camera camera_along_x(const std::string& name, const Eigen::Vector3d& pos, double fov) {
  Camera c;
  c.name = name;
  c.position = pos;
  c.target = pos + Eigen::Vector3d::UnitX();
  c.up = Eigen::Vector3d::UnitZ();
  c.fov_y_deg = fov;
  return c;
}

/// Pinhole model for camera_along_x: continuous pixel coordinates (u to the right, v down from the
/// top edge; pixel (i, j) has its centre at (i + 0.5, j + 0.5)).
struct Pinhole {
  int width, height;
  double fov;
  Eigen::Vector3d pos;
  double focal() const { return 0.5 * height / std::tan(0.5 * fov * kPi / 180.0); }
  Eigen::Vector2d project(const Eigen::Vector3d& world) const {
    const Eigen::Vector3d d = world - pos;  // depth d.x(), right -d.y(), up d.z()
    return {0.5 * width + focal() * (-d.y()) / d.x(), 0.5 * height - focal() * d.z() / d.x()};
  }
};

struct Rect {
  double u0, u1, v0, v1;
  bool contains(double u, double v) const { return u >= u0 && u <= u1 && v >= v0 && v <= v1; }
};

Rect bbox(const Pinhole& cam, const std::vector<Eigen::Vector3d>& pts) {
  Rect r{1e9, -1e9, 1e9, -1e9};
  for (const auto& p : pts) {
    const Eigen::Vector2d q = cam.project(p);
    r.u0 = std::min(r.u0, q.x());
    r.u1 = std::max(r.u1, q.x());
    r.v0 = std::min(r.v0, q.y());
    r.v1 = std::max(r.v1, q.y());
  }
  return r;
}

std::vector<Eigen::Vector3d> box_corners(const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
  std::vector<Eigen::Vector3d> out;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) out.push_back(c + Eigen::Vector3d(sx * h.x(), sy * h.y(), sz * h.z()));
  return out;
}

Primitive box(const Eigen::Vector3d& c, const Eigen::Vector3d& half, float shade,
              std::string name) {
  Primitive p;
  p.shape = Primitive::Shape::Box;
  p.position = c;
  p.size = half;
  p.shade = shade;
  p.name = std::move(name);
  return p;
}

/// Largest element (a plain loop: Eigen's vectorised reduction trips a false GCC warning).
float max_of(const Eigen::Ref<const Eigen::VectorXf>& v) {
  float m = -1e30f;
  for (Eigen::Index k = 0; k < v.size(); ++k) m = std::max(m, v[k]);
  return m;
}

float pixel(const Eigen::VectorXf& img, const ImageSpec& s, int camera, int col, int row) {
  return img[camera * s.width * s.height + row * s.width + col];
}

/// Mean column (pixel centre) of the pixels of `camera` that differ from `bg`.
double centroid_u(const Eigen::VectorXf& img, const ImageSpec& s, int camera, float bg) {
  double sum = 0.0;
  int n = 0;
  for (int r = 0; r < s.height; ++r)
    for (int c = 0; c < s.width; ++c)
      if (std::abs(pixel(img, s, camera, c, r) - bg) > 0.5f * kLsb) {
        sum += c + 0.5;
        ++n;
      }
  EXPECT_GT(n, 0);
  return n > 0 ? sum / n : 0.0;
}

// The default layout is the paper's: two gray 100 x 75 images, I = 15000.
TEST(Osmesa, DefaultSpecIsThePapers) {
  auto r = make_renderer("");
  EXPECT_EQ(r->spec(), (ImageSpec{100, 75, 2}));
  EXPECT_EQ(r->spec().size(), 15000);
}

// A box up and to the left of the optical axis fills exactly the image region the pinhole model
// predicts (the projection of its front face is inside, the projection of all corners bounds it),
// with the Lambert shade shade * (ambient + diffuse) on the face lit head-on; every other pixel is
// background.
TEST(Osmesa, BoxAppearsInThePredictedRegion) {
  auto r = make_renderer("width: 100\nheight: 75\ncameras: 1\nambient: 0.35\ndiffuse: 0.65\n");
  const ImageSpec s = r->spec();
  const Pinhole cam{s.width, s.height, 60.0, Eigen::Vector3d::Zero()};
  SceneView scene;
  scene.cameras = {camera_along_x("eye", cam.pos, cam.fov)};
  scene.background = 0.1f;
  scene.light_direction =
      Eigen::Vector3d(1, 0, 0);  // travels away from the camera: lights the front face
  const Eigen::Vector3d c(1.0, 0.15, 0.10), h(0.05, 0.08, 0.06);
  scene.primitives = {box(c, h, 0.8f, "box")};
  Eigen::VectorXf img(s.size());
  r->render(scene, img);

  // Front face (x = c.x - h.x) faces the camera; its projection is all object.
  const double xf = c.x() - h.x();
  const Rect inner =
      bbox(cam, {{xf, c.y() - h.y(), c.z() - h.z()}, {xf, c.y() + h.y(), c.z() + h.z()}});
  const Rect outer = bbox(cam, box_corners(c, h));
  // Sanity of the hand computation: up and to the left means top-left quadrant.
  ASSERT_LT(outer.u1, 50.0);
  ASSERT_LT(outer.v1, 37.5);
  int inside = 0, outside = 0;
  for (int row = 0; row < s.height; ++row) {
    for (int col = 0; col < s.width; ++col) {
      const double u = col + 0.5, v = row + 0.5;
      const float g = pixel(img, s, 0, col, row);
      if (Rect{inner.u0 + 1, inner.u1 - 1, inner.v0 + 1, inner.v1 - 1}.contains(u, v)) {
        EXPECT_NEAR(g, 0.8f * (0.35f + 0.65f), 1.01f * kLsb) << "col " << col << " row " << row;
        ++inside;
      } else if (!Rect{outer.u0 - 1, outer.u1 + 1, outer.v0 - 1, outer.v1 + 1}.contains(u, v)) {
        EXPECT_NEAR(g, 0.1f, 0.51f * kLsb) << "col " << col << " row " << row;
        ++outside;
      }
    }
  }
  EXPECT_GT(inside, 50);
  EXPECT_GT(outside, 5000);
}

// An upright cylinder (the cup) right of and below the axis: its axial cross-section projects
// inside the drawn region, nothing is drawn outside the projection of its bounding box, and its
// shades lie between ambient-only and fully lit.
TEST(Osmesa, CylinderAppearsInThePredictedRegion) {
  const int segments = 8;  // the fewest facets the renderer ever uses for a cylinder
  auto r = make_renderer("cameras: 1\n");
  const ImageSpec s = r->spec();
  const Pinhole cam{s.width, s.height, 50.0, Eigen::Vector3d(0, 0, 0.02)};
  SceneView scene;
  scene.cameras = {camera_along_x("eye", cam.pos, cam.fov)};
  scene.background = 0.0f;
  scene.light_direction = Eigen::Vector3d(1, 0.2, -0.3);
  Primitive cup;
  cup.shape = Primitive::Shape::Cylinder;
  cup.position = Eigen::Vector3d(0.8, -0.12, -0.03);
  cup.size = Eigen::Vector3d(0.035, 0.035, 0.05);  // radius 3.5 cm, height 10 cm
  cup.shade = 0.9f;
  cup.name = "cup";
  scene.primitives = {cup};
  Eigen::VectorXf img(s.size());
  r->render(scene, img);

  // Cross-section through the axis, perpendicular to the line of sight to the axis; the drawn
  // polygon's inradius keeps it inside the faceted solid.
  const Eigen::Vector3d to_axis(cup.position.x() - cam.pos.x(), cup.position.y() - cam.pos.y(), 0);
  const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(to_axis).normalized();
  const double rin = cup.size.x() * std::cos(kPi / segments), hh = cup.size.z();
  const Eigen::Vector2d a_top =
      cam.project(cup.position + rin * side + hh * Eigen::Vector3d::UnitZ());
  const Eigen::Vector2d b_top =
      cam.project(cup.position - rin * side + hh * Eigen::Vector3d::UnitZ());
  const Eigen::Vector2d a_bot =
      cam.project(cup.position + rin * side - hh * Eigen::Vector3d::UnitZ());
  const Eigen::Vector2d b_bot =
      cam.project(cup.position - rin * side - hh * Eigen::Vector3d::UnitZ());
  const Rect inner{std::min(a_top.x(), b_top.x()) + 1, std::max(a_top.x(), b_top.x()) - 1,
                   std::max(a_top.y(), b_top.y()) + 1, std::min(a_bot.y(), b_bot.y()) - 1};
  const Rect o = bbox(cam, box_corners(cup.position, cup.size));
  const Rect outer{o.u0 - 1, o.u1 + 1, o.v0 - 1, o.v1 + 1};
  ASSERT_GT(inner.u0, 50.0);  // right of the axis
  ASSERT_GT(inner.v0, 37.5);  // below it

  int inside = 0;
  for (int row = 0; row < s.height; ++row) {
    for (int col = 0; col < s.width; ++col) {
      const double u = col + 0.5, v = row + 0.5;
      const float g = pixel(img, s, 0, col, row);
      if (inner.contains(u, v)) {
        EXPECT_GE(g, 0.9f * 0.35f - kLsb);
        EXPECT_LE(g, 0.9f + kLsb);
        ++inside;
      } else if (!outer.contains(u, v)) {
        EXPECT_EQ(g, 0.0f) << "col " << col << " row " << row;
      }
    }
  }
  EXPECT_GT(inside, 30);
}

// A cylinder seen end-on is a disc of the radius the pinhole model predicts, to within a pixel,
// also when it is large in the image (the renderer adds facets as a round outline grows).
TEST(Osmesa, CylindersStayRoundWhenLarge) {
  auto r = make_renderer("width: 400\nheight: 300\ncameras: 1\n");
  const ImageSpec s = r->spec();
  const Pinhole cam{s.width, s.height, 60.0, Eigen::Vector3d::Zero()};
  SceneView scene;
  scene.cameras = {camera_along_x("eye", cam.pos, cam.fov)};
  scene.light_direction = Eigen::Vector3d(1, 0, 0);
  Primitive tube;
  tube.shape = Primitive::Shape::Cylinder;
  tube.orientation = Eigen::AngleAxisd(0.5 * kPi, Eigen::Vector3d::UnitY());  // local z -> world x
  tube.size = Eigen::Vector3d(0.1, 0.1, 0.05);
  tube.position = Eigen::Vector3d(0.55, 0, 0);  // cap facing the camera at depth 0.5
  tube.shade = 1.0f;
  scene.primitives = {tube};
  Eigen::VectorXf img(s.size());
  r->render(scene, img);
  const double radius_px = cam.focal() * 0.1 / 0.5;  // 52 px: an octagon would miss it by 4 px
  int inside = 0, outside = 0;
  for (int row = 0; row < s.height; ++row) {
    for (int col = 0; col < s.width; ++col) {
      const double d = std::hypot(col + 0.5 - 0.5 * s.width, row + 0.5 - 0.5 * s.height);
      const float g = pixel(img, s, 0, col, row);
      if (d < radius_px - 1.0) {
        EXPECT_NEAR(g, 1.0f, kLsb) << "col " << col << " row " << row;
        ++inside;
      } else if (d > radius_px + 1.0) {
        EXPECT_EQ(g, 0.0f) << "col " << col << " row " << row;
        ++outside;
      }
    }
  }
  EXPECT_GT(inside, 7000);
  EXPECT_GT(outside, 100000);
}

// A sphere's centre pixel is lit by Lambert's law (its normal faces the camera) and the pixels
// beyond the projection of its bounding box are background.
TEST(Osmesa, SphereCentreIsLitHeadOn) {
  // facet_error_px 0: always the most facets (48 around), so vertex normals near the axis are
  // within 7.5 degrees of it and Gouraud shading there is within 0.5 * (1 - cos 7.5°) = 0.005 of
  // head-on.
  auto r = make_renderer("cameras: 1\nambient: 0.2\ndiffuse: 0.5\nfacet_error_px: 0\n");
  const ImageSpec s = r->spec();
  const Pinhole cam{s.width, s.height, 45.0, Eigen::Vector3d::Zero()};
  SceneView scene;
  scene.cameras = {camera_along_x("eye", cam.pos, cam.fov)};
  scene.light_direction = Eigen::Vector3d(1, 0, 0);
  Primitive ball;
  ball.shape = Primitive::Shape::Sphere;
  ball.position = Eigen::Vector3d(1.0, 0.0, 0.0);
  ball.size = Eigen::Vector3d::Constant(0.1);
  ball.shade = 1.0f;
  scene.primitives = {ball};
  Eigen::VectorXf img(s.size());
  r->render(scene, img);
  // Centre of the image is the sphere's nearest point; per-vertex lighting interpolates normals
  // that all lie within a few degrees of the axis there.
  EXPECT_NEAR(pixel(img, s, 0, 50, 37), 0.2f + 0.5f, 0.01f);
  const Rect o = bbox(cam, box_corners(ball.position, ball.size));
  for (int row = 0; row < s.height; ++row)
    for (int col = 0; col < s.width; ++col)
      if (!Rect{o.u0 - 1, o.u1 + 1, o.v0 - 1, o.v1 + 1}.contains(col + 0.5, row + 0.5)) {
        EXPECT_EQ(pixel(img, s, 0, col, row), 0.0f);
      }
}

// A face lit at 60 degrees from its normal gets shade * (ambient + diffuse * cos 60°) (Lambert's
// law).
TEST(Osmesa, LambertShadingAtAnAngle) {
  auto r = make_renderer("cameras: 1\nambient: 0.25\ndiffuse: 0.6\n");
  const ImageSpec s = r->spec();
  SceneView scene;
  scene.cameras = {camera_along_x("eye", Eigen::Vector3d::Zero(), 60.0)};
  const double th = 60.0 * kPi / 180.0;
  scene.light_direction = Eigen::Vector3d(std::cos(th), 0.0, -std::sin(th));
  scene.primitives = {box({1.0, 0, 0}, {0.05, 0.3, 0.3}, 0.8f, "wall")};
  Eigen::VectorXf img(s.size());
  r->render(scene, img);
  EXPECT_NEAR(pixel(img, s, 0, 50, 37), 0.8f * (0.25f + 0.6f * 0.5f), 1.01f * kLsb);
}

// Cameras are concatenated in scene order: a box seen only by the second camera appears only in the
// second block of the observation.
TEST(Osmesa, CamerasAreConcatenatedInOrder) {
  auto r = make_renderer("cameras: 2\n");
  const ImageSpec s = r->spec();
  SceneView scene;
  scene.cameras = {camera_along_x("first", Eigen::Vector3d::Zero(), 60.0), Camera{}};
  scene.cameras[1].name = "second";
  scene.cameras[1].position = Eigen::Vector3d::Zero();
  scene.cameras[1].target = -Eigen::Vector3d::UnitX();  // looks the other way
  scene.cameras[1].fov_y_deg = 60.0;
  scene.primitives = {box({-1.0, 0, 0}, {0.1, 0.1, 0.1}, 1.0f, "behind_first")};
  Eigen::VectorXf img(s.size());
  r->render(scene, img);
  const int n = s.width * s.height;
  EXPECT_EQ(max_of(img.head(n)), 0.0f);
  EXPECT_GT(max_of(img.tail(n)), 0.5f);
  EXPECT_GT(pixel(img, s, 1, 50, 37), 0.5f);
}

/// Renders a thin box facing two parallel eyes 6.8 cm apart and returns the measured and expected
/// disparity (left centroid minus right centroid, pixels).
std::pair<double, double> disparity(int width, int height, double depth) {
  auto r = make_renderer("width: " + std::to_string(width) + "\nheight: " + std::to_string(height) +
                         "\ncameras: 2\n");
  const ImageSpec s = r->spec();
  const double b = 0.068, fov = 60.0;
  const Eigen::Vector3d left(0, 0.5 * b, 0), right(0, -0.5 * b, 0);  // world +y is image left
  SceneView scene;
  scene.cameras = {camera_along_x("left_eye", left, fov), camera_along_x("right_eye", right, fov)};
  scene.background = 0.0f;
  scene.light_direction = Eigen::Vector3d(1, 0, 0);
  const double hx = 0.001;
  scene.primitives = {box({depth + hx, 0.0, 0.0}, {hx, 0.04, 0.04}, 0.7f, "target")};
  Eigen::VectorXf img(s.size());
  r->render(scene, img);
  const Pinhole pl{width, height, fov, left};
  const double expected = pl.focal() * b / depth;  // front face at `depth`
  // The left eye sees the target right of its centre, by f * (b / 2) / depth.
  const double ul = centroid_u(img, s, 0, 0.0f), ur = centroid_u(img, s, 1, 0.0f);
  EXPECT_NEAR(ul, pl.project({depth, 0, 0}).x(), 0.51);
  return {ul - ur, expected};
}

// Left and right eyes 6.8 cm apart see a target at depth Z shifted by f * b / Z pixels (to within
// the half-pixel quantisation of each edge); the shift halves when the depth doubles.
TEST(Osmesa, StereoDisparityMatchesFocalLengthAndDepth) {
  for (double depth : {0.5, 1.0}) {
    const auto [measured, expected] = disparity(100, 75, depth);
    EXPECT_NEAR(measured, expected, 1.0) << "depth " << depth;
    EXPECT_GT(measured, 0.0);
  }
  // At ten times the resolution the same quantisation is a tenth of a percent of the disparity.
  const auto [measured, expected] = disparity(1000, 750, 0.5);
  EXPECT_NEAR(expected, 88.3, 0.1);
  EXPECT_NEAR(measured, expected, 1.0);
}

// renderer.fov_y_deg overrides every camera's own field of view: the box's width follows the
// override.
TEST(Osmesa, FieldOfViewOverride) {
  SceneView scene;
  scene.cameras = {camera_along_x("eye", Eigen::Vector3d::Zero(), 90.0)};
  scene.light_direction = Eigen::Vector3d(1, 0, 0);
  scene.primitives = {box({1.001, 0, 0}, {0.001, 0.1, 0.1}, 1.0f, "square")};
  for (double fov : {30.0, 60.0}) {
    auto r = make_renderer("cameras: 1\nfov_y_deg: " + std::to_string(fov) + "\n");
    const ImageSpec s = r->spec();
    Eigen::VectorXf img(s.size());
    r->render(scene, img);
    int cols = 0;
    for (int c = 0; c < s.width; ++c) cols += pixel(img, s, 0, c, 37) > 0.5f;
    const double f = 0.5 * s.height / std::tan(0.5 * fov * kPi / 180.0);
    EXPECT_NEAR(cols, 2.0 * f * 0.1, 1.0) << "fov " << fov;
  }
}

SceneView noisy_scene() {
  SceneView scene;
  scene.cameras = {camera_along_x("l", {0, 0.034, 0}, 60.0),
                   camera_along_x("r", {0, -0.034, 0}, 60.0)};
  scene.background = 0.5f;
  scene.primitives = {box({1.0, 0, 0}, {0.1, 0.1, 0.1}, 0.8f, "box")};
  return scene;
}

// The same seed gives bit-identical noisy images frame after frame; another seed gives other
// images.
TEST(Osmesa, SameSeedSameNoisyImages) {
  const std::string cfg = "noise_stddev: 0.05\n";
  auto a = make_renderer(cfg, 42), b = make_renderer(cfg, 42), c = make_renderer(cfg, 43);
  const SceneView scene = noisy_scene();
  Eigen::VectorXf ia(a->spec().size()), ib(ia.size()), ic(ia.size());
  for (int frame = 0; frame < 3; ++frame) {
    a->render(scene, ia);
    b->render(scene, ib);
    c->render(scene, ic);
    EXPECT_EQ(std::memcmp(ia.data(), ib.data(), sizeof(float) * ia.size()), 0) << "frame " << frame;
    EXPECT_NE(std::memcmp(ia.data(), ic.data(), sizeof(float) * ia.size()), 0) << "frame " << frame;
  }
}

// The noise is zero-mean Gaussian with the configured standard deviation: over 20 frames of
// background pixels (where clamping to [0, 1] does not bite) the mean, the standard deviation and
// the fractions beyond 1, 2 and 3.5 standard deviations match the normal law; without noise two
// renders are identical.
TEST(Osmesa, NoiseHasTheConfiguredStatistics) {
  const double sigma = 0.05;
  auto clean = make_renderer("", 7), noisy = make_renderer("noise_stddev: 0.05\n", 7);
  const SceneView scene = noisy_scene();
  Eigen::VectorXf c1(clean->spec().size()), c2(c1.size()), x(c1.size());
  clean->render(scene, c1);
  clean->render(scene, c2);
  EXPECT_EQ(c1, c2);
  const float bg = c1[0];  // a corner: background (0.5 stored as 128 / 255)
  EXPECT_NEAR(bg, 0.5f, kLsb);
  double sum = 0, sum2 = 0;
  long n = 0, beyond1 = 0, beyond2 = 0, beyond35 = 0;
  for (int frame = 0; frame < 20; ++frame) {
    noisy->render(scene, x);
    for (int k = 0; k < c1.size(); ++k) {
      if (c1[k] != bg) continue;
      const double d = static_cast<double>(x[k]) - c1[k], z = std::abs(d) / sigma;
      sum += d;
      sum2 += d * d;
      beyond1 += z > 1.0;
      beyond2 += z > 2.0;
      beyond35 += z > 3.5;
      ++n;
    }
  }
  ASSERT_GT(n, 200000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * sigma / std::sqrt(n));
  EXPECT_NEAR(sd, sigma, 0.01 * sigma);
  // Two-sided normal tail probabilities: 0.3173, 0.0455, 4.65e-4; tolerances are about 5 binomial
  // standard deviations (the float output rounds z by at most 1e-6).
  const auto frac = [n](long count) { return static_cast<double>(count) / n; };
  EXPECT_NEAR(frac(beyond1), 0.3173, 5 * std::sqrt(0.3173 * 0.6827 / n));
  EXPECT_NEAR(frac(beyond2), 0.0455, 5 * std::sqrt(0.0455 * 0.9545 / n));
  EXPECT_NEAR(frac(beyond35), 4.65e-4, 5 * std::sqrt(4.65e-4 / n));
}

// Two renderer instances used alternately each keep their own context and give the same images as
// a fresh instance.
TEST(Osmesa, InstancesKeepTheirOwnContexts) {
  auto small = make_renderer("width: 40\nheight: 30\n"), big = make_renderer("");
  auto fresh = make_renderer("");
  const SceneView scene = noisy_scene();
  Eigen::VectorXf s(small->spec().size()), b(big->spec().size()), f(fresh->spec().size());
  fresh->render(scene, f);
  for (int i = 0; i < 3; ++i) {
    small->render(scene, s);
    big->render(scene, b);
    EXPECT_EQ(b, f);
  }
  EXPECT_GT(max_of(s), 0.5f);
}

// Renderers made and used on two threads at once give the same images as one on the main thread.
TEST(Osmesa, RenderersOnParallelThreads) {
  const SceneView scene = noisy_scene();
  auto ref_renderer = make_renderer("");
  Eigen::VectorXf ref(ref_renderer->spec().size());
  ref_renderer->render(scene, ref);
  std::atomic<int> mismatches{0};
  const auto work = [&] {
    auto r = make_renderer("");
    Eigen::VectorXf img(r->spec().size());
    for (int i = 0; i < 30; ++i) {
      r->render(scene, img);
      if (img != ref) ++mismatches;
    }
  };
  std::thread t1(work), t2(work);
  t1.join();
  t2.join();
  EXPECT_EQ(mismatches.load(), 0);
}

// A scene with another number of cameras than configured, or an output of the wrong size, is
// rejected with std::invalid_argument.
TEST(Osmesa, WrongCameraCountOrSizeThrows) {
  auto r = make_renderer("cameras: 2\n");
  SceneView scene = noisy_scene();
  Eigen::VectorXf img(r->spec().size());
  scene.cameras.pop_back();
  EXPECT_THROW(r->render(scene, img), std::invalid_argument);
  scene.cameras.push_back(scene.cameras[0]);
  scene.cameras.push_back(scene.cameras[0]);
  EXPECT_THROW(r->render(scene, img), std::invalid_argument);
  scene = noisy_scene();
  Eigen::VectorXf wrong(img.size() - 1);
  EXPECT_THROW(r->render(scene, wrong), std::invalid_argument);
  scene.cameras[0].target = scene.cameras[0].position;  // no viewing direction
  EXPECT_THROW(r->render(scene, img), std::invalid_argument);
  r->render(noisy_scene(), img);  // the renderer still works afterwards
  EXPECT_GT(max_of(img), 0.5f);
}

// The shipped group file configs/renderer/osmesa.yaml names only keys the renderer knows, and its
// values are the built-in defaults (the same images as an empty section).
TEST(Osmesa, GroupFileMatchesTheDefaults) {
  ConfigNode file = ConfigNode::load_file(OSMESA_GROUP_FILE);
  ASSERT_TRUE(file.is_map());
  file.erase("plugin");
  PluginLoader loader;
  PluginArgs args;
  args.config = &file;
  args.section = "renderer";
  args.seed = 1;
  auto from_file = loader.create<Renderer>("osmesa", args);
  auto built_in = make_renderer("");
  EXPECT_EQ(from_file->spec(), built_in->spec());
  const SceneView scene = noisy_scene();
  Eigen::VectorXf a(built_in->spec().size()), b(a.size());
  from_file->render(scene, a);
  built_in->render(scene, b);
  EXPECT_EQ(a, b);
}

// Unknown keys and out-of-range values are configuration errors.
TEST(Osmesa, BadConfigIsRejected) {
  EXPECT_THROW(make_renderer("widht: 100\n"), ConfigError);
  EXPECT_THROW(make_renderer("width: 0\n"), ConfigError);
  EXPECT_THROW(make_renderer("ambient: 1.5\n"), ConfigError);
  EXPECT_THROW(make_renderer("near_clip: 2\nfar_clip: 1\n"), ConfigError);
}

}  // namespace
}  // namespace skillab
