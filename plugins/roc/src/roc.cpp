// Clusterer `roc`: robust online clustering (Guedalia, London, Werman 1999) as used by Curious Dr.
// MISFA. Per input y: the nearest prototype (the winner) stores its estimation error ‖y − v_w‖ and
// moves towards y; when N_max prototypes exist the two closest merge; a new prototype is made at y.
// Weights are amnesic: every step each weight is multiplied by (1 − β), so a cluster's centre is an
// exponentially weighted mean of its inputs and unvisited clusters lose influence.
#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "skillab/clusterer.hpp"
#include "skillab/config.hpp"
#include "skillab/io.hpp"
#include "skillab/prototype_set.hpp"

namespace {

enum class ErrorNodes { Prototypes, Module };

struct RocConfig {
  int max_clusters = 3;        // N_max
  double amnesic_rate = 0.01;  // β
  double new_weight = 1.0;     // weight of the prototype made at the latest input
  ErrorNodes error_nodes = ErrorNodes::Module;
};

RocConfig read_config(const skillab::PluginArgs& args) {
  skillab::ConfigReader r(args.config, args.section);
  RocConfig c;
  c.max_clusters = static_cast<int>(r.integer("max_clusters", 3, skillab::Bounds::range(2, 1000)));
  c.amnesic_rate = r.number("amnesic_rate", 0.01, {0.0, 1.0, false, true});
  c.new_weight = r.number("new_weight", 1.0, skillab::Bounds::positive());
  c.error_nodes = r.text("error_nodes", "module", {"prototypes", "module"}) == "module"
                      ? ErrorNodes::Module
                      : ErrorNodes::Prototypes;
  r.finish();
  return c;
}

using skillab::Prototype;

class Roc final : public skillab::Clusterer {
 public:
  explicit Roc(const skillab::PluginArgs& args) : cfg_(read_config(args)) {}

  void initialize(int dim) override {
    set_.initialize(dim);
    steps_ = 0;
  }

  skillab::ClusterStep update(const Eigen::VectorXd& y) override {
    set_.check_input(y);
    auto& protos = set_.items;
    skillab::ClusterStep step;
    const double keep = 1.0 - cfg_.amnesic_rate;
    for (auto& p : protos) p.weight *= keep;
    if (!protos.empty()) {
      double d = 0.0;
      const int w = set_.nearest(y, d);
      Prototype& p = protos[static_cast<std::size_t>(w)];
      p.error = d;
      p.weight += 1.0;
      p.v += (y - p.v) / p.weight;
      step.winner = w;
      step.error = d;
    }
    set_.latest_error = step.error;
    if (static_cast<int>(protos.size()) >= cfg_.max_clusters) merge_closest();
    protos.push_back({y, cfg_.new_weight, 0.0});
    ++steps_;
    step.total_error = total_error();
    return step;
  }

  int assign(const Eigen::VectorXd& y) const override { return set_.assign(y); }
  double distance(const Eigen::VectorXd& y) const override { return set_.distance(y); }
  double total_error() const override {
    return set_.total_error(cfg_.error_nodes == ErrorNodes::Module);
  }
  std::vector<Eigen::VectorXd> centers() const override { return set_.centers(); }

  void save(std::ostream& out) const override {
    skillab::write_header(out, "roc", 1);
    write_config(out);
    skillab::write_u64(out, static_cast<std::uint64_t>(set_.dim()));
    skillab::write_u64(out, steps_);
    skillab::write_f64(out, set_.latest_error);
    set_.write(out, true);
  }

  void load(std::istream& in) override {
    skillab::read_header(in, "roc", 1);
    check_config(in);
    const std::uint64_t dim = set_.read_dim(in);
    const std::uint64_t steps = skillab::read_u64(in);
    const double latest = skillab::read_f64(in);
    auto protos = set_.read(in, dim, static_cast<std::uint64_t>(cfg_.max_clusters), true);
    steps_ = steps;
    set_.commit(dim, latest, std::move(protos));
  }

 private:
  // Merges the two closest prototypes into their weighted mean (weights summed, errors averaged by
  // weight), keeping the lower index.
  void merge_closest() {
    auto& protos = set_.items;
    std::size_t bi = 0, bj = 1;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < protos.size(); ++i)
      for (std::size_t j = i + 1; j < protos.size(); ++j) {
        const double sq = (protos[i].v - protos[j].v).squaredNorm();
        if (sq < best) {
          best = sq;
          bi = i;
          bj = j;
        }
      }
    Prototype& a = protos[bi];
    const Prototype& b = protos[bj];
    const double w = a.weight + b.weight;
    if (w > 0) {
      a.v = (a.weight * a.v + b.weight * b.v) / w;
      a.error = (a.weight * a.error + b.weight * b.error) / w;
    } else {
      a.v = 0.5 * (a.v + b.v);
      a.error = 0.5 * (a.error + b.error);
    }
    a.weight = w;
    protos.erase(protos.begin() + static_cast<std::ptrdiff_t>(bj));
  }

  void write_config(std::ostream& out) const {
    skillab::write_u64(out, static_cast<std::uint64_t>(cfg_.max_clusters));
    skillab::write_f64(out, cfg_.amnesic_rate);
    skillab::write_f64(out, cfg_.new_weight);
    skillab::write_u64(out, cfg_.error_nodes == ErrorNodes::Module ? 1 : 0);
  }
  void check_config(std::istream& in) const {
    const auto n = skillab::read_u64(in);
    const double beta = skillab::read_f64(in);
    const double w0 = skillab::read_f64(in);
    const auto mode = skillab::read_u64(in);
    auto mismatch = [](const std::string& key, const std::string& saved, const std::string& now) {
      throw std::runtime_error("roc state: written with " + key + " = " + saved +
                               ", this configuration has " + now);
    };
    if (n != static_cast<std::uint64_t>(cfg_.max_clusters))
      mismatch("max_clusters", std::to_string(n), std::to_string(cfg_.max_clusters));
    if (beta != cfg_.amnesic_rate)
      mismatch("amnesic_rate", std::to_string(beta), std::to_string(cfg_.amnesic_rate));
    if (w0 != cfg_.new_weight)
      mismatch("new_weight", std::to_string(w0), std::to_string(cfg_.new_weight));
    const std::uint64_t want = cfg_.error_nodes == ErrorNodes::Module ? 1 : 0;
    if (mode != want)
      mismatch("error_nodes", mode ? "module" : "prototypes", want ? "module" : "prototypes");
  }

  const RocConfig cfg_;
  skillab::PrototypeSet set_{"roc"};
  std::uint64_t steps_ = 0;
};

}  // namespace

SKILLAB_PLUGIN(skillab::Clusterer, "roc", "0.1.0", Roc)
