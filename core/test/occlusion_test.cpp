// Tests of the ray casts behind the ground truth `cup_occluded`: exact entry distances for each
// primitive shape, and the hidden share of a cup for hand-placed occluders (a half-covering box
// hides 2 of the 5 columns of sample points, 10 of 25).
#include <gtest/gtest.h>

#include "skillab/occlusion.hpp"

namespace skillab {
namespace {

Primitive make(Primitive::Shape shape, Eigen::Vector3d position, Eigen::Vector3d size,
               std::string name) {
  Primitive p;
  p.shape = shape;
  p.position = position;
  p.size = size;
  p.name = std::move(name);
  return p;
}

TEST(Occlusion, RayHitsEachShapeAtItsSurface) {
  const Eigen::Vector3d from(-5, 0, 0), along_x(1, 0, 0);
  const auto box = make(Primitive::Shape::Box, {0, 0, 0}, {1, 2, 3}, "b");
  const auto cyl = make(Primitive::Shape::Cylinder, {0, 0, 0}, {1, 1, 2}, "c");
  const auto sph = make(Primitive::Shape::Sphere, {0, 0, 0}, {1, 1, 1}, "s");
  EXPECT_DOUBLE_EQ(ray_hit(box, from, along_x), 4.0);
  EXPECT_DOUBLE_EQ(ray_hit(cyl, from, along_x), 4.0);
  EXPECT_DOUBLE_EQ(ray_hit(sph, from, along_x), 4.0);
  // t is in units of the direction's length.
  EXPECT_DOUBLE_EQ(ray_hit(box, from, 2.0 * along_x), 2.0);
  // The cylinder's cap, from above: its half height is 2.
  EXPECT_DOUBLE_EQ(ray_hit(cyl, {0.5, 0, 6}, {0, 0, -1}), 4.0);
  // Misses: passing beside, pointing away, starting inside (back faces are not seen).
  EXPECT_LT(ray_hit(box, {-5, 2.5, 0}, along_x), 0.0);
  EXPECT_LT(ray_hit(cyl, {-5, 0, 2.5}, along_x), 0.0);
  EXPECT_LT(ray_hit(sph, from, -along_x), 0.0);
  EXPECT_LT(ray_hit(sph, {0.2, 0, 0}, along_x), 0.0);
  EXPECT_LT(ray_hit(box, {0, 0, 0}, along_x), 0.0);
}

TEST(Occlusion, RotatedBoxUsesItsOwnFrame) {
  // A box 0.1 thick along its x and 10 long along its y, turned 90 degrees about z: it then
  // lies along the world's x axis, so a ray along x from far away enters it at x = -5.
  auto box = make(Primitive::Shape::Box, {0, 0, 0}, {0.1, 5, 0.1}, "b");
  box.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(std::acos(-1.0) / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(ray_hit(box, {-10, 0, 0}, {1, 0, 0}), 5.0, 1e-12);
}

SceneView cup_scene() {
  SceneView s;
  s.primitives.push_back(make(Primitive::Shape::Cylinder, {0, 0, 0}, {0.03, 0.03, 0.05}, "cup"));
  s.primitives.push_back(make(Primitive::Shape::Box, {0, 0, -0.06}, {1, 1, 0.01}, "table"));
  Camera c;
  c.name = "left_eye";
  c.position = {0, -1, 0};
  c.target = {0, 0, 0};
  s.cameras.push_back(c);
  return s;
}

TEST(Occlusion, CupShareCountsHiddenSamplePoints) {
  SceneView s = cup_scene();
  EXPECT_DOUBLE_EQ(cup_occluded_share(s), 0.0);
  // A wide arm halfway between the eye and the cup hides everything.
  s.primitives.push_back(make(Primitive::Shape::Box, {0, -0.5, 0}, {0.2, 0.01, 0.2}, "r_forearm"));
  EXPECT_DOUBLE_EQ(cup_occluded_share(s), 1.0);
  // Covering only x < 0 at that depth hides the two columns left of the axis: 10 of 25 points.
  s.primitives.back() =
      make(Primitive::Shape::Box, {-0.101, -0.5, 0}, {0.1, 0.01, 0.2}, "r_forearm");
  EXPECT_DOUBLE_EQ(cup_occluded_share(s), 0.4);
}

TEST(Occlusion, OnlyTheRobotOccludes) {
  SceneView s = cup_scene();
  s.primitives.push_back(
      make(Primitive::Shape::Box, {0, -0.5, 0}, {0.2, 0.01, 0.2}, "interactor_arm"));
  EXPECT_DOUBLE_EQ(cup_occluded_share(s), 0.0);
  // An eye inside the head sphere sees out of it.
  s.primitives.push_back(make(Primitive::Shape::Sphere, {0, -1, 0}, {0.1, 0.1, 0.1}, "head"));
  EXPECT_DOUBLE_EQ(cup_occluded_share(s), 0.0);
  EXPECT_FALSE(is_robot_primitive("cup"));
  EXPECT_FALSE(is_robot_primitive("table"));
  EXPECT_FALSE(is_robot_primitive("interactor_hand"));
  EXPECT_TRUE(is_robot_primitive("r_finger_a"));
}

TEST(Occlusion, TheWorseEyeCounts) {
  SceneView s = cup_scene();
  Camera right = s.cameras[0];
  right.name = "right_eye";
  right.position = {1, 0, 0};
  s.cameras.push_back(right);
  // Hides the cup from the right eye only (it stands between x = 0.4 and 0.6).
  s.primitives.push_back(make(Primitive::Shape::Box, {0.5, 0, 0}, {0.1, 0.5, 0.5}, "r_hand"));
  EXPECT_DOUBLE_EQ(cup_occluded_share(s), 1.0);
  s.cameras.pop_back();
  EXPECT_DOUBLE_EQ(cup_occluded_share(s), 0.0);
}

}  // namespace
}  // namespace skillab
