// The residual module encoder (residual_encoder.hpp): running covariances of the frame with the
// earlier modules' outputs, and the inner encoder trained on what they leave.
#include "skillab/residual_encoder.hpp"

#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "skillab/io.hpp"

namespace skillab {

namespace {

constexpr std::string_view kTag = "skillab residual encoder";
constexpr std::uint64_t kVersion = 1;

std::string state_of(const Encoder& e) {
  std::ostringstream s(std::ios::binary);
  e.save(s);
  return s.str();
}

std::string read_blob(std::istream& in, const char* what) {
  const std::uint64_t left = remaining_bytes(in);
  try {
    return read_string(in, left);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("residual encoder state: ") + what + ": " + e.what());
  }
}

}  // namespace

ResidualEncoder::ResidualEncoder(std::shared_ptr<Encoder> inner,
                                 std::vector<std::shared_ptr<Encoder>> earlier)
    : inner_(std::move(inner)), earlier_(std::move(earlier)) {
  if (!inner_) throw std::invalid_argument("residual encoder: no inner encoder");
  if (earlier_.empty()) throw std::invalid_argument("residual encoder: no earlier module");
  for (const auto& e : earlier_) {
    if (!e) throw std::invalid_argument("residual encoder: an earlier module has no encoder");
    m_ += e->output_dim();
  }
}

void ResidualEncoder::initialize(int input_dim) {
  for (const auto& e : earlier_)
    if (e->input_dim() != input_dim)
      throw std::invalid_argument("residual encoder: an earlier module expects " +
                                  std::to_string(e->input_dim()) + " inputs, this one " +
                                  std::to_string(input_dim));
  inner_->initialize(input_dim);
  n_ = 0;
  mean_x_ = Eigen::VectorXd::Zero(input_dim);
  mean_y_ = Eigen::VectorXd::Zero(m_);
  cxy_ = Eigen::MatrixXd::Zero(input_dim, m_);
  cyy_ = Eigen::MatrixXd::Zero(m_, m_);
  b_ = Eigen::MatrixXf::Zero(input_dim, m_);
}

Eigen::VectorXd ResidualEncoder::earlier_outputs(const Eigen::Ref<const Eigen::VectorXf>& x) const {
  Eigen::VectorXd y(m_);
  int k = 0;
  for (const auto& e : earlier_) {
    const Eigen::VectorXd ye = e->encode(x);
    y.segment(k, ye.size()) = ye;
    k += static_cast<int>(ye.size());
  }
  return y;
}

void ResidualEncoder::recompute() {
  if (n_ < 2) return;
  // A small ridge keeps B finite when an earlier output is constant on this stream (then it
  // explains nothing here, and B's column for it stays near 0).
  const double ridge = 1e-9 * (cyy_.trace() / m_) + 1e-12;
  const Eigen::MatrixXd reg = cyy_ + ridge * Eigen::MatrixXd::Identity(m_, m_);
  b_ = reg.ldlt().solve(cxy_.transpose()).transpose().cast<float>();
}

Eigen::VectorXf ResidualEncoder::residual(const Eigen::Ref<const Eigen::VectorXf>& x) const {
  const Eigen::VectorXf dy = (earlier_outputs(x) - mean_y_).cast<float>();
  return x - b_ * dy;
}

Eigen::VectorXd ResidualEncoder::update(const Eigen::Ref<const Eigen::VectorXf>& x,
                                        bool continues) {
  const Eigen::VectorXd y = earlier_outputs(x);
  // Welford's co-moments: C += (dx (y − ȳ_new)ᵀ − C) / n, a population covariance.
  ++n_;
  const double inv = 1.0 / static_cast<double>(n_);
  const Eigen::VectorXd dx = x.cast<double>() - mean_x_;
  mean_x_ += dx * inv;
  const Eigen::VectorXd dy_old = y - mean_y_;
  mean_y_ += dy_old * inv;
  const Eigen::VectorXd dy_new = y - mean_y_;
  cxy_ += (dx * dy_new.transpose() - cxy_) * inv;
  cyy_ += (dy_old * dy_new.transpose() - cyy_) * inv;
  recompute();
  const Eigen::VectorXf xr = x - b_ * (y - mean_y_).cast<float>();
  return inner_->update(xr, continues);
}

Eigen::VectorXd ResidualEncoder::encode(const Eigen::Ref<const Eigen::VectorXf>& x) const {
  return inner_->encode(residual(x));
}

void ResidualEncoder::save(std::ostream& out) const {
  write_header(out, kTag, kVersion);
  write_u64(out, earlier_.size());
  for (const auto& e : earlier_) write_string(out, state_of(*e));
  write_u64(out, static_cast<std::uint64_t>(n_));
  write_u64(out, static_cast<std::uint64_t>(mean_x_.size()));
  write_u64(out, static_cast<std::uint64_t>(m_));
  write_doubles(out, mean_x_.data(), static_cast<std::size_t>(mean_x_.size()));
  write_doubles(out, mean_y_.data(), static_cast<std::size_t>(mean_y_.size()));
  write_doubles(out, cxy_.data(), static_cast<std::size_t>(cxy_.size()));
  write_doubles(out, cyy_.data(), static_cast<std::size_t>(cyy_.size()));
  write_string(out, state_of(*inner_));
  if (!out) throw std::runtime_error("residual encoder: writing the state failed");
}

void ResidualEncoder::read_statistics(std::istream& in) {
  n_ = static_cast<std::int64_t>(read_u64(in));
  const std::uint64_t d = read_u64(in);
  const std::uint64_t m = read_u64(in);
  if (m != static_cast<std::uint64_t>(m_))
    throw std::runtime_error("residual encoder state: " + std::to_string(m) +
                             " earlier outputs, the earlier modules give " + std::to_string(m_));
  // Sizes are checked against the bytes left before anything is allocated for them.
  if (d == 0 || d * (m + 1) * 8 > remaining_bytes(in))
    throw std::runtime_error("residual encoder state: corrupt or truncated (" + std::to_string(d) +
                             " inputs claimed)");
  const auto di = static_cast<Eigen::Index>(d);
  mean_x_.resize(di);
  mean_y_.resize(m_);
  cxy_.resize(di, m_);
  cyy_.resize(m_, m_);
  read_doubles(in, mean_x_.data(), d);
  read_doubles(in, mean_y_.data(), m);
  read_doubles(in, cxy_.data(), d * m);
  read_doubles(in, cyy_.data(), m * m);
  b_ = Eigen::MatrixXf::Zero(di, m_);
  recompute();
}

void ResidualEncoder::load(std::istream& in) {
  read_header(in, kTag, kVersion);
  const std::uint64_t k = read_u64(in);
  if (k != earlier_.size())
    throw std::runtime_error("residual encoder state: " + std::to_string(k) +
                             " earlier modules, this encoder has " +
                             std::to_string(earlier_.size()));
  for (const auto& e : earlier_)
    if (read_blob(in, "an earlier module") != state_of(*e))
      throw std::runtime_error(
          "residual encoder state: written over other earlier modules than this encoder's");
  read_rest(in);
}

void ResidualEncoder::read_rest(std::istream& in) {
  read_statistics(in);
  std::istringstream is(read_blob(in, "the inner encoder"), std::ios::binary);
  inner_->load(is);
  if (inner_->input_dim() != mean_x_.size())
    throw std::runtime_error("residual encoder state: the inner encoder expects " +
                             std::to_string(inner_->input_dim()) + " inputs, the statistics " +
                             std::to_string(mean_x_.size()));
  for (const auto& e : earlier_)
    if (e->input_dim() != inner_->input_dim())
      throw std::runtime_error("residual encoder state: an earlier module expects another input");
}

bool ResidualEncoder::is_residual_state(std::istream& in) {
  const auto pos = in.tellg();
  char len[8];
  std::string tag(kTag.size(), '\0');
  bool yes = false;
  if (in.read(len, 8)) {
    std::uint64_t n = 0;
    for (int i = 7; i >= 0; --i) n = (n << 8) | static_cast<unsigned char>(len[i]);
    if (n == kTag.size() && in.read(tag.data(), static_cast<std::streamsize>(tag.size())))
      yes = tag == kTag;
  }
  in.clear();
  in.seekg(pos);
  return yes;
}

std::shared_ptr<Encoder> load_module_encoder(const ResidualEncoder::Factory& make,
                                             std::istream& in) {
  if (!ResidualEncoder::is_residual_state(in)) {
    auto e = make(false);
    e->load(in);
    return e;
  }
  read_header(in, kTag, kVersion);
  const std::uint64_t k = read_u64(in);
  if (k == 0 || k > 1000) throw std::runtime_error("residual encoder state: corrupt module count");
  std::vector<std::shared_ptr<Encoder>> earlier;
  for (std::uint64_t i = 0; i < k; ++i) {
    std::istringstream es(read_blob(in, "an earlier module"), std::ios::binary);
    earlier.push_back(load_module_encoder(make, es));
  }
  auto r = std::make_shared<ResidualEncoder>(make(true), std::move(earlier));
  r->read_rest(in);
  return r;
}

}  // namespace skillab
