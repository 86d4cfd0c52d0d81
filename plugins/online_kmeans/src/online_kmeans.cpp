// Clusterer `online_kmeans`: sequential k-means with a fixed number of centres k and a constant
// learning rate η. The first k distinct inputs become the centres; afterwards the nearest centre
// (the winner) stores its estimation error ‖y − v_w‖ and moves by η (y − v_w). The error interface
// is the same as `roc`'s, so the two are interchangeable.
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

struct KMeansConfig {
  int k = 3;
  double learning_rate = 0.01;
  ErrorNodes error_nodes = ErrorNodes::Prototypes;
};

KMeansConfig read_config(const skillab::PluginArgs& args) {
  skillab::ConfigReader r(args.config, args.section);
  KMeansConfig c;
  c.k = static_cast<int>(r.integer("k", 3, skillab::Bounds::range(1, 1000)));
  c.learning_rate = r.number("learning_rate", 0.01, {0.0, 1.0, true, false});
  c.error_nodes = r.text("error_nodes", "prototypes", {"prototypes", "module"}) == "module"
                      ? ErrorNodes::Module
                      : ErrorNodes::Prototypes;
  r.finish();
  return c;
}

struct Centre {
  Eigen::VectorXd v;
  double error = 0.0;
};

class OnlineKMeans final : public skillab::Clusterer {
 public:
  explicit OnlineKMeans(const skillab::PluginArgs& args) : cfg_(read_config(args)) {}

  void initialize(int dim) override {
    if (dim < 1)
      throw std::invalid_argument("online_kmeans: input dimension must be at least 1, got " +
                                  std::to_string(dim));
    dim_ = dim;
    centres_.clear();
    latest_error_ = 0.0;
  }

  skillab::ClusterStep update(const Eigen::VectorXd& y) override {
    check_input(y);
    skillab::ClusterStep step;
    if (!centres_.empty()) {
      double d = 0.0;
      const int w = nearest(y, d);
      Centre& c = centres_[static_cast<std::size_t>(w)];
      c.error = d;
      step.winner = w;
      step.error = d;
      if (static_cast<int>(centres_.size()) < cfg_.k && d > 0.0)
        centres_.push_back({y, 0.0});  // still seeding: a distinct input becomes a centre
      else
        c.v += cfg_.learning_rate * (y - c.v);
    } else {
      centres_.push_back({y, 0.0});
    }
    latest_error_ = step.error;
    step.total_error = total_error();
    return step;
  }

  int assign(const Eigen::VectorXd& y) const override {
    check_input(y);
    if (centres_.empty()) return -1;
    double d;
    return nearest(y, d);
  }

  double distance(const Eigen::VectorXd& y) const override {
    check_input(y);
    if (centres_.empty()) return std::numeric_limits<double>::infinity();
    double d;
    nearest(y, d);
    return d;
  }

  double total_error() const override {
    if (cfg_.error_nodes == ErrorNodes::Module) return latest_error_;
    double s = 0.0;
    for (const auto& c : centres_) s += c.error;
    return s;
  }

  std::vector<Eigen::VectorXd> centers() const override {
    std::vector<Eigen::VectorXd> out;
    for (const auto& c : centres_) out.push_back(c.v);
    return out;
  }

  void save(std::ostream& out) const override {
    skillab::write_header(out, "online_kmeans", 1);
    skillab::write_u64(out, static_cast<std::uint64_t>(cfg_.k));
    skillab::write_f64(out, cfg_.learning_rate);
    skillab::write_u64(out, cfg_.error_nodes == ErrorNodes::Module ? 1 : 0);
    skillab::write_u64(out, static_cast<std::uint64_t>(dim_));
    skillab::write_f64(out, latest_error_);
    skillab::write_u64(out, centres_.size());
    for (const auto& c : centres_) {
      skillab::write_doubles(out, c.v.data(), static_cast<std::size_t>(dim_));
      skillab::write_f64(out, c.error);
    }
  }

  void load(std::istream& in) override {
    skillab::read_header(in, "online_kmeans", 1);
    const auto k = skillab::read_u64(in);
    const double rate = skillab::read_f64(in);
    const auto mode = skillab::read_u64(in);
    if (k != static_cast<std::uint64_t>(cfg_.k))
      throw std::runtime_error("online_kmeans state: written with k = " + std::to_string(k) +
                               ", this configuration has " + std::to_string(cfg_.k));
    if (rate != cfg_.learning_rate)
      throw std::runtime_error(
          "online_kmeans state: written with learning_rate = " + std::to_string(rate) +
          ", this configuration has " + std::to_string(cfg_.learning_rate));
    if (mode != (cfg_.error_nodes == ErrorNodes::Module ? 1u : 0u))
      throw std::runtime_error("online_kmeans state: written with another error_nodes setting");
    const auto dim = skillab::read_u64(in);
    if (dim < 1 || dim > (1u << 24))
      throw std::runtime_error("online_kmeans state: bad dimension " + std::to_string(dim));
    if (dim_ > 0 && static_cast<std::uint64_t>(dim_) != dim)
      throw std::runtime_error("online_kmeans state: written for inputs of " + std::to_string(dim) +
                               " values, initialized for " + std::to_string(dim_));
    const double latest = skillab::read_f64(in);
    const auto n = skillab::read_u64(in);
    if (n > k) throw std::runtime_error("online_kmeans state: more centres than k");
    // Each centre takes dim + 2 words (the values' count, the values and the error): a state
    // claiming more than its bytes can hold is refused before anything is allocated.
    const std::uint64_t need = n * (dim + 2) * 8;
    if (need > skillab::remaining_bytes(in))
      throw std::runtime_error("online_kmeans state: claims " + std::to_string(n) + " centres of " +
                               std::to_string(dim) + " values, which need " + std::to_string(need) +
                               " bytes, but only " + std::to_string(skillab::remaining_bytes(in)) +
                               " are left (corrupt or truncated)");
    std::vector<Centre> centres(n);
    for (auto& c : centres) {
      c.v.resize(static_cast<Eigen::Index>(dim));
      skillab::read_doubles(in, c.v.data(), dim);
      c.error = skillab::read_f64(in);
      if (!c.v.allFinite() || !std::isfinite(c.error))
        throw std::runtime_error("online_kmeans state: corrupt centre values");
    }
    dim_ = static_cast<int>(dim);
    latest_error_ = latest;
    centres_ = std::move(centres);
  }

 private:
  void check_input(const Eigen::VectorXd& y) const {
    if (dim_ < 1) throw std::logic_error("online_kmeans: initialize() or load() must come first");
    if (y.size() != dim_)
      throw std::invalid_argument("online_kmeans: input has " + std::to_string(y.size()) +
                                  " values, expected " + std::to_string(dim_));
    if (!y.allFinite())
      throw std::invalid_argument("online_kmeans: input has a NaN or infinite value");
  }

  // Distances that overflow to +inf (finite values near the largest double) tie at +inf, and
  // the lowest index wins those too: the result is a prototype whenever there is one.
  int nearest(const Eigen::VectorXd& y, double& dist) const {
    int best = -1;
    double best_sq = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < centres_.size(); ++k) {
      const double sq = (centres_[k].v - y).squaredNorm();
      if (best < 0 || sq < best_sq) {
        best_sq = sq;
        best = static_cast<int>(k);
      }
    }
    dist = std::sqrt(best_sq);
    return best;
  }

  const KMeansConfig cfg_;
  int dim_ = 0;
  std::vector<Centre> centres_;
  double latest_error_ = 0.0;
};

}  // namespace

SKILLAB_PLUGIN(skillab::Clusterer, "online_kmeans", "0.1.0", OnlineKMeans)
