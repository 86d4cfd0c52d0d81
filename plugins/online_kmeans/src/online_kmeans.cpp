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
#include "skillab/prototype_set.hpp"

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

class OnlineKMeans final : public skillab::Clusterer {
 public:
  explicit OnlineKMeans(const skillab::PluginArgs& args) : cfg_(read_config(args)) {}

  void initialize(int dim) override { set_.initialize(dim); }

  skillab::ClusterStep update(const Eigen::VectorXd& y) override {
    set_.check_input(y);
    auto& centres = set_.items;
    skillab::ClusterStep step;
    if (!centres.empty()) {
      double d = 0.0;
      const int w = set_.nearest(y, d);
      skillab::Prototype& c = centres[static_cast<std::size_t>(w)];
      c.error = d;
      step.winner = w;
      step.error = d;
      if (static_cast<int>(centres.size()) < cfg_.k && d > 0.0)
        centres.push_back({y, 0.0, 0.0});  // still seeding: a distinct input becomes a centre
      else
        c.v += cfg_.learning_rate * (y - c.v);
    } else {
      centres.push_back({y, 0.0, 0.0});
    }
    set_.latest_error = step.error;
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
    skillab::write_header(out, "online_kmeans", 1);
    skillab::write_u64(out, static_cast<std::uint64_t>(cfg_.k));
    skillab::write_f64(out, cfg_.learning_rate);
    skillab::write_u64(out, cfg_.error_nodes == ErrorNodes::Module ? 1 : 0);
    skillab::write_u64(out, static_cast<std::uint64_t>(set_.dim()));
    skillab::write_f64(out, set_.latest_error);
    set_.write(out, false);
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
    const auto dim = set_.read_dim(in);
    const double latest = skillab::read_f64(in);
    set_.commit(dim, latest, set_.read(in, dim, k, false));
  }

 private:
  const KMeansConfig cfg_;
  skillab::PrototypeSet set_{"online_kmeans"};
};

}  // namespace

SKILLAB_PLUGIN(skillab::Clusterer, "online_kmeans", "0.1.0", OnlineKMeans)
