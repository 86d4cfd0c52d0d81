// The renderer contract, run on one renderer plugin: its group file, unknown keys, images in
// [0, 1] of spec().size() values, the same image for the same scene and seed, and the errors for a
// wrong camera count or output size.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "conformance.hpp"
#include "skillab/renderer.hpp"
#include "skillab/scene.hpp"

namespace skillab::conformance {
namespace {

std::shared_ptr<Renderer> make_renderer(const Subject& s, std::uint64_t seed) {
  return make<Renderer>(s.name, section_for(s), seed, "renderer");
}

/// A table with a cup, a ball and a hand on it, seen by `cameras` eyes side by side; `t` moves the
/// ball and the hand.
SceneView scene(int cameras, double t = 0.0) {
  SceneView v;
  Primitive table;
  table.shape = Primitive::Shape::Box;
  table.position = {0.0, 0.35, -0.02};
  table.size = {0.7, 0.4, 0.02};
  table.shade = 0.45f;
  table.name = "table";
  Primitive cup;
  cup.shape = Primitive::Shape::Cylinder;
  cup.position = {-0.1, 0.3, 0.05};
  cup.size = {0.03, 0.03, 0.05};
  cup.shade = 0.9f;
  cup.name = "cup";
  Primitive ball;
  ball.shape = Primitive::Shape::Sphere;
  ball.position = {0.1 + 0.05 * t, 0.35, 0.04};
  ball.size = Eigen::Vector3d::Constant(0.04);
  ball.shade = 0.7f;
  ball.name = "ball";
  Primitive hand;
  hand.shape = Primitive::Shape::Box;
  hand.position = {0.0, 0.2 + 0.03 * t, 0.1};
  hand.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  hand.size = {0.05, 0.04, 0.01};
  hand.shade = 0.6f;
  hand.name = "hand";
  v.primitives = {table, cup, ball, hand};
  for (int c = 0; c < cameras; ++c) {
    Camera cam;
    cam.name = "eye" + std::to_string(c);
    cam.position = {-0.034 + 0.068 * c, -0.1, 0.4};
    cam.target = {0.0, 0.3, 0.0};
    cam.fov_y_deg = 50.0;
    v.cameras.push_back(cam);
  }
  v.background = 0.2f;
  v.time = t;
  return v;
}

class RendererConformance : public ::testing::TestWithParam<Subject> {};

// The shipped group file names this plugin and creates it, and each of its keys is accepted alone.
TEST_P(RendererConformance, GroupFileCreatesThePlugin) {
  expect_group_file_valid<Renderer>(GetParam(), "renderer");
}

// An unknown or misspelt key is a ConfigError whose message names the key.
TEST_P(RendererConformance, UnknownKeyIsAConfigErrorNamingIt) {
  expect_unknown_keys_rejected<Renderer>(GetParam(), "renderer");
}

// A frame has spec().size() values, all in [0, 1], and shows the scene: the objects on the table
// make pixels that differ from the empty background in every camera's image.
TEST_P(RendererConformance, ImageIsInRangeAndShowsTheScene) {
  auto r = make_renderer(GetParam(), 1);
  const ImageSpec spec = r->spec();
  ASSERT_GT(spec.size(), 0);
  ASSERT_GT(spec.cameras, 0);
  Eigen::VectorXf out = Eigen::VectorXf::Constant(spec.size(), -1.0f);
  r->render(scene(spec.cameras), out);
  EXPECT_GE(out.minCoeff(), 0.0f);
  EXPECT_LE(out.maxCoeff(), 1.0f);
  EXPECT_TRUE(out.allFinite());
  const int per_camera = spec.width * spec.height;
  for (int c = 0; c < spec.cameras; ++c) {
    const auto image = out.segment(static_cast<Eigen::Index>(c) * per_camera, per_camera);
    const float spread = image.maxCoeff() - image.minCoeff();
    EXPECT_GT(spread, 0.2f) << "camera " << c << " sees a flat image";
  }
}

// Two instances with the same seed draw bitwise identical frames of the same scenes.
TEST_P(RendererConformance, SameSceneAndSeedSameImage) {
  auto a = make_renderer(GetParam(), 3), b = make_renderer(GetParam(), 3);
  ASSERT_EQ(a->spec(), b->spec());
  Eigen::VectorXf ia(a->spec().size()), ib(ia.size());
  for (int frame = 0; frame < 3; ++frame) {
    const SceneView v = scene(a->spec().cameras, frame);
    a->render(v, ia);
    b->render(v, ib);
    ASSERT_EQ(ia, ib) << "frame " << frame;
  }
  // A renderer without pixel noise draws one scene the same way every time.
  if (!GetParam().seeded) {
    Eigen::VectorXf again(ia.size());
    a->render(scene(a->spec().cameras, 2), again);
    EXPECT_EQ(again, ia);
  }
}

// A different seed changes the pixel noise of a renderer that draws from its seed (run only for
// those).
TEST_P(RendererConformance, DifferentSeedDiffersWhenSeeded) {
  if (!GetParam().seeded) GTEST_SKIP() << GetParam().name << " is deterministic";
  auto a = make_renderer(GetParam(), 3), b = make_renderer(GetParam(), 4);
  Eigen::VectorXf ia(a->spec().size()), ib(ia.size());
  const SceneView v = scene(a->spec().cameras);
  a->render(v, ia);
  b->render(v, ib);
  EXPECT_NE(ia, ib);
}

// A scene with one camera too many or too few, or an output of the wrong size, is
// std::invalid_argument.
TEST_P(RendererConformance, WrongCameraCountOrSizeIsInvalidArgument) {
  auto r = make_renderer(GetParam(), 1);
  const ImageSpec spec = r->spec();
  Eigen::VectorXf out(spec.size());
  EXPECT_THROW(r->render(scene(spec.cameras + 1), out), std::invalid_argument);
  EXPECT_THROW(r->render(scene(spec.cameras - 1), out), std::invalid_argument);
  Eigen::VectorXf small(spec.size() - 1);
  EXPECT_THROW(r->render(scene(spec.cameras), small), std::invalid_argument);
  // It still draws a good scene afterwards.
  EXPECT_NO_THROW(r->render(scene(spec.cameras), out));
}

INSTANTIATE_TEST_SUITE_P(SKILLAB_CONFORMANCE_ID, RendererConformance, ::testing::Values(subject()));

}  // namespace
}  // namespace skillab::conformance
