// Exponential natural evolution strategies (xNES, Glasmachers et al. 2010) and its separable
// variant (SNES), minimising a black-box cost. Randomness comes only from the caller's
// skillab::Rng.
#pragma once

#include <cstdint>
#include <functional>

#include <Eigen/Core>

#include "skillab/rng.hpp"

namespace skillab::nes {

/// The search distribution N(mu, sigma^2 B B^T). For SNES, B is diagonal and sigma is 1 (the
/// per-coordinate step sizes live on B's diagonal).
struct SearchDistribution {
  Eigen::VectorXd mu;
  double sigma = 1.0;
  Eigen::MatrixXd B;  ///< d x d; det(B) = 1 is kept by xNES's updates when it starts so
};

enum class Variant { Xnes, Snes };

struct Options {
  Variant variant = Variant::Xnes;
  int population = 0;          ///< lambda; 0 = 4 + floor(3 ln d)
  double eta_mu = 1.0;         ///< learning rate of the mean
  double eta_sigma = 0.0;      ///< 0 = the default of the variant (Glasmachers et al. 2010; Schaul et al. 2011)
  double eta_B = 0.0;          ///< 0 = the default 0.6 (3 + ln d) / (d sqrt d) (xNES only)
  int max_generations = 1000;  ///< hard stop
  double x_tol = 1e-9;         ///< stop when every coordinate's standard deviation falls below it
  double f_target = -1e300;    ///< stop when a sample's cost is at or below it
};

struct Result {
  Eigen::VectorXd best_x;  ///< the best point evaluated (a sample or the final mean)
  double best_f = 0.0;
  SearchDistribution final;  ///< the distribution at the stop (for warm starts)
  int generations = 0;
  std::int64_t evaluations = 0;
};

/// lambda = 4 + floor(3 ln d).
int default_population(int d);
/// Rank-based utilities u_k = max(0, ln(lambda/2 + 1) - ln k) / sum - 1/lambda, k = 1 (best) ..
/// lambda.
Eigen::VectorXd utilities(int lambda);
/// Matrix exponential (Pade approximation with scaling and squaring, Eigen's MatrixFunctions).
Eigen::MatrixXd expm(const Eigen::MatrixXd& A);

/// Minimises `f` from the distribution `start`. `f` must return a finite number or +inf.
Result minimize(const std::function<double(const Eigen::VectorXd&)>& f,
                const SearchDistribution& start, const Options& options, Rng& rng);

}  // namespace skillab::nes
