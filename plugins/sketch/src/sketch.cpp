// Renderer `sketch`: draws any SceneView without OpenGL, fast enough for millions of frames.
//
// Every primitive becomes flat-shaded convex faces in world coordinates (a box: 6 quads; a
// cylinder: a prism with `cylinder_segments` side quads and two caps; a sphere: a disc facing the
// camera). Each face gets the primitive's shade times a Lambert term (ambient + diffuse from the
// scene's light). For each camera the front faces are clipped against the near plane, projected
// with the camera's pinhole model and scan-converted at pixel centres with a per-pixel
// inverse-depth test (a painter's order by depth alone draws a table over the cup standing on it).
// Then seeded pixel noise, then clamping to [0, 1].
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "skillab/config.hpp"
#include "skillab/plugin.hpp"
#include "skillab/renderer.hpp"
#include "skillab/rng.hpp"
#include "skillab/state_io.hpp"

namespace skillab {
namespace {

struct V3 {
  float x, y, z;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(float s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline V3 normalized(V3 a) {
  const float n = std::sqrt(dot(a, a));
  return n > 0 ? (1.0f / n) * a : a;
}
inline V3 v3(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

enum class NoiseModel { Fast, Exact };

struct SketchConfig {
  ImageSpec spec;
  double noise_stddev = 0.02;
  NoiseModel noise_model = NoiseModel::Fast;
  double ambient = 0.35;
  double diffuse = 0.65;
  int cylinder_sides = 12;
  double fov_y_deg = 0.0;  // 0: each camera's own
  double near = 0.01;      // metres
};

SketchConfig read_config(const PluginArgs& args) {
  SketchConfig c;
  ConfigReader r(args.config, args.section.empty() ? std::string("renderer") : args.section);
  c.spec.width = static_cast<int>(r.integer("width", 100, Bounds::range(1, 8192)));
  c.spec.height = static_cast<int>(r.integer("height", 75, Bounds::range(1, 8192)));
  c.spec.cameras = static_cast<int>(r.integer("cameras", 2, Bounds::range(1, 16)));
  c.noise_stddev = r.number("noise_stddev", c.noise_stddev, Bounds::range(0, 1));
  c.noise_model = r.text("noise_model", "fast", {"fast", "exact"}) == "fast" ? NoiseModel::Fast
                                                                             : NoiseModel::Exact;
  c.ambient = r.number("ambient", c.ambient, Bounds::range(0, 1));
  c.diffuse = r.number("diffuse", c.diffuse, Bounds::range(0, 1));
  c.cylinder_sides = static_cast<int>(r.integer("cylinder_segments", 12, Bounds::range(3, 64)));
  c.fov_y_deg = r.number("fov_y_deg", 0.0, Bounds::range(0, 179));
  c.near = r.number("near_clip", c.near, Bounds::positive());
  r.finish();
  return c;
}

// A flat convex face in world coordinates: verts_[first .. first + count), outward normal, lit
// gray.
struct Face {
  int first = 0;
  int count = 0;
  V3 normal{0, 0, 1};
  float color = 0;
};

struct Disc {
  V3 center;
  float radius;
  float color;
};

// A projected vertex: screen x, y (pixels, y down).
struct P2 {
  float x, y;
};

// A face projected for one camera: vertices pverts_[first .. first + count), inverse depth
// A x + B y + C over the screen, and the rows [r0, r1) it covers.
struct Proj {
  int first = 0, count = 0;
  float A = 0, B = 0, C = 0, color = 0;
  int r0 = 0, r1 = 0;
};

struct PDisc {
  float px, py, r, w, color;
  int r0, r1;
};

// Murmur3's 32-bit finaliser: a bijective mixer with full avalanche.
inline std::uint32_t fmix32(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

class Sketch final : public Renderer {
 public:
  explicit Sketch(const PluginArgs& args) : c_(read_config(args)), rng_(args.seed) {
    noise_key_ = splitmix64(args.seed ^ 0x5EC7C4u);
    const int n = c_.cylinder_sides;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * (i + 0.5) / n;  // flats, not corners, face the axes
      cos_.push_back(static_cast<float>(std::cos(a)));
      sin_.push_back(static_cast<float>(std::sin(a)));
    }
    zbuf_.assign(static_cast<std::size_t>(kBandRows) * c_.spec.width, 0.0f);
  }

  ImageSpec spec() const override { return c_.spec; }

  // The pixel noise is all that changes from frame to frame: its stream (normal model) and the
  // frame counter (fast model); the rest is scratch.
  bool save_state(std::ostream& out) const override {
    write_header(out, "sketch-state", 1);
    write_rng(out, rng_);
    write_u64(out, frame_);
    return true;
  }
  void load_state(std::istream& in) override {
    read_header(in, "sketch-state", 1);
    read_rng(in, rng_);
    frame_ = read_u64(in);
  }

  void render(const SceneView& scene, Eigen::Ref<Eigen::VectorXf> out) override {
    if (static_cast<int>(scene.cameras.size()) != c_.spec.cameras)
      throw std::invalid_argument("sketch: the scene has " + std::to_string(scene.cameras.size()) +
                                  " cameras, the renderer is configured for " +
                                  std::to_string(c_.spec.cameras) + " (renderer.cameras)");
    if (out.size() != c_.spec.size())
      throw std::invalid_argument("sketch: output has " + std::to_string(out.size()) +
                                  " values, expected " + std::to_string(c_.spec.size()));
    build_faces(scene);
    const int pixels = c_.spec.width * c_.spec.height;
    for (int k = 0; k < c_.spec.cameras; ++k)
      draw_camera(scene.cameras[static_cast<std::size_t>(k)], scene.background,
                  out.data() + static_cast<std::ptrdiff_t>(k) * pixels);
  }

 private:
  float lit(float shade, V3 n) const {
    const float diffuse = std::max(0.0f, -dot(n, light_));
    const float v = shade * static_cast<float>(c_.ambient + c_.diffuse * diffuse);
    return std::min(1.0f, std::max(0.0f, v));
  }

  void add_face(const V3* v, int count, V3 normal, float shade) {
    Face f;
    f.first = static_cast<int>(verts_.size());
    f.count = count;
    f.normal = normal;
    f.color = lit(shade, normal);
    verts_.insert(verts_.end(), v, v + count);
    faces_.push_back(f);
  }

  // World-space faces of every primitive; shared by all cameras of one render() call.
  void build_faces(const SceneView& scene) {
    faces_.clear();
    verts_.clear();
    discs_.clear();
    light_ = normalized(v3(scene.light_direction));
    for (const auto& p : scene.primitives) {
      const Eigen::Matrix3d R = p.orientation.normalized().toRotationMatrix();
      const V3 ax = v3(R.col(0)), ay = v3(R.col(1)), az = v3(R.col(2));
      const V3 c = v3(p.position);
      const float sx = static_cast<float>(p.size.x()), sy = static_cast<float>(p.size.y()),
                  sz = static_cast<float>(p.size.z());
      switch (p.shape) {
        case Primitive::Shape::Box: {
          const V3 X = sx * ax, Y = sy * ay, Z = sz * az;
          // For each axis, the +/- faces, corners counter-clockwise seen from outside.
          const V3 axes[3][3] = {{X, Y, Z}, {Y, Z, X}, {Z, X, Y}};
          const V3 normals[3] = {ax, ay, az};
          for (int i = 0; i < 3; ++i) {
            const V3 n = axes[i][0], u = axes[i][1], w = axes[i][2];
            const V3 pos[4] = {c + n - u - w, c + n + u - w, c + n + u + w, c + n - u + w};
            add_face(pos, 4, normals[i], p.shade);
            const V3 neg[4] = {c - n - u - w, c - n - u + w, c - n + u + w, c - n + u - w};
            add_face(neg, 4, -1.0f * normals[i], p.shade);
          }
          break;
        }
        case Primitive::Shape::Cylinder: {
          const int n = c_.cylinder_sides;
          const V3 top = c + sz * az, bottom = c - sz * az;
          ring_top_.resize(static_cast<std::size_t>(n));
          ring_bottom_.resize(static_cast<std::size_t>(n));
          for (int i = 0; i < n; ++i) {
            const V3 r = (sx * cos_[static_cast<std::size_t>(i)]) * ax +
                         (sy * sin_[static_cast<std::size_t>(i)]) * ay;
            ring_top_[static_cast<std::size_t>(i)] = top + r;
            ring_bottom_[static_cast<std::size_t>(i)] = bottom + r;
          }
          for (int i = 0; i < n; ++i) {
            const std::size_t a = static_cast<std::size_t>(i),
                              b = static_cast<std::size_t>((i + 1) % n);
            const V3 q[4] = {ring_bottom_[a], ring_bottom_[b], ring_top_[b], ring_top_[a]};
            const V3 mid = 0.5f * (ring_bottom_[a] + ring_bottom_[b]) - bottom;
            add_face(q, 4, normalized(mid), p.shade);
          }
          add_face(ring_top_.data(), n, az, p.shade);
          std::reverse(ring_bottom_.begin(), ring_bottom_.end());
          add_face(ring_bottom_.data(), n, -1.0f * az, p.shade);
          break;
        }
        case Primitive::Shape::Sphere: {
          // Lit as seen along the light: a disc of the mean Lambert term over the visible half.
          const float mean = static_cast<float>(c_.ambient + c_.diffuse * 0.5);
          discs_.push_back({c, sx, std::min(1.0f, std::max(0.0f, p.shade * mean))});
          break;
        }
      }
    }
  }

  // Rows drawn at a time: a band's inverse-depth buffer and image rows stay in the L1 cache, so
  // each output pixel leaves the cache once (clearing, drawing, noise and clamping happen band by
  // band).
  static constexpr int kBandRows = 8;

  void draw_camera(const Camera& cam, float background, float* img) {
    const int W = c_.spec.width, H = c_.spec.height;
    project_all(cam);
    const float bg = std::min(1.0f, std::max(0.0f, background));
    for (int b0 = 0; b0 < H; b0 += kBandRows) {
      const int b1 = std::min(H, b0 + kBandRows);
      float* band = img + static_cast<std::ptrdiff_t>(b0) * W;
      const int count = (b1 - b0) * W;
      std::fill(band, band + count, bg);
      std::fill(zbuf_.begin(), zbuf_.begin() + count, 0.0f);
      for (const Proj& p : proj_)
        if (p.r0 < b1 && p.r1 > b0)
          fill_polygon(p, std::max(p.r0, b0), std::min(p.r1, b1), b0, img);
      for (const PDisc& d : pdiscs_)
        if (d.r0 < b1 && d.r1 > b0) fill_disc(d, std::max(d.r0, b0), std::min(d.r1, b1), b0, img);
      finish_pixels(band, b0 * W, count);
    }
    ++frame_;
  }

  // Clips and projects every front face (and disc) of the scene for one camera into proj_/pverts_.
  void project_all(const Camera& cam) {
    const int W = c_.spec.width, H = c_.spec.height;
    proj_.clear();
    pverts_.clear();
    pdiscs_.clear();
    const V3 eye = v3(cam.position);
    const V3 fwd = normalized(v3(cam.target) - eye);
    V3 right = cross(fwd, v3(cam.up));
    if (dot(right, right) < 1e-12f) right = cross(fwd, V3{0, 1, 0});
    right = normalized(right);
    const V3 up = cross(right, fwd);
    const double fov = c_.fov_y_deg > 0 ? c_.fov_y_deg : cam.fov_y_deg;
    const float f = static_cast<float>(0.5 * H / std::tan(0.5 * fov * std::numbers::pi / 180.0));
    const float cx = 0.5f * W, cy = 0.5f * H;
    const float near = static_cast<float>(c_.near);

    for (const Face& face : faces_) {
      const V3* wv = verts_.data() + face.first;
      if (dot(face.normal, wv[0] - eye) >= 0.0f) continue;  // back face (or edge-on)
      // Camera coordinates: x right, y up, z forward.
      for (int i = 0; i < face.count; ++i) {
        const V3 d = wv[i] - eye;
        cam_[static_cast<std::size_t>(i)] = {dot(d, right), dot(d, up), dot(d, fwd)};
      }
      const int n = clip_near(face.count, near);
      if (n < 3) continue;
      Proj p;
      p.first = static_cast<int>(pverts_.size());
      p.count = n;
      float ymin = 1e30f, ymax = -1e30f, xmin = 1e30f, xmax = -1e30f;
      for (int i = 0; i < n; ++i) {
        const V3& q = clip_[static_cast<std::size_t>(i)];
        const float iz = 1.0f / q.z;
        const P2 s = {cx + f * q.x * iz, cy - f * q.y * iz};
        ymin = std::min(ymin, s.y);
        ymax = std::max(ymax, s.y);
        xmin = std::min(xmin, s.x);
        xmax = std::max(xmax, s.x);
        pverts_.push_back(s);
      }
      p.r0 = std::max(0, static_cast<int>(std::ceil(ymin - 0.5f)));
      p.r1 = std::min(H, static_cast<int>(std::ceil(ymax - 0.5f)));
      // Inverse depth is affine in screen coordinates on a plane: with the plane n·p = d in camera
      // coordinates and p = z (xs, ys, 1), 1/z = (n_x xs + n_y ys + n_z) / d.
      const V3 nc = {dot(face.normal, right), dot(face.normal, up), dot(face.normal, fwd)};
      const float d = dot(nc, clip_[0]);
      if (p.r0 >= p.r1 || xmax < 0.0f || xmin > static_cast<float>(W) || std::fabs(d) < 1e-9f) {
        pverts_.resize(static_cast<std::size_t>(p.first));
        continue;
      }
      p.A = nc.x / (f * d);
      p.B = -nc.y / (f * d);
      p.C = nc.z / d - p.A * cx - p.B * cy;
      p.color = face.color;
      proj_.push_back(p);
    }
    for (const Disc& disc : discs_) {
      const V3 d = disc.center - eye;
      const V3 q = {dot(d, right), dot(d, up), dot(d, fwd)};
      if (q.z - disc.radius < near) continue;
      const float iz = 1.0f / q.z;
      PDisc pd;
      pd.px = cx + f * q.x * iz;
      pd.py = cy - f * q.y * iz;
      pd.r = f * disc.radius * iz;
      pd.w = 1.0f / (q.z - disc.radius);
      pd.color = disc.color;
      pd.r0 = std::max(0, static_cast<int>(std::ceil(pd.py - pd.r - 0.5f)));
      pd.r1 = std::min(H, static_cast<int>(std::ceil(pd.py + pd.r - 0.5f)));
      if (pd.r0 < pd.r1) pdiscs_.push_back(pd);
    }
  }

  // Sutherland–Hodgman against z >= near: cam_[0..n) → clip_[0..m).
  int clip_near(int n, float near) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const V3& a = cam_[static_cast<std::size_t>(i)];
      const V3& b = cam_[static_cast<std::size_t>(i + 1 == n ? 0 : i + 1)];
      const bool ina = a.z >= near, inb = b.z >= near;
      if (ina) clip_[static_cast<std::size_t>(m++)] = a;
      if (ina != inb) {
        const float t = (near - a.z) / (b.z - a.z);
        clip_[static_cast<std::size_t>(m++)] = a + t * (b - a);
      }
    }
    return m;
  }

  // Fills rows [r0, r1) of a projected convex polygon at pixel centres where its inverse depth
  // A x + B y + C is nearer than what the band's buffer (whose first row is b0) holds.
  void fill_polygon(const Proj& p, int r0, int r1, int b0, float* img) {
    const int W = c_.spec.width;
    const P2* v = pverts_.data() + p.first;
    const int n = p.count;
    // A convex polygon is two chains that run monotonically down from its top vertex: walk both,
    // one forward and one backward through the vertices, each on the edge that spans the row's
    // centre (half-open in y, so a vertex exactly on a row centre counts once).
    int top = 0;
    for (int i = 1; i < n; ++i)
      if (v[i].y < v[top].y) top = i;
    int a0 = top, a1 = top + 1 == n ? 0 : top + 1;
    int c0 = top, c1 = top == 0 ? n - 1 : top - 1;
    int guard_a = 0, guard_c = 0;
    float slope_a = 0, slope_c = 0;
    bool stale_a = true, stale_c = true;
    for (int y = r0; y < r1; ++y) {
      const float yc = y + 0.5f;
      while (v[a1].y <= yc) {
        a0 = a1;
        a1 = a1 + 1 == n ? 0 : a1 + 1;
        stale_a = true;
        if (++guard_a > n) return;
      }
      while (v[c1].y <= yc) {
        c0 = c1;
        c1 = c1 == 0 ? n - 1 : c1 - 1;
        stale_c = true;
        if (++guard_c > n) return;
      }
      if (stale_a) {
        slope_a = (v[a1].x - v[a0].x) / (v[a1].y - v[a0].y);
        stale_a = false;
      }
      if (stale_c) {
        slope_c = (v[c1].x - v[c0].x) / (v[c1].y - v[c0].y);
        stale_c = false;
      }
      const float xa = v[a0].x + (yc - v[a0].y) * slope_a;
      const float xc = v[c0].x + (yc - v[c0].y) * slope_c;
      const float xl = std::max(std::min(xa, xc), -1.0f);
      const float xr = std::min(std::max(xa, xc), W + 1.0f);
      const int x0 = std::max(0, static_cast<int>(std::ceil(xl - 0.5f)));
      const int x1 = std::min(W, static_cast<int>(std::ceil(xr - 0.5f)));
      if (x0 >= x1) continue;
      span(img + y * W, zbuf_.data() + (y - b0) * W, x0, x1, p.A * (x0 + 0.5f) + p.B * yc + p.C,
           p.A, p.color);
    }
  }

  void fill_disc(const PDisc& d, int r0, int r1, int b0, float* img) {
    const int W = c_.spec.width;
    for (int y = r0; y < r1; ++y) {
      const float dy = y + 0.5f - d.py;
      const float h2 = d.r * d.r - dy * dy;
      if (h2 <= 0) continue;
      const float h = std::sqrt(h2);
      const int x0 = std::max(0, static_cast<int>(std::ceil(std::max(d.px - h, -1.0f) - 0.5f)));
      const int x1 = std::min(W, static_cast<int>(std::ceil(std::min(d.px + h, W + 1.0f) - 0.5f)));
      span(img + y * W, zbuf_.data() + (y - b0) * W, x0, x1, d.w, 0.0f, d.color);
    }
  }

  // The inner loop: write `color` where the span's inverse depth w0 + i dw beats the buffer. With
  // AVX-512, 16 pixels at a time with masked loads and stores (a short span costs one iteration);
  // otherwise written as selects so that the compiler vectorises it.
  static void span(float* __restrict img, float* __restrict zb, int x0, int x1, float w0, float dw,
                   float color) {
    const int n = x1 - x0;
    img += x0;
    zb += x0;
#if defined(__AVX512F__)
    const __m512 lane = _mm512_setr_ps(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m512 vw0 = _mm512_set1_ps(w0), vdw = _mm512_set1_ps(dw), col = _mm512_set1_ps(color);
    for (int i = 0; i < n; i += 16) {
      const __mmask16 live = n - i >= 16 ? static_cast<__mmask16>(0xffff)
                                         : static_cast<__mmask16>((1u << (n - i)) - 1u);
      const __m512 w =
          _mm512_fmadd_ps(_mm512_add_ps(lane, _mm512_set1_ps(static_cast<float>(i))), vdw, vw0);
      const __m512 old = _mm512_maskz_loadu_ps(live, zb + i);
      const __mmask16 nearer = _mm512_mask_cmp_ps_mask(live, w, old, _CMP_GT_OQ);
      _mm512_mask_storeu_ps(zb + i, nearer, w);
      _mm512_mask_storeu_ps(img + i, nearer, col);
    }
#else
    for (int i = 0; i < n; ++i) {
      const float w = w0 + dw * static_cast<float>(i);
      const float old = zb[i];
      const bool nearer = w > old;
      zb[i] = nearer ? w : old;
      img[i] = nearer ? color : img[i];
    }
#endif
  }

  // Adds the pixel noise to `count` pixels whose first has index `first` in the camera image, and
  // clamps them to [0, 1]. Face colours and the background are already in [0, 1].
  void finish_pixels(float* __restrict px, int first, int count) {
    const float sigma = static_cast<float>(c_.noise_stddev);
    if (sigma <= 0) return;
    if (c_.noise_model == NoiseModel::Fast) {
      // Counter-based: pixel i of image number `frame_` gets hash(key(frame), i), independent of
      // how the image is cut into bands. The sum of the four bytes of the hash is an Irwin–Hall(4)
      // variable (mean 510, variance 4 (256² − 1) / 12); scaled, it has exactly the configured mean
      // 0 and standard deviation, and support ±3.46 σ.
      const std::uint32_t key = static_cast<std::uint32_t>(splitmix64(noise_key_ + frame_));
      const float scale = sigma / std::sqrt(4.0f * (256.0f * 256.0f - 1.0f) / 12.0f);
      const float offset = -510.0f * scale;
      for (int i = 0; i < count; ++i) {
        const std::uint32_t h = fmix32(static_cast<std::uint32_t>(first + i) * 0x9E3779B1u ^ key);
        std::uint32_t s = (h & 0x00ff00ffu) + ((h >> 8) & 0x00ff00ffu);
        s = (s & 0xffffu) + (s >> 16);
        const float v = px[i] + (scale * static_cast<float>(s) + offset);
        px[i] = std::min(1.0f, std::max(0.0f, v));
      }
    } else {
      for (int i = 0; i < count; ++i) {
        const float v = px[i] + static_cast<float>(sigma * rng_.normal());
        px[i] = std::min(1.0f, std::max(0.0f, v));
      }
    }
  }

  const SketchConfig c_;
  Rng rng_;
  std::uint64_t noise_key_ = 0;
  std::uint64_t frame_ = 0;
  std::vector<float> cos_, sin_;
  std::vector<float> zbuf_;
  V3 light_{0, 0, -1};
  std::vector<Face> faces_;
  std::vector<V3> verts_;
  std::vector<Disc> discs_;
  std::vector<V3> ring_top_, ring_bottom_;
  std::array<V3, 72> cam_{};
  std::array<V3, 72> clip_{};
  std::vector<Proj> proj_;
  std::vector<P2> pverts_;
  std::vector<PDisc> pdiscs_;
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::Renderer, "sketch", "0.1.0", skillab::Sketch)
