// `skillab solve CONFIG [overrides] --transitions P.npy --rewards R.npy [--gamma G] --output
// policy.csv`: solves a finite MDP given as NPY arrays with the config's learner and writes the
// policy and Q.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "command.hpp"
#include "config_args.hpp"
#include "skillab/components.hpp"
#include "skillab/io.hpp"
#include "skillab/learner.hpp"
#include "skillab/npy.hpp"

namespace {

using skillab::cli::UsageError;

struct SolveArgs {
  skillab::cli::ConfigArgs config;
  std::string transitions;
  std::string rewards;
  std::optional<double> gamma;
  std::string output;
  bool allow_no_data = false;
};

skillab::NpyArray read(const std::string& path, int rank) {
  try {
    return skillab::read_npy(path, {rank});
  } catch (const skillab::NpyError& e) {
    throw UsageError(e.what());
  }
}

// 10 digits in messages (the CSV has every digit: skillab::format_number).
std::string g10(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

int solve(const SolveArgs& a) {
  const auto resolved = a.config.resolve();
  skillab::Components comps(resolved.root, skillab::config_seed(resolved.root),
                            std::filesystem::temp_directory_path() / "skillab-cache");
  auto learner = comps.make<skillab::Learner>("solve");

  const skillab::NpyArray p = read(a.transitions, 3);
  const skillab::NpyArray r = read(a.rewards, 2);
  const std::size_t S = p.shape[0], A = p.shape[1];
  if (S == 0 || A == 0)
    throw UsageError(a.transitions + ": needs at least one state and one action, got shape (" +
                     std::to_string(S) + ", " + std::to_string(A) + ", " +
                     std::to_string(p.shape[2]) + ")");
  if (p.shape[2] != S)
    throw UsageError(a.transitions + ": shape must be (states, actions, states), got (" +
                     std::to_string(S) + ", " + std::to_string(A) + ", " +
                     std::to_string(p.shape[2]) + ")");
  if (r.shape[0] != S || r.shape[1] != A)
    throw UsageError(a.rewards + ": shape must be (states, actions) = (" + std::to_string(S) +
                     ", " + std::to_string(A) + ") to match " + a.transitions + ", got (" +
                     std::to_string(r.shape[0]) + ", " + std::to_string(r.shape[1]) + ")");
  const double gamma = a.gamma.value_or(0.9);
  if (!(gamma >= 0.0 && gamma < 1.0))
    throw UsageError("--gamma must be in [0, 1), got " + g10(gamma));

  for (std::size_t s = 0; s < S; ++s)
    for (std::size_t act = 0; act < A; ++act) {
      double sum = 0.0;
      for (std::size_t s2 = 0; s2 < S; ++s2) {
        const double v = p.at(s, act, s2);
        if (v < 0.0)
          throw UsageError(a.transitions + ": P[" + std::to_string(s) + ", " + std::to_string(act) +
                           ", " + std::to_string(s2) + "] = " + g10(v) + " is negative");
        sum += v;
      }
      const bool one = std::abs(sum - 1.0) <= 1e-6;
      const bool empty = std::abs(sum) <= 1e-6;
      if (!one && !(empty && a.allow_no_data))
        throw UsageError(a.transitions + ": row (state " + std::to_string(s) + ", action " +
                         std::to_string(act) + ") sums to " + g10(sum) + ", not 1" +
                         (empty ? " (an all-zero row means no data: pass --allow-no-data to let "
                                  "the learner's rule handle it)"
                                : ""));
    }

  const auto mdp_size = [](std::size_t n) {
    if (n > 1000000) throw UsageError("the MDP is too large");
    return static_cast<int>(n);
  };
  skillab::FiniteMdp mdp;
  mdp.states = mdp_size(S);
  mdp.actions = mdp_size(A);
  mdp.gamma = gamma;
  mdp.transitions = p.data;
  mdp.rewards = r.data;
  skillab::Solution sol;
  try {
    sol = learner->solve(mdp);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }

  // Rewards too large for γ overflow the values (R = 1e308 gives inf, or NaN in LSPI): that is no
  // solution, whatever the learner says of its convergence; nothing is written.
  for (Eigen::Index s = 0; s < sol.q.rows(); ++s)
    for (Eigen::Index act = 0; act < sol.q.cols(); ++act)
      if (!std::isfinite(sol.q(s, act)))
        throw UsageError("the solution is not finite: Q(state " + std::to_string(s) + ", action " +
                         std::to_string(act) + ") = " + skillab::format_number(sol.q(s, act)) +
                         " (the values overflow: the rewards of " + a.rewards +
                         " are too large for gamma " + skillab::format_number(gamma) +
                         "; scale them down); " + a.output + " was not written");
  if (sol.policy.size() != S)
    throw std::runtime_error("the learner returned a policy of " +
                             std::to_string(sol.policy.size()) + " states, expected " +
                             std::to_string(S));
  std::string csv = "state,action";
  for (std::size_t act = 0; act < A; ++act) csv += ",q" + std::to_string(act);
  csv += "\n";
  for (std::size_t s = 0; s < S; ++s) {
    csv += std::to_string(s) + "," + std::to_string(sol.policy[s]);
    for (std::size_t act = 0; act < A; ++act)
      csv += "," + skillab::format_number(
                       sol.q(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(act)));
    csv += "\n";
  }
  skillab::write_file_atomic(a.output, csv);
  spdlog::info("{} states x {} actions, gamma {}: {} after {} iteration{} -> {}", S, A, gamma,
               sol.converged ? "converged" : "NOT converged", sol.iterations,
               sol.iterations == 1 ? "" : "s", a.output);
  if (!sol.converged)
    spdlog::warn(
        "the learner stopped at its iteration limit before converging; the policy written "
        "is its last one");
  return 0;
}

skillab::cli::Command reg("solve", 45, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub = app.add_subcommand(
      "solve",
      "Solve a finite MDP with the config's learner: P of shape (S, A, S) and R of shape (S, A) as "
      "NPY files. Writes a CSV with one row per state: state, greedy action, then Q(s, a) for each "
      "action. Rows of P must sum to 1 (exit 2 otherwise)");
  auto args = std::make_shared<SolveArgs>();
  args->config.add_to(sub);
  sub->add_option("--transitions", args->transitions, "P(s' | s, a), NPY of shape (S, A, S)")
      ->required();
  sub->add_option("--rewards", args->rewards, "R(s, a), NPY of shape (S, A)")->required();
  sub->add_option("--gamma", args->gamma, "Discount factor in [0, 1) (default 0.9)");
  sub->add_option("--output", args->output, "Output CSV file")->required();
  sub->add_flag("--allow-no-data", args->allow_no_data,
                "Accept all-zero rows of P (no data for that state and action); the learner's "
                "documented rule handles them");
  return [args] { return solve(*args); };
});

}  // namespace
