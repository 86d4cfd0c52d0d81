// Renderer `osmesa`: draws a SceneView with offscreen OpenGL (OSMesa, legacy fixed-function
// pipeline).
//
// One OSMesa context per instance, created in the constructor and reused. All cameras of a scene
// are drawn into one tall colour buffer (camera i in rows [i*height, (i+1)*height), top row first),
// so a frame needs a single glFinish(). The buffer's red channel is the gray image: every surface
// is gray, so R = G = B.
//
// Never link glvnd's libGL/libOpenGL or GLU into this plugin: the GL entry points must resolve to
// OSMesa's.
#define GL_GLEXT_PROTOTYPES 1  // OpenGL 1.5 buffer objects; OSMesa exports them
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skillab/config.hpp"
#include "skillab/plugin.hpp"
#include "skillab/renderer.hpp"
#include "skillab/rng.hpp"
#include "skillab/scene.hpp"
#include "skillab/state_io.hpp"

namespace skillab {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Aborts on a broken internal invariant (always on, also in Release builds).
#define SKILLAB_OSMESA_CHECK(cond, msg)                                                           \
  do {                                                                                            \
    if (!(cond)) {                                                                                \
      std::fprintf(stderr, "renderer osmesa: internal check failed: %s (%s:%d)\n", msg, __FILE__, \
                   __LINE__);                                                                     \
      std::abort();                                                                               \
    }                                                                                             \
  } while (0)

struct OsmesaConfig {
  int width = 100;               ///< pixels per camera image
  int height = 75;               ///< pixels per camera image
  int cameras = 2;               ///< cameras a scene must have
  double fov_y_deg = 0.0;        ///< > 0: overrides every Camera::fov_y_deg
  double ambient = 0.35;         ///< ambient light intensity
  double diffuse = 0.65;         ///< directional light intensity
  double noise_stddev = 0.0;     ///< Gaussian pixel noise, in [0, 1] gray units
  double near_clip = 0.01;       ///< metres
  double far_clip = 20.0;        ///< metres
  int cylinder_segments = 64;    ///< most facets around a cylinder
  int sphere_segments = 48;      ///< most facets around a sphere (half as many from pole to pole)
  double facet_error_px = 0.25;  ///< largest outline-to-facet gap, pixels; 0 = always most
};

OsmesaConfig read_config(ConfigReader& r) {
  OsmesaConfig c;
  c.width = static_cast<int>(r.integer("width", c.width, Bounds::range(1, 4096)));
  c.height = static_cast<int>(r.integer("height", c.height, Bounds::range(1, 4096)));
  c.cameras = static_cast<int>(r.integer("cameras", c.cameras, Bounds::range(1, 64)));
  c.fov_y_deg = r.number("fov_y_deg", c.fov_y_deg, Bounds{0.0, 180.0, false, true});
  c.ambient = r.number("ambient", c.ambient, Bounds::range(0.0, 1.0));
  c.diffuse = r.number("diffuse", c.diffuse, Bounds::range(0.0, 1.0));
  c.noise_stddev = r.number("noise_stddev", c.noise_stddev, Bounds::range(0.0, 1.0));
  c.near_clip = r.number("near_clip", c.near_clip, Bounds::positive());
  c.far_clip = r.number("far_clip", c.far_clip, Bounds::positive());
  c.cylinder_segments =
      static_cast<int>(r.integer("cylinder_segments", c.cylinder_segments, Bounds::range(3, 1024)));
  c.sphere_segments =
      static_cast<int>(r.integer("sphere_segments", c.sphere_segments, Bounds::range(4, 1024)));
  c.facet_error_px = r.number("facet_error_px", c.facet_error_px, Bounds::range(0.0, 100.0));
  if (c.far_clip <= c.near_clip) {
    r.fail("far_clip", "far_clip (" + std::to_string(c.far_clip) + ") must exceed near_clip (" +
                           std::to_string(c.near_clip) + ")");
  }
  r.finish();
  return c;
}

/// Column-major view matrix of a camera (the classic gluLookAt). Throws on a degenerate camera.
Eigen::Matrix4d look_at(const Camera& cam) {
  const Eigen::Vector3d eye = cam.position;
  Eigen::Vector3d f = cam.target - eye;
  if (!eye.allFinite() || !cam.target.allFinite() || !cam.up.allFinite() || f.norm() < 1e-12) {
    throw std::invalid_argument(
        "renderer osmesa: camera '" + cam.name +
        "' has no viewing direction (position equals target, or not finite)");
  }
  f.normalize();
  Eigen::Vector3d s = f.cross(cam.up);
  if (s.norm() < 1e-9 * std::max(1.0, cam.up.norm())) {
    throw std::invalid_argument("renderer osmesa: camera '" + cam.name +
                                "' has an up vector parallel to its viewing direction (or zero)");
  }
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

/// Column-major perspective projection (the classic gluPerspective / glFrustum).
Eigen::Matrix4d perspective(double fov_y_deg, double aspect, double near, double far) {
  const double t = 1.0 / std::tan(0.5 * fov_y_deg * kPi / 180.0);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (far + near) / (near - far);
  p(2, 3) = 2.0 * far * near / (near - far);
  p(3, 2) = -1.0;
  return p;
}

/// A triangle mesh: interleaved position and normal (6 floats a vertex), counter-clockwise
/// triangles seen from outside.
struct Mesh {
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  std::uint32_t add(float x, float y, float z, float nx, float ny, float nz) {
    vertices.insert(vertices.end(), {x, y, z, nx, ny, nz});
    return static_cast<std::uint32_t>(vertices.size() / 6 - 1);
  }
  void tri(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    indices.insert(indices.end(), {a, b, c});
  }
};

/// The cube [-1, 1]^3 with flat faces.
Mesh unit_box() {
  // Each face: normal, then four corners counter-clockwise around it.
  static const float faces[6][5][3] = {
      {{1, 0, 0}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}},
      {{-1, 0, 0}, {-1, 1, -1}, {-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}},
      {{0, 1, 0}, {1, 1, -1}, {-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}},
      {{0, -1, 0}, {-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}},
      {{0, 0, 1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},
      {{0, 0, -1}, {-1, 1, -1}, {1, 1, -1}, {1, -1, -1}, {-1, -1, -1}},
  };
  Mesh m;
  for (const auto& f : faces) {
    std::uint32_t v[4];
    for (int k = 0; k < 4; ++k)
      v[k] = m.add(f[k + 1][0], f[k + 1][1], f[k + 1][2], f[0][0], f[0][1], f[0][2]);
    m.tri(v[0], v[1], v[2]);
    m.tri(v[0], v[2], v[3]);
  }
  return m;
}

/// Radius 1, axis z, z in [-1, 1]: a smooth side of `segments` facets and flat caps.
Mesh unit_cylinder(int segments) {
  Mesh m;
  std::vector<float> c(segments), s(segments);
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * kPi * i / segments;
    c[i] = static_cast<float>(std::cos(a));
    s[i] = static_cast<float>(std::sin(a));
  }
  std::vector<std::uint32_t> top(segments), bot(segments), cap_top(segments), cap_bot(segments);
  for (int i = 0; i < segments; ++i) {
    top[i] = m.add(c[i], s[i], 1, c[i], s[i], 0);
    bot[i] = m.add(c[i], s[i], -1, c[i], s[i], 0);
    cap_top[i] = m.add(c[i], s[i], 1, 0, 0, 1);
    cap_bot[i] = m.add(c[i], s[i], -1, 0, 0, -1);
  }
  const std::uint32_t ct = m.add(0, 0, 1, 0, 0, 1), cb = m.add(0, 0, -1, 0, 0, -1);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    m.tri(top[i], bot[i], bot[j]);
    m.tri(top[i], bot[j], top[j]);
    m.tri(ct, cap_top[i], cap_top[j]);
    m.tri(cb, cap_bot[j], cap_bot[i]);
  }
  return m;
}

/// The unit sphere: `slices` facets around z, `stacks` from pole to pole, smooth normals.
Mesh unit_sphere(int slices, int stacks) {
  Mesh m;
  std::vector<std::uint32_t> grid((stacks + 1) * slices);
  for (int j = 0; j <= stacks; ++j) {
    const double t = kPi * j / stacks - 0.5 * kPi;
    for (int i = 0; i < slices; ++i) {
      const double a = 2.0 * kPi * i / slices;
      const auto x = static_cast<float>(std::cos(t) * std::cos(a));
      const auto y = static_cast<float>(std::cos(t) * std::sin(a));
      const auto z = static_cast<float>(std::sin(t));
      grid[j * slices + i] = m.add(x, y, z, x, y, z);
    }
  }
  for (int j = 0; j < stacks; ++j) {
    for (int i = 0; i < slices; ++i) {
      const int k = (i + 1) % slices;
      const std::uint32_t ll = grid[j * slices + i], lr = grid[j * slices + k];
      const std::uint32_t ul = grid[(j + 1) * slices + i], ur = grid[(j + 1) * slices + k];
      if (j > 0) m.tri(ul, ll, lr);           // not at the south pole
      if (j + 1 < stacks) m.tri(ul, lr, ur);  // not at the north pole
    }
  }
  return m;
}

/// Tessellation levels (facets around): 8, 12, 16, 24, ... up to `most`, which is always the last.
std::vector<int> facet_levels(int most) {
  std::vector<int> levels;
  for (int n = 8; n < most; n = n * 3 / 2 + (n * 3 / 2) % 2) levels.push_back(n);
  levels.push_back(most);
  return levels;
}

/// Facets needed so that a circle of `radius_px` pixels differs from its inscribed polygon by at
/// most `error_px` (the sagitta r (1 - cos(pi / n))).
double facets_needed(double radius_px, double error_px) {
  if (error_px <= 0.0) return 1e9;
  if (radius_px <= error_px) return 3.0;
  return kPi / std::acos(1.0 - error_px / radius_px);
}

/// Standard normal deviates by Marsaglia and Tsang's ziggurat (128 layers) on the bits of the
/// renderer's Rng: exact in distribution; a frame of noise costs about 40 % of what Rng::normal()
/// (the polar method) costs.
class Ziggurat {
 public:
  Ziggurat() {
    const double m1 = 2147483648.0;  // 2^31
    double dn = kR, tn = dn;
    const double q = kV / std::exp(-0.5 * dn * dn);
    kn_[0] = static_cast<std::uint32_t>((dn / q) * m1);
    kn_[1] = 0;
    wn_[0] = q / m1;
    wn_[127] = dn / m1;
    fn_[0] = 1.0;
    fn_[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(kV / dn + std::exp(-0.5 * dn * dn)));
      kn_[i + 1] = static_cast<std::uint32_t>((dn / tn) * m1);
      tn = dn;
      fn_[i] = std::exp(-0.5 * dn * dn);
      wn_[i] = dn / m1;
    }
  }

  double operator()(Rng& rng) const {
    const std::uint64_t bits = rng.next();
    const auto hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits));
    const int iz = static_cast<int>((bits >> 32) & 127u);
    const std::uint32_t mag =
        hz < 0 ? 0u - static_cast<std::uint32_t>(hz) : static_cast<std::uint32_t>(hz);
    if (mag < kn_[iz]) return hz * wn_[iz];  // inside the layer's rectangle: about 99 % of draws
    return slow(rng, hz, iz);
  }

 private:
  /// The tail and the wedges; a rejected draw starts again from scratch.
  [[gnu::noinline]] double slow(Rng& rng, std::int32_t hz, int iz) const {
    for (;;) {
      const double x = hz * wn_[iz];
      if (iz == 0) {  // the tail beyond kR
        double tx, ty;
        do {
          tx = -std::log(1.0 - rng.uniform()) / kR;
          ty = -std::log(1.0 - rng.uniform());
        } while (ty + ty < tx * tx);
        return hz > 0 ? kR + tx : -kR - tx;
      }
      if (fn_[iz] + rng.uniform() * (fn_[iz - 1] - fn_[iz]) < std::exp(-0.5 * x * x)) return x;
      const std::uint64_t bits = rng.next();
      hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits));
      iz = static_cast<int>((bits >> 32) & 127u);
      const std::uint32_t mag =
          hz < 0 ? 0u - static_cast<std::uint32_t>(hz) : static_cast<std::uint32_t>(hz);
      if (mag < kn_[iz]) return hz * wn_[iz];
    }
  }

  static constexpr double kR = 3.442619855899;       // start of the tail
  static constexpr double kV = 9.91256303526217e-3;  // area of each layer
  std::uint32_t kn_[128];
  double wn_[128], fn_[128];
};

const Ziggurat& ziggurat() {
  static const Ziggurat z;
  return z;
}

/// Mesa reads LP_NUM_THREADS when the first llvmpipe screen is made; 0 rasterises on the calling
/// thread, which is about twice as fast for small images. A value the user set is kept.
void set_llvmpipe_threads_once() {
  static std::once_flag once;
  std::call_once(once, [] { setenv("LP_NUM_THREADS", "0", 0); });
}

class OsmesaRenderer final : public Renderer {
 public:
  explicit OsmesaRenderer(const PluginArgs& args) : rng_(args.seed) {
    ConfigReader r(args.config, args.section);
    cfg_ = read_config(r);
    spec_ = ImageSpec{cfg_.width, cfg_.height, cfg_.cameras};
    create_context(r);
  }

  OsmesaRenderer(const OsmesaRenderer&) = delete;
  OsmesaRenderer& operator=(const OsmesaRenderer&) = delete;

  ImageSpec spec() const override { return spec_; }

  // The pixel noise's stream is all that changes from frame to frame.
  bool save_state(std::ostream& out) const override {
    write_header(out, "osmesa-state", 1);
    write_rng(out, rng_);
    return true;
  }
  void load_state(std::istream& in) override {
    read_header(in, "osmesa-state", 1);
    read_rng(in, rng_);
  }

  void render(const SceneView& scene, Eigen::Ref<Eigen::VectorXf> out) override {
    if (static_cast<int>(scene.cameras.size()) != spec_.cameras) {
      throw std::invalid_argument("renderer osmesa: the scene has " +
                                  std::to_string(scene.cameras.size()) + " camera(s), expected " +
                                  std::to_string(spec_.cameras) + " (renderer.cameras)");
    }
    if (out.size() != spec_.size()) {
      throw std::invalid_argument("renderer osmesa: output vector has size " +
                                  std::to_string(out.size()) + ", expected " +
                                  std::to_string(spec_.size()));
    }
    const Eigen::Vector3d light = scene.light_direction;
    if (!light.allFinite() || light.norm() == 0.0) {
      throw std::invalid_argument("renderer osmesa: light_direction must be finite and non-zero");
    }
    if (!std::isfinite(scene.background)) {
      throw std::invalid_argument("renderer osmesa: background gray level is not finite");
    }
    check_primitives(scene);
    // Every camera is checked before anything is drawn.
    views_.resize(spec_.cameras);
    fovs_.resize(spec_.cameras);
    for (int i = 0; i < spec_.cameras; ++i) {
      const Camera& cam = scene.cameras[i];
      fovs_[i] = cfg_.fov_y_deg > 0.0 ? cfg_.fov_y_deg : cam.fov_y_deg;
      if (!(fovs_[i] > 0.0 && fovs_[i] < 180.0)) {
        throw std::invalid_argument("renderer osmesa: camera '" + cam.name + "' has fov_y_deg " +
                                    std::to_string(fovs_[i]) + ", expected in (0, 180)");
      }
      views_[i] = look_at(cam);
    }
    make_current();

    const float bg = std::clamp(scene.background, 0.0f, 1.0f);
    glClearColor(bg, bg, bg, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const Eigen::Vector3f to_light = (-light.normalized()).cast<float>();
    const GLfloat light_pos[4] = {to_light.x(), to_light.y(), to_light.z(), 0.0f};
    const double aspect = static_cast<double>(spec_.width) / spec_.height;

    for (int i = 0; i < spec_.cameras; ++i) {
      const double fov = fovs_[i];
      const Eigen::Matrix4d& view = views_[i];
      focal_px_ = 0.5 * spec_.height / std::tan(0.5 * fov * kPi / 180.0);
      // Camera i fills buffer rows [i*h, (i+1)*h) counted from the top; GL counts window rows from
      // the bottom.
      glViewport(0, (spec_.cameras - 1 - i) * spec_.height, spec_.width, spec_.height);
      glMatrixMode(GL_PROJECTION);
      glLoadMatrixd(perspective(fov, aspect, cfg_.near_clip, cfg_.far_clip).data());
      glMatrixMode(GL_MODELVIEW);
      glLoadMatrixd(view.data());
      glLightfv(GL_LIGHT0, GL_POSITION, light_pos);  // transformed by the view matrix: world frame
      for (const Primitive& p : scene.primitives) draw(view, p);
    }
    glFinish();
    const GLenum err = glGetError();
    SKILLAB_OSMESA_CHECK(err == GL_NO_ERROR, "a GL call of render() failed");

    // Buffer rows are top first (OSMESA_Y_UP = 0) and cameras are stacked, so memory order is the
    // observation order.
    const std::uint8_t* px = buffer_.data();
    const int n = spec_.size();
    constexpr float kScale = 1.0f / 255.0f;
    if (cfg_.noise_stddev > 0.0) {
      const double sd = cfg_.noise_stddev;
      const Ziggurat& normal = ziggurat();
      for (int k = 0; k < n; ++k) {
        const double v = px[4 * k] * static_cast<double>(kScale) + sd * normal(rng_);
        out[k] = static_cast<float>(std::clamp(v, 0.0, 1.0));
      }
    } else {
      for (int k = 0; k < n; ++k) out[k] = px[4 * k] * kScale;
    }
  }

 private:
  void create_context(const ConfigReader& r) {
    set_llvmpipe_threads_once();
    ctx_.reset(OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr));
    if (ctx_ == nullptr) throw std::runtime_error("renderer osmesa: OSMesaCreateContextExt failed");
    GLint max_w = 0, max_h = 0;
    buffer_.assign(4u * spec_.width * spec_.height, 0);  // a one-camera buffer is enough to query
    if (!OSMesaMakeCurrent(ctx_.get(), buffer_.data(), GL_UNSIGNED_BYTE, spec_.width,
                           spec_.height)) {
      throw std::runtime_error("renderer osmesa: OSMesaMakeCurrent failed");
    }
    OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_w);
    OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_h);
    const long total_h = static_cast<long>(spec_.height) * spec_.cameras;
    if (spec_.width > max_w || total_h > max_h) {
      r.fail("cameras", "cameras x height = " + std::to_string(total_h) + " rows and width " +
                            std::to_string(spec_.width) + " exceed OSMesa's maximum buffer of " +
                            std::to_string(max_w) + " x " + std::to_string(max_h));
    }
    buffer_.assign(4u * spec_.width * static_cast<std::size_t>(total_h), 0);
    current_ = false;
    make_current();
    if (glGetString(GL_RENDERER) == nullptr) {
      throw std::runtime_error(
          "renderer osmesa: glGetString returned NULL: the GL calls do not reach OSMesa (is "
          "glvnd's libGL or libOpenGL loaded into the process before the renderer?)");
    }
    setup_state();
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) {
      throw std::runtime_error("renderer osmesa: GL error " + std::to_string(err) +
                               " during setup");
    }
  }

  void make_current() {
    if (current_ && OSMesaGetCurrentContext() == ctx_.get()) return;
    if (!OSMesaMakeCurrent(ctx_.get(), buffer_.data(), GL_UNSIGNED_BYTE, spec_.width,
                           spec_.height * spec_.cameras)) {
      throw std::runtime_error("renderer osmesa: OSMesaMakeCurrent failed");
    }
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    current_ = true;
  }

  void setup_state() {
    glDisable(GL_DITHER);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    glShadeModel(GL_SMOOTH);
    glEnable(GL_NORMALIZE);  // non-uniform scales: GL uses the inverse transpose, then renormalises
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    const GLfloat zero[4] = {0, 0, 0, 1};
    const auto a = static_cast<GLfloat>(cfg_.ambient);
    const auto d = static_cast<GLfloat>(cfg_.diffuse);
    const GLfloat amb[4] = {a, a, a, 1}, dif[4] = {d, d, d, 1};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, zero);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_FALSE);
    glLightfv(GL_LIGHT0, GL_AMBIENT, amb);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, dif);
    glLightfv(GL_LIGHT0, GL_SPECULAR, zero);
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, zero);
    glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, zero);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);

    // The box, then one mesh per tessellation level for cylinders and spheres, in one vertex
    // buffer.
    cylinder_levels_ = facet_levels(cfg_.cylinder_segments);
    sphere_levels_ = facet_levels(cfg_.sphere_segments);
    std::vector<Mesh> meshes;
    meshes.push_back(unit_box());
    for (int n : cylinder_levels_) meshes.push_back(unit_cylinder(n));
    for (int n : sphere_levels_) meshes.push_back(unit_sphere(n, std::max(2, n / 2)));
    upload(meshes);
  }

  /// Puts every mesh into one vertex and one index buffer; draws_[k] is mesh k's index range.
  void upload(const std::vector<Mesh>& meshes) {
    std::vector<float> vertices;
    std::vector<std::uint32_t> indices;
    for (const Mesh& m : meshes) {
      const auto base = static_cast<std::uint32_t>(vertices.size() / 6);
      draws_.push_back({indices.size(), m.indices.size()});
      vertices.insert(vertices.end(), m.vertices.begin(), m.vertices.end());
      for (std::uint32_t i : m.indices) indices.push_back(base + i);
    }
    glGenBuffers(2, buffers_);
    glBindBuffer(GL_ARRAY_BUFFER, buffers_[0]);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                 vertices.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers_[1]);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(indices.size() * sizeof(std::uint32_t)), indices.data(),
                 GL_STATIC_DRAW);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glVertexPointer(3, GL_FLOAT, 6 * sizeof(float), nullptr);
    glNormalPointer(GL_FLOAT, 6 * sizeof(float), reinterpret_cast<const void*>(3 * sizeof(float)));
  }

  void draw_mesh(std::size_t k) {
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(draws_[k].count), GL_UNSIGNED_INT,
                   reinterpret_cast<const void*>(draws_[k].first * sizeof(std::uint32_t)));
  }

  static void check_primitives(const SceneView& scene) {
    for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
      const Primitive& p = scene.primitives[i];
      const bool ok = p.position.allFinite() && p.orientation.coeffs().allFinite() &&
                      p.orientation.norm() > 1e-12 && p.size.allFinite() &&
                      (p.size.array() > 0).all() && std::isfinite(p.shade);
      if (!ok) {
        throw std::invalid_argument("renderer osmesa: primitive " + std::to_string(i) + " ('" +
                                    p.name +
                                    "') has a non-finite pose, a zero quaternion or a size <= 0");
      }
    }
  }

  /// Index of the coarsest level whose outline stays within facet_error_px of the true circle,
  /// judged from the primitive's radius in pixels at its nearest possible depth.
  std::size_t level_for(const std::vector<int>& levels, const Eigen::Matrix4d& mv, double radius,
                        double extent) const {
    const double depth = -mv(2, 3) - extent;  // camera looks along -z
    if (depth <= cfg_.near_clip) return levels.size() - 1;
    const double need = facets_needed(focal_px_ * radius / depth, cfg_.facet_error_px);
    std::size_t k = 0;
    while (k + 1 < levels.size() && levels[k] < need) ++k;
    return k;
  }

  void draw(const Eigen::Matrix4d& view, const Primitive& p) {
    Eigen::Matrix4d model = Eigen::Matrix4d::Identity();
    model.block<3, 3>(0, 0) = p.orientation.normalized().toRotationMatrix() * p.size.asDiagonal();
    model.block<3, 1>(0, 3) = p.position;
    const Eigen::Matrix4d mv = view * model;
    glLoadMatrixd(mv.data());
    const float g = std::clamp(p.shade, 0.0f, 1.0f);
    glColor3f(g, g, g);
    switch (p.shape) {
      case Primitive::Shape::Box:
        draw_mesh(0);
        break;
      case Primitive::Shape::Cylinder: {
        const double radius = std::max(p.size.x(), p.size.y());
        draw_mesh(1 + level_for(cylinder_levels_, mv, radius, p.size.norm()));
        break;
      }
      case Primitive::Shape::Sphere: {
        const double radius = p.size.maxCoeff();
        draw_mesh(1 + cylinder_levels_.size() + level_for(sphere_levels_, mv, radius, radius));
        break;
      }
    }
  }

  OsmesaConfig cfg_;
  ImageSpec spec_;
  Rng rng_;
  std::vector<std::uint8_t> buffer_;  ///< RGBA, width x (height * cameras), top row first
  struct DestroyContext {
    void operator()(OSMesaContext c) const { OSMesaDestroyContext(c); }
  };
  /// Destroyed also when the constructor throws after creating it.
  std::unique_ptr<osmesa_context, DestroyContext> ctx_;
  bool current_ = false;
  struct Range {
    std::size_t first, count;  ///< in the index buffer
  };
  std::vector<Range> draws_;                          ///< box, cylinder levels, sphere levels
  std::vector<int> cylinder_levels_, sphere_levels_;  ///< facets around, per mesh
  GLuint buffers_[2] = {0, 0};                        ///< vertex and index buffer
  std::vector<Eigen::Matrix4d> views_;                ///< per camera, filled by render()
  std::vector<double> fovs_;                          ///< per camera, degrees
  double focal_px_ = 1.0;  ///< focal length in pixels of the camera being drawn
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::Renderer, "osmesa", "0.1.0", skillab::OsmesaRenderer)
