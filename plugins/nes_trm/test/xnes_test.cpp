// Shows that the xNES and SNES optimisers reach the known minima of standard test functions, and
// that their building blocks (utilities, matrix exponential) match their definitions.
#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "xnes.hpp"

namespace {

using skillab::Rng;
namespace nes = skillab::nes;

// The rank-based utilities of xNES (Glasmachers et al. 2010) for lambda = 8, computed by hand: sum to zero, non-increasing,
// best first.
TEST(XnesUtilities, MatchTheFormula) {
  const Eigen::VectorXd u = nes::utilities(8);
  double raw[8], sum = 0.0;
  for (int k = 0; k < 8; ++k) sum += raw[k] = std::max(0.0, std::log(5.0) - std::log(k + 1.0));
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(u[k], raw[k] / sum - 1.0 / 8, 1e-15);
  EXPECT_NEAR(u.sum(), 0.0, 1e-14);
  EXPECT_EQ(nes::default_population(5), 8);    // 4 + floor(3 ln 5) = 4 + 4
  EXPECT_EQ(nes::default_population(13), 11);  // 4 + floor(7.69)
}

// expm of a symmetric matrix equals V exp(D) V^T (eigen-decomposition), and of a skew generator a
// rotation.
TEST(XnesExpm, IsTheTrueMatrixExponential) {
  Eigen::MatrixXd S(3, 3);
  S << 0.3, -0.2, 0.1, -0.2, -0.5, 0.4, 0.1, 0.4, 0.2;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  const Eigen::MatrixXd ref = es.eigenvectors() *
                              es.eigenvalues().array().exp().matrix().asDiagonal() *
                              es.eigenvectors().transpose();
  EXPECT_LT((nes::expm(S) - ref).norm(), 1e-12);
  // Not the elementwise exponential.
  EXPECT_GT((nes::expm(S) - Eigen::MatrixXd(S.array().exp())).norm(), 0.1);
  Eigen::MatrixXd W(2, 2);
  W << 0.0, -0.7, 0.7, 0.0;
  Eigen::MatrixXd R(2, 2);
  R << std::cos(0.7), -std::sin(0.7), std::sin(0.7), std::cos(0.7);
  EXPECT_LT((nes::expm(W) - R).norm(), 1e-12);
}

// A rotated, ill-conditioned (1:1000 in scale) ellipsoid in 5-D with its minimum at a known point:
// xNES adapts B to it and reaches the minimum to 1e-6.
TEST(Xnes, ReachesTheMinimumOfARotatedEllipsoid) {
  const int d = 5;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(d, d);
  Rng g(7);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) A(i, j) = g.normal();
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
  Eigen::VectorXd scales(d);
  scales << 1.0, 10.0, 100.0, 300.0, 1000.0;
  Eigen::VectorXd opt(d);
  opt << 0.5, -1.0, 2.0, 0.25, -0.75;
  auto f = [&](const Eigen::VectorXd& x) {
    return (scales.asDiagonal() * Q.transpose() * (x - opt)).squaredNorm();
  };
  nes::SearchDistribution s{Eigen::VectorXd::Zero(d), 1.0, Eigen::MatrixXd::Identity(d, d)};
  nes::Options o;
  o.max_generations = 5000;
  o.x_tol = 1e-10;
  Rng rng(1);
  const nes::Result r = nes::minimize(f, s, o, rng);
  EXPECT_LT((r.best_x - opt).norm(), 1e-6) << "generations " << r.generations;
  EXPECT_LT(r.best_f, 1e-8);
  // The learned shape follows the ellipsoid: B B^T's longest axis lies along the least curved
  // direction.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(r.final.B * r.final.B.transpose());
  EXPECT_GT(std::abs(es.eigenvectors().col(d - 1).dot(Q.col(0))), 0.9);
}

// The 5-D Rosenbrock function (minimum 0 at (1, ..., 1)) from the origin: xNES follows the curved
// valley.
TEST(Xnes, ReachesTheMinimumOfRosenbrock5D) {
  const int d = 5;
  auto f = [](const Eigen::VectorXd& x) {
    double v = 0.0;
    for (int i = 0; i + 1 < x.size(); ++i)
      v += 100.0 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1.0 - x[i], 2);
    return v;
  };
  nes::SearchDistribution s{Eigen::VectorXd::Zero(d), 0.5, Eigen::MatrixXd::Identity(d, d)};
  nes::Options o;
  o.max_generations = 20000;
  o.x_tol = 1e-10;
  Rng rng(3);
  const nes::Result r = nes::minimize(f, s, o, rng);
  EXPECT_LT((r.best_x - Eigen::VectorXd::Ones(d)).norm(), 1e-5) << "generations " << r.generations;
  EXPECT_LT(r.best_f, 1e-9);
}

// SNES on a separable, axis-aligned ellipsoid in 20-D reaches the minimum.
TEST(Snes, ReachesTheMinimumOfASeparableEllipsoid) {
  const int d = 20;
  Eigen::VectorXd opt = Eigen::VectorXd::LinSpaced(d, -1.0, 1.0);
  auto f = [&](const Eigen::VectorXd& x) {
    double v = 0.0;
    for (int i = 0; i < d; ++i) v += std::pow(10.0, 3.0 * i / (d - 1)) * std::pow(x[i] - opt[i], 2);
    return v;
  };
  nes::SearchDistribution s{Eigen::VectorXd::Zero(d), 1.0, Eigen::MatrixXd::Identity(d, d)};
  nes::Options o;
  o.variant = nes::Variant::Snes;
  o.max_generations = 20000;
  o.x_tol = 1e-10;
  Rng rng(5);
  const nes::Result r = nes::minimize(f, s, o, rng);
  EXPECT_LT((r.best_x - opt).norm(), 1e-6) << "generations " << r.generations;
}

// The same seed gives the same search (the optimiser's only randomness is the Rng).
TEST(Xnes, IsDeterministicForASeed) {
  auto f = [](const Eigen::VectorXd& x) { return x.squaredNorm() + std::sin(3.0 * x[0]); };
  nes::SearchDistribution s{Eigen::VectorXd::Constant(3, 2.0), 0.5,
                            Eigen::MatrixXd::Identity(3, 3)};
  nes::Options o;
  o.max_generations = 200;
  Rng a(11), b(11);
  const nes::Result ra = nes::minimize(f, s, o, a), rb = nes::minimize(f, s, o, b);
  EXPECT_EQ(ra.best_x, rb.best_x);
  EXPECT_EQ(ra.best_f, rb.best_f);
}

}  // namespace
