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

struct Prototype {
  Eigen::VectorXd v;
  double weight = 0.0;
  double error = 0.0;  // ξ^j: the estimation error stored when this node was last activated
};

class Roc final : public skillab::Clusterer {
 public:
  explicit Roc(const skillab::PluginArgs& args) : cfg_(read_config(args)) {}

  void initialize(int dim) override {
    if (dim < 1)
      throw std::invalid_argument("roc: input dimension must be at least 1, got " +
                                  std::to_string(dim));
    dim_ = dim;
    protos_.clear();
    latest_error_ = 0.0;
    steps_ = 0;
  }

  skillab::ClusterStep update(const Eigen::VectorXd& y) override {
    check_input(y);
    skillab::ClusterStep step;
    const double keep = 1.0 - cfg_.amnesic_rate;
    for (auto& p : protos_) p.weight *= keep;
    if (!protos_.empty()) {
      double d = 0.0;
      const int w = nearest(y, d);
      Prototype& p = protos_[static_cast<std::size_t>(w)];
      p.error = d;
      p.weight += 1.0;
      p.v += (y - p.v) / p.weight;
      step.winner = w;
      step.error = d;
    }
    latest_error_ = step.error;
    if (static_cast<int>(protos_.size()) >= cfg_.max_clusters) merge_closest();
    protos_.push_back({y, cfg_.new_weight, 0.0});
    ++steps_;
    step.total_error = total_error();
    return step;
  }

  int assign(const Eigen::VectorXd& y) const override {
    check_input(y);
    if (protos_.empty()) return -1;
    double d;
    return nearest(y, d);
  }

  double distance(const Eigen::VectorXd& y) const override {
    check_input(y);
    if (protos_.empty()) return std::numeric_limits<double>::infinity();
    double d;
    nearest(y, d);
    return d;
  }

  double total_error() const override {
    if (cfg_.error_nodes == ErrorNodes::Module) return latest_error_;
    double s = 0.0;
    for (const auto& p : protos_) s += p.error;
    return s;
  }

  std::vector<Eigen::VectorXd> centers() const override {
    std::vector<Eigen::VectorXd> out;
    out.reserve(protos_.size());
    for (const auto& p : protos_) out.push_back(p.v);
    return out;
  }

  void save(std::ostream& out) const override {
    skillab::write_header(out, "roc", 1);
    write_config(out);
    skillab::write_u64(out, static_cast<std::uint64_t>(dim_));
    skillab::write_u64(out, steps_);
    skillab::write_f64(out, latest_error_);
    skillab::write_u64(out, protos_.size());
    for (const auto& p : protos_) {
      skillab::write_doubles(out, p.v.data(), static_cast<std::size_t>(dim_));
      skillab::write_f64(out, p.weight);
      skillab::write_f64(out, p.error);
    }
  }

  void load(std::istream& in) override {
    skillab::read_header(in, "roc", 1);
    check_config(in);
    const std::uint64_t dim = skillab::read_u64(in);
    if (dim < 1 || dim > (1u << 24))
      throw std::runtime_error("roc state: bad dimension " + std::to_string(dim));
    if (dim_ > 0 && static_cast<std::uint64_t>(dim_) != dim)
      throw std::runtime_error("roc state: written for inputs of " + std::to_string(dim) +
                               " values, initialized for " + std::to_string(dim_));
    const std::uint64_t steps = skillab::read_u64(in);
    const double latest = skillab::read_f64(in);
    const std::uint64_t n = skillab::read_u64(in);
    if (n > static_cast<std::uint64_t>(cfg_.max_clusters))
      throw std::runtime_error("roc state: " + std::to_string(n) +
                               " prototypes, more than max_clusters");
    // Each prototype takes dim + 3 words (the values' count, the values, weight and error): a
    // state claiming more than its bytes can hold is refused before anything is allocated.
    const std::uint64_t need = n * (dim + 3) * 8;
    if (need > skillab::remaining_bytes(in))
      throw std::runtime_error("roc state: claims " + std::to_string(n) + " prototypes of " +
                               std::to_string(dim) + " values, which need " + std::to_string(need) +
                               " bytes, but only " + std::to_string(skillab::remaining_bytes(in)) +
                               " are left (corrupt or truncated)");
    std::vector<Prototype> protos(n);
    for (auto& p : protos) {
      p.v.resize(static_cast<Eigen::Index>(dim));
      skillab::read_doubles(in, p.v.data(), dim);
      p.weight = skillab::read_f64(in);
      p.error = skillab::read_f64(in);
      if (!p.v.allFinite() || !std::isfinite(p.weight) || !std::isfinite(p.error) || p.weight < 0 ||
          p.error < 0)
        throw std::runtime_error("roc state: corrupt prototype values");
    }
    dim_ = static_cast<int>(dim);
    steps_ = steps;
    latest_error_ = latest;
    protos_ = std::move(protos);
  }

 private:
  void check_input(const Eigen::VectorXd& y) const {
    if (dim_ < 1) throw std::logic_error("roc: initialize() or load() must come first");
    if (y.size() != dim_)
      throw std::invalid_argument("roc: input has " + std::to_string(y.size()) +
                                  " values, expected " + std::to_string(dim_));
    if (!y.allFinite()) throw std::invalid_argument("roc: input has a NaN or infinite value");
  }

  // Nearest prototype (lowest index on ties) and its distance.
  // Distances that overflow to +inf (finite values near the largest double) tie at +inf, and
  // the lowest index wins those too: the result is a prototype whenever there is one.
  int nearest(const Eigen::VectorXd& y, double& dist) const {
    int best = -1;
    double best_sq = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < protos_.size(); ++k) {
      const double sq = (protos_[k].v - y).squaredNorm();
      if (best < 0 || sq < best_sq) {
        best_sq = sq;
        best = static_cast<int>(k);
      }
    }
    dist = std::sqrt(best_sq);
    return best;
  }

  // Merges the two closest prototypes into their weighted mean (weights summed, errors averaged by
  // weight), keeping the lower index.
  void merge_closest() {
    std::size_t bi = 0, bj = 1;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < protos_.size(); ++i)
      for (std::size_t j = i + 1; j < protos_.size(); ++j) {
        const double sq = (protos_[i].v - protos_[j].v).squaredNorm();
        if (sq < best) {
          best = sq;
          bi = i;
          bj = j;
        }
      }
    Prototype& a = protos_[bi];
    const Prototype& b = protos_[bj];
    const double w = a.weight + b.weight;
    if (w > 0) {
      a.v = (a.weight * a.v + b.weight * b.v) / w;
      a.error = (a.weight * a.error + b.weight * b.error) / w;
    } else {
      a.v = 0.5 * (a.v + b.v);
      a.error = 0.5 * (a.error + b.error);
    }
    a.weight = w;
    protos_.erase(protos_.begin() + static_cast<std::ptrdiff_t>(bj));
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
  int dim_ = 0;
  std::vector<Prototype> protos_;
  double latest_error_ = 0.0;
  std::uint64_t steps_ = 0;
};

}  // namespace

SKILLAB_PLUGIN(skillab::Clusterer, "roc", "0.1.0", Roc)
