#include "fragkit/imaging/synthetic_scan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "decode.hpp"
#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"

namespace fragkit::imaging {

namespace {

struct Placed {
  double x, y, r_bound;
};

class Drawer {
 public:
  Drawer(const SyntheticScanParams& p)
      : p_(p), rng_(p.seed), ids_(p.height_px, p.width_px, CV_32S, cv::Scalar(0)) {}

  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int uni_int(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }

  // Outline of one fragment of equivalent radius R (area ~ pi R^2), aspect ratio
  // `aspect`, rotated by `angle`: kind 0 irregular polygon, 1 harmonic blob, 2 ellipse.
  std::vector<cv::Point2d> outline(int kind, double R, double aspect, double angle) {
    const double a = R * std::sqrt(aspect), b = R / std::sqrt(aspect);
    std::vector<double> theta, radius;
    if (kind == 0) {
      const int nv = uni_int(5, 9);
      for (int i = 0; i < nv; ++i) theta.push_back(uni(0, 2 * std::numbers::pi));
      std::sort(theta.begin(), theta.end());
      for (int i = 0; i < nv; ++i) radius.push_back(uni(0.75, 1.25));
    } else {
      const int nv = 72;
      double amp[3], ph[3];
      for (int k = 0; k < 3; ++k) {
        amp[k] = kind == 1 ? uni(0, 0.12) : 0.0;
        ph[k] = uni(0, 2 * std::numbers::pi);
      }
      for (int i = 0; i < nv; ++i) {
        const double t = 2 * std::numbers::pi * i / nv;
        double r = 1;
        for (int k = 0; k < 3; ++k) r += amp[k] * std::cos((k + 2) * t + ph[k]);
        theta.push_back(t);
        radius.push_back(r);
      }
    }
    std::vector<cv::Point2d> pts;
    const double c = std::cos(angle), s = std::sin(angle);
    for (std::size_t i = 0; i < theta.size(); ++i) {
      const double u = a * radius[i] * std::cos(theta[i]), v = b * radius[i] * std::sin(theta[i]);
      pts.emplace_back(c * u - s * v, s * u + c * v);
    }
    return pts;
  }

  void fill(const std::vector<cv::Point2d>& shape, double x, double y, int id) {
    constexpr int kShift = 4;  // sub-pixel vertex positions for fillPoly
    std::vector<cv::Point> pts;
    for (const auto& q : shape)
      pts.emplace_back(static_cast<int>(std::lround((x + q.x) * (1 << kShift))),
                       static_cast<int>(std::lround((y + q.y) * (1 << kShift))));
    cv::fillPoly(ids_, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(id), cv::LINE_8,
                 kShift);
  }

  bool free_at(double x, double y, double r) const {
    for (const auto& q : placed_)
      if (std::hypot(x - q.x, y - q.y) < r + q.r_bound + p_.gap_px) return false;
    return true;
  }

  void run() {
    const double W = p_.width_px, H = p_.height_px;
    int id = 1;
    const auto radius = [&] {
      return std::exp(uni(std::log(p_.min_radius_px), std::log(p_.max_radius_px)));
    };
    const auto aspect = [&] { return uni(0, 1) < p_.elongated_fraction ? uni(2, 4) : uni(1, 1.5); };
    // Border fragments: centre close to an edge, so the edge cuts them.
    for (int i = 0; i < p_.n_border; ++i) {
      const double R = std::max(4.0, radius()), asp = aspect(), rb = R * std::sqrt(asp) * 1.3;
      for (int tries = 0; tries < 500; ++tries) {
        const int edge = uni_int(0, 3);
        double x = uni(0, W - 1), y = uni(0, H - 1);
        const double off = uni(-0.3, 0.5) * R;
        if (edge == 0) x = off;
        if (edge == 1) x = W - 1 - off;
        if (edge == 2) y = off;
        if (edge == 3) y = H - 1 - off;
        if (!free_at(x, y, rb)) continue;
        fill(outline(uni_int(0, 2), R, asp, uni(0, std::numbers::pi)), x, y, id++);
        placed_.push_back({x, y, rb});
        break;
      }
    }
    // Touching pairs: two near-round ellipses whose centres are closer than their minor
    // semi-axes add up, so they overlap and form one component.
    for (int i = 0; i < p_.n_touching_pairs; ++i) {
      const double R1 = uni(0.4, 1.0) * p_.max_radius_px * 0.5,
                   R2 = uni(0.4, 1.0) * p_.max_radius_px * 0.5;
      const double a1 = uni(1, 1.4), a2 = uni(1, 1.4);
      const double d = 0.9 * (R1 / std::sqrt(a1) + R2 / std::sqrt(a2));
      const double rb = (d + R1 * std::sqrt(a1) + R2 * std::sqrt(a2)) / 2 * 1.1;
      for (int tries = 0; tries < 500; ++tries) {
        const double x = uni(rb, W - 1 - rb), y = uni(rb, H - 1 - rb),
                     phi = uni(0, std::numbers::pi);
        if (!(rb < W / 2 && rb < H / 2) || !free_at(x, y, rb)) continue;
        const double dx = std::cos(phi) * d / 2, dy = std::sin(phi) * d / 2;
        fill(outline(2, R1, a1, uni(0, std::numbers::pi)), x - dx, y - dy, id++);
        fill(outline(2, R2, a2, uni(0, std::numbers::pi)), x + dx, y + dy, id++);
        placed_.push_back({x, y, rb});
        break;
      }
    }
    // Isolated fragments, largest first so they find room.
    std::vector<double> radii;
    for (int i = 0; i < p_.n_fragments; ++i) radii.push_back(radius());
    std::sort(radii.rbegin(), radii.rend());
    for (double R : radii) {
      const double asp = aspect(), rb = R * std::sqrt(asp) * 1.3 + 1;
      for (int tries = 0; tries < 2000; ++tries) {
        const double x = uni(rb + 1, W - 2 - rb), y = uni(rb + 1, H - 2 - rb);
        if (!(rb + 1 < W - 2 - rb && rb + 1 < H - 2 - rb) || !free_at(x, y, rb)) continue;
        fill(outline(uni_int(0, 2), R, asp, uni(0, std::numbers::pi)), x, y, id++);
        placed_.push_back({x, y, rb});
        break;
      }
    }
  }

  const cv::Mat& ids() const { return ids_; }
  std::mt19937_64& rng() { return rng_; }
  const std::vector<Placed>& placed() const { return placed_; }

 private:
  SyntheticScanParams p_;
  std::mt19937_64 rng_;
  cv::Mat ids_;
  std::vector<Placed> placed_;
};

void check(const SyntheticScanParams& p) {
  const char* o = "SyntheticScanParams";
  if (p.width_px < 1 || p.height_px < 1)
    throw Error::parameter(o, "width_px", fmt::format("{} x {}", p.width_px, p.height_px),
                           "width_px, height_px >= 1");
  if (p.bit_depth != 8 && p.bit_depth != 16)
    throw Error::parameter(o, "bit_depth", std::to_string(p.bit_depth), "8 or 16");
  if (!(p.min_radius_px > 0 && p.max_radius_px >= p.min_radius_px))
    throw Error::parameter(o, "min_radius_px", p.min_radius_px,
                           "0 < min_radius_px <= max_radius_px");
  if (!(p.blur_sigma_px >= 0)) throw Error::parameter(o, "blur_sigma_px", p.blur_sigma_px, ">= 0");
  if (!(p.noise_sigma >= 0)) throw Error::parameter(o, "noise_sigma", p.noise_sigma, ">= 0");
  if (!(p.fragment > 0) || !(p.fragment_min <= p.fragment))
    throw Error::parameter(o, "fragment_min", p.fragment_min,
                           "fragment_min <= fragment, fragment > 0");
}

}  // namespace

SyntheticScan generate_scan(const SyntheticScanParams& p) {
  check(p);
  Drawer d(p);
  d.run();
  const int W = p.width_px, H = p.height_px;
  cv::Mat sig;
  cv::Mat(d.ids() > 0).convertTo(sig, CV_32F, 1.0 / 255);
  if (p.fragment_min >= 0) {  // per-fragment levels, relative to `fragment`
    std::mt19937_64 lr(p.seed ^ 0x6c8e9cf570932bd5ULL);
    std::uniform_real_distribution<double> lu(p.fragment_min / p.fragment, 1.0);
    double max_id = 0;
    cv::minMaxLoc(d.ids(), nullptr, &max_id);
    std::vector<float> rel(static_cast<std::size_t>(max_id) + 1, 1.0f);
    for (auto& r : rel) r = static_cast<float>(lu(lr));
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const int id = d.ids().at<int>(y, x);
        if (id > 0) sig.at<float>(y, x) = rel[static_cast<std::size_t>(id)];
      }
  }
  SyntheticScan out;
  out.truth_mask = GreyImage(W, H, 8);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) out.truth_mask.at(x, y) = d.ids().at<int>(y, x) > 0 ? 255 : 0;
  // Dust: 1-3 px specks away from fragments (their own components, below any sane min area).
  std::uniform_real_distribution<double> u01(0, 1);
  for (int i = 0, tries = 0; i < p.n_dust && tries < 100 * p.n_dust + 100; ++tries) {
    const int x = static_cast<int>(u01(d.rng()) * (W - 2)),
              y = static_cast<int>(u01(d.rng()) * (H - 2));
    bool clear = true;
    for (int v = std::max(0, y - 8); v < std::min(H, y + 10) && clear; ++v)
      for (int q = std::max(0, x - 8); q < std::min(W, x + 10); ++q)
        if (d.ids().at<int>(v, q) > 0) {
          clear = false;
          break;
        }
    if (!clear) continue;
    const float level = static_cast<float>(0.3 + 0.7 * u01(d.rng()));
    const int n = 1 + static_cast<int>(u01(d.rng()) * 3);
    for (int k = 0; k < n; ++k) sig.at<float>(y + k / 2, x + k % 2) = level;
    ++i;
  }
  if (p.blur_sigma_px > 0)
    cv::GaussianBlur(sig, sig, cv::Size(0, 0), p.blur_sigma_px, 0, cv::BORDER_REFLECT);
  const double full = p.bit_depth == 16 ? 65535.0 : 255.0;
  const double phi = std::uniform_real_distribution<double>(0, 2 * std::numbers::pi)(d.rng());
  const double diag = std::hypot(W, H);
  cv::RNG noise(p.seed * 7919 + 17);
  cv::Mat row_noise(1, W, CV_32F);
  out.image = GreyImage(W, H, p.bit_depth);
  for (int y = 0; y < H; ++y) {
    noise.fill(row_noise, cv::RNG::NORMAL, 0.0, p.noise_sigma * full);
    const float* s = sig.ptr<float>(y);
    const float* nz = row_noise.ptr<float>(0);
    for (int x = 0; x < W; ++x) {
      const double bg =
          p.background +
          p.gradient * ((x - W / 2.0) * std::cos(phi) + (y - H / 2.0) * std::sin(phi)) / diag;
      const double v = full * (bg + p.fragment * s[x]) + nz[x];
      out.image.at(x, y) =
          static_cast<std::uint16_t>(std::clamp(std::lround(v), 0L, static_cast<long>(full)));
    }
  }
  out.truth = truth_components(out.truth_mask);
  // Count the parts drawn into each true component.
  cv::Mat tl;
  cv::connectedComponents(d.ids() > 0, tl, 8, CV_32S);
  std::vector<std::vector<int>> parts(out.truth.size() + 1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int c = tl.at<int>(y, x), id = d.ids().at<int>(y, x);
      if (c > 0 && std::find(parts[c].begin(), parts[c].end(), id) == parts[c].end())
        parts[c].push_back(id);
    }
  for (auto& t : out.truth)
    t.n_parts = static_cast<int>(parts[static_cast<std::size_t>(t.id)].size());
  return out;
}

std::vector<TruthComponent> truth_components(const GreyImage& mask) {
  cv::Mat m(mask.height, mask.width, CV_8UC1);
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) m.at<std::uint8_t>(y, x) = mask.at(x, y) > 0 ? 255 : 0;
  cv::Mat labels;
  const int n = cv::connectedComponents(m, labels, 8, CV_32S);
  struct Acc {
    double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    bool border = false;
  };
  std::vector<Acc> acc(static_cast<std::size_t>(n));
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      const int l = labels.at<int>(y, x);
      if (l == 0) continue;
      Acc& a = acc[static_cast<std::size_t>(l)];
      a.n += 1;
      a.sx += x;
      a.sy += y;
      a.sxx += double(x) * x;
      a.syy += double(y) * y;
      a.sxy += double(x) * y;
      a.border |= x == 0 || y == 0 || x == mask.width - 1 || y == mask.height - 1;
    }
  std::vector<TruthComponent> out;
  for (int l = 1; l < n; ++l) {
    const Acc& a = acc[static_cast<std::size_t>(l)];
    TruthComponent t;
    t.id = l;
    t.area_px = static_cast<std::int64_t>(a.n);
    t.cx_px = a.sx / a.n;
    t.cy_px = a.sy / a.n;
    const double vx = a.sxx / a.n - t.cx_px * t.cx_px + 1.0 / 12,
                 vy = a.syy / a.n - t.cy_px * t.cy_px + 1.0 / 12;
    const double cxy = a.sxy / a.n - t.cx_px * t.cy_px;
    const double disc = std::sqrt(0.25 * (vx - vy) * (vx - vy) + cxy * cxy);
    t.sqrt_I1_I2 = std::sqrt((0.5 * (vx + vy) + disc) / (0.5 * (vx + vy) - disc));
    t.touches_border = a.border;
    out.push_back(t);
  }
  return out;
}

void write_truth_csv(const std::vector<TruthComponent>& truth, const std::filesystem::path& path) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path());
    f << "# ground truth of the crisp fragment mask, 8-connected components; moments with "
         "unit-square pixels\n";
    f << "id,area_px,cx,cy,sqrt_I1_I2,touches_border,n_parts\n";
    for (const auto& t : truth)
      f << fmt::format("{},{},{:.6f},{:.6f},{:.6f},{},{}\n", t.id, t.area_px, t.cx_px, t.cy_px,
                       t.sqrt_I1_I2, t.touches_border ? 1 : 0, t.n_parts);
    if (!f) throw Error::output("imaging", path, "write failed");
  }
  out.commit();
}

}  // namespace fragkit::imaging
