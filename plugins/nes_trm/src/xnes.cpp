// xNES and SNES: the update rules of the papers (Glasmachers et al. 2010; Schaul et
// al. 2011).
#include "xnes.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <unsupported/Eigen/MatrixFunctions>

namespace skillab::nes {

int default_population(int d) {
  return 4 + static_cast<int>(std::floor(3.0 * std::log(static_cast<double>(std::max(d, 1)))));
}

Eigen::VectorXd utilities(int lambda) {
  Eigen::VectorXd u(lambda);
  const double top = std::log(lambda / 2.0 + 1.0);
  for (int k = 0; k < lambda; ++k) u[k] = std::max(0.0, top - std::log(k + 1.0));
  u /= u.sum();
  u.array() -= 1.0 / lambda;
  return u;
}

Eigen::MatrixXd expm(const Eigen::MatrixXd& A) { return A.exp(); }

Result minimize(const std::function<double(const Eigen::VectorXd&)>& f,
                const SearchDistribution& start, const Options& o, Rng& rng) {
  const int d = static_cast<int>(start.mu.size());
  if (d == 0) throw std::invalid_argument("xNES: empty search space");
  if (start.B.rows() != d || start.B.cols() != d)
    throw std::invalid_argument("xNES: B must be d x d");
  const int lambda = o.population > 0 ? o.population : default_population(d);
  const double ln_d = std::log(static_cast<double>(d));
  const double sqrt_d = std::sqrt(static_cast<double>(d));
  const bool separable = o.variant == Variant::Snes;
  const double eta_sigma = o.eta_sigma > 0.0 ? o.eta_sigma
                           : separable       ? 0.6 * (3.0 + ln_d) / (3.0 * sqrt_d)
                                             : 0.6 * (3.0 + ln_d) / (d * sqrt_d);
  const double eta_B = o.eta_B > 0.0 ? o.eta_B : 0.6 * (3.0 + ln_d) / (d * sqrt_d);
  const Eigen::VectorXd u = utilities(lambda);

  Result r;
  SearchDistribution dist = start;
  if (separable) {
    // SNES keeps per-coordinate step sizes on B's diagonal.
    Eigen::VectorXd s = (dist.sigma * dist.B.diagonal()).cwiseAbs();
    dist.B = s.asDiagonal();
    dist.sigma = 1.0;
  }
  r.best_x = dist.mu;
  r.best_f = f(dist.mu);
  r.evaluations = 1;

  Eigen::MatrixXd Z(d, lambda), X(d, lambda);
  std::vector<double> fit(static_cast<std::size_t>(lambda));
  std::vector<int> order(static_cast<std::size_t>(lambda));
  Eigen::VectorXd grad_delta(d);
  Eigen::MatrixXd grad_M(d, d);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(d, d);

  for (int gen = 0; gen < o.max_generations; ++gen) {
    for (int k = 0; k < lambda; ++k)
      for (int i = 0; i < d; ++i) Z(i, k) = rng.normal();
    X = (dist.sigma * dist.B * Z).colwise() + dist.mu;
    for (int k = 0; k < lambda; ++k) {
      const double v = f(X.col(k));
      fit[static_cast<std::size_t>(k)] = std::isnan(v) ? INFINITY : v;
      if (fit[static_cast<std::size_t>(k)] < r.best_f) {
        r.best_f = fit[static_cast<std::size_t>(k)];
        r.best_x = X.col(k);
      }
    }
    r.evaluations += lambda;
    std::iota(order.begin(), order.end(), 0);
    // Stable sort: ties keep sample order, so runs are reproducible.
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return fit[static_cast<std::size_t>(a)] < fit[static_cast<std::size_t>(b)];
    });

    grad_delta.setZero();
    for (int k = 0; k < lambda; ++k) grad_delta += u[k] * Z.col(order[static_cast<std::size_t>(k)]);
    if (separable) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(d);
      for (int k = 0; k < lambda; ++k)
        g += u[k] * (Z.col(order[static_cast<std::size_t>(k)]).array().square() - 1.0).matrix();
      dist.mu += o.eta_mu * dist.B.diagonal().cwiseProduct(grad_delta);
      for (int i = 0; i < d; ++i) dist.B(i, i) *= std::exp(0.5 * eta_sigma * g[i]);
    } else {
      grad_M.setZero();
      for (int k = 0; k < lambda; ++k) {
        const auto z = Z.col(order[static_cast<std::size_t>(k)]);
        grad_M.noalias() += u[k] * (z * z.transpose() - I);
      }
      const double grad_sigma = grad_M.trace() / d;
      const Eigen::MatrixXd grad_B = grad_M - grad_sigma * I;
      dist.mu += o.eta_mu * dist.sigma * dist.B * grad_delta;
      dist.sigma *= std::exp(0.5 * eta_sigma * grad_sigma);
      dist.B = dist.B * expm(0.5 * eta_B * grad_B);
    }
    r.generations = gen + 1;
    if (r.best_f <= o.f_target) break;
    const double spread = separable
                              ? dist.B.diagonal().cwiseAbs().maxCoeff()
                              : dist.sigma * std::sqrt(dist.B.rowwise().squaredNorm().maxCoeff());
    if (spread < o.x_tol) break;
  }
  const double fm = f(dist.mu);
  ++r.evaluations;
  if (fm <= r.best_f) {
    r.best_f = fm;
    r.best_x = dist.mu;
  }
  r.final = dist;
  return r;
}

}  // namespace skillab::nes
