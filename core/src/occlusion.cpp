// Ray casts against the scene's primitives, for the ground truth `cup_occluded`.
#include "skillab/occlusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

namespace skillab {

namespace {

constexpr double kMiss = -1.0;

// Slab test of a ray against the box [-h, h] in its own frame.
double hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h) {
  double t0 = -std::numeric_limits<double>::infinity(),
         t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (std::abs(o[k]) > h[k]) return kMiss;
      continue;
    }
    double a = (-h[k] - o[k]) / d[k], b = (h[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return kMiss;
  }
  return t0 > 0.0 ? t0 : kMiss;  // t0 <= 0: behind, or starts inside
}

// A ray against the cylinder of radius r about the local z axis, |z| <= hz, caps included.
double hit_cylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double hz) {
  double best = std::numeric_limits<double>::infinity();
  const double a = d.x() * d.x() + d.y() * d.y();
  const double b = 2.0 * (o.x() * d.x() + o.y() * d.y());
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  if (a > 1e-15) {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double s = std::sqrt(disc);
      for (double t : {(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)}) {
        if (t > 0.0 && std::abs(o.z() + t * d.z()) <= hz) best = std::min(best, t);
      }
    }
  }
  if (std::abs(d.z()) > 1e-15) {
    for (double z : {-hz, hz}) {
      const double t = (z - o.z()) / d.z();
      if (t <= 0.0) continue;
      const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
      if (x * x + y * y <= r * r) best = std::min(best, t);
    }
  }
  if (c <= 0.0 && std::abs(o.z()) <= hz) return kMiss;  // starts inside
  return std::isfinite(best) ? best : kMiss;
}

double hit_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r) {
  const double a = d.squaredNorm(), b = 2.0 * o.dot(d), c = o.squaredNorm() - r * r;
  if (c <= 0.0) return kMiss;  // starts inside
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0 || a < 1e-15) return kMiss;
  const double t = (-b - std::sqrt(disc)) / (2.0 * a);
  return t > 0.0 ? t : kMiss;
}

// The share of the cup's sample points hidden from one camera.
double hidden_share(const SceneView& scene, const Primitive& cup, const Camera& cam) {
  const Eigen::Matrix3d R = cup.orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d axis = R.col(2);
  const double r = cup.size.x(), hz = cup.size.z();
  // Across the silhouette: perpendicular to the axis and to the line of sight.
  const Eigen::Vector3d to_cam = cam.position - cup.position;
  Eigen::Vector3d side = axis.cross(to_cam);
  if (side.norm() < 1e-12) side = R.col(0);  // looking along the axis
  side.normalize();
  const Eigen::Vector3d front =
      side.cross(axis).normalized() * (side.cross(axis).dot(to_cam) >= 0 ? 1 : -1);
  // Only robot primitives near the line of sight can hide a sample point: every ray from the eye to
  // the cup stays within the cup's bounding radius of the segment from the eye to its centre.
  const double cup_bound = std::sqrt(r * r + hz * hz);
  const Eigen::Vector3d seg = cup.position - cam.position;
  const double seg2 = std::max(seg.squaredNorm(), 1e-18);
  std::vector<const Primitive*> near;
  for (const Primitive& p : scene.primitives) {
    if (!is_robot_primitive(p.name)) continue;
    const double s = std::clamp((p.position - cam.position).dot(seg) / seg2, 0.0, 1.0);
    const double dist = (cam.position + s * seg - p.position).norm();
    if (dist <= p.size.norm() + cup_bound) near.push_back(&p);
  }
  int hidden = 0, total = 0;
  for (int i = 0; i < 5; ++i) {
    const double u = -0.8 + 0.4 * i;  // across, in radii
    for (int j = 0; j < 5; ++j) {
      const double v = -0.8 + 0.4 * j;  // along the axis, in half heights
      const Eigen::Vector3d point = cup.position + side * (u * r) + axis * (v * hz) +
                                    front * (r * std::sqrt(std::max(0.0, 1.0 - u * u)));
      const Eigen::Vector3d d = point - cam.position;  // t = 1 at the point
      ++total;
      for (const Primitive* p : near) {
        const double t = ray_hit(*p, cam.position, d);
        if (t >= 0.0 && t < 1.0 - 1e-9) {
          ++hidden;
          break;
        }
      }
    }
  }
  return total > 0 ? static_cast<double>(hidden) / total : 0.0;
}

}  // namespace

bool is_robot_primitive(std::string_view name) {
  return name != "cup" && name != "table" && name != "tray" && name.substr(0, 10) != "interactor";
}

double ray_hit(const Primitive& p, const Eigen::Vector3d& origin,
               const Eigen::Vector3d& direction) {
  // Into the primitive's own frame.
  const Eigen::Matrix3d Rt = p.orientation.normalized().toRotationMatrix().transpose();
  const Eigen::Vector3d o = Rt * (origin - p.position), d = Rt * direction;
  switch (p.shape) {
    case Primitive::Shape::Box:
      return hit_box(o, d, p.size);
    case Primitive::Shape::Cylinder:
      return hit_cylinder(o, d, p.size.x(), p.size.z());
    case Primitive::Shape::Sphere:
      return hit_sphere(o, d, p.size.x());
  }
  return kMiss;
}

double cup_occluded_share(const SceneView& scene) {
  const Primitive* cup = nullptr;
  for (const Primitive& p : scene.primitives)
    if (p.name == "cup") cup = &p;
  if (!cup) return 0.0;
  double worst = 0.0;
  for (const Camera& cam : scene.cameras) worst = std::max(worst, hidden_share(scene, *cup, cam));
  return worst;
}

}  // namespace skillab
