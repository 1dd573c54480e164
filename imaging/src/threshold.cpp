#include "threshold.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace fragkit::imaging::detail {

namespace {

// Smooth background b(x, y) = polynomial of degree <= 2 in normalised coordinates.
struct Background {
  int degree = 0;
  double c[6] = {0, 0, 0, 0, 0, 0};
  double x_mid = 0, y_mid = 0, x_scale = 1, y_scale = 1;

  int n_terms() const { return degree == 2 ? 6 : degree == 1 ? 3 : 1; }
  void terms(double x, double y, double* t) const {
    const double u = (x - x_mid) / x_scale, v = (y - y_mid) / y_scale;
    t[0] = 1;
    t[1] = u;
    t[2] = v;
    t[3] = u * u;
    t[4] = u * v;
    t[5] = v * v;
  }
  double eval(double x, double y) const {
    double t[6];
    terms(x, y, t);
    double s = 0;
    for (int i = 0; i < n_terms(); ++i) s += c[i] * t[i];
    return s;
  }
  // Row y as b(x) = r0 + r1 u + r2 u^2, for a fast per-row evaluation.
  void row(double y, double& r0, double& r1, double& r2) const {
    const double v = (y - y_mid) / y_scale;
    r0 = c[0] + (degree >= 1 ? c[2] * v : 0) + (degree == 2 ? c[5] * v * v : 0);
    r1 = degree >= 1 ? c[1] + (degree == 2 ? c[4] * v : 0) : 0;
    r2 = degree == 2 ? c[3] : 0;
  }
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// 1.4826 * median absolute deviation: the standard deviation for Gaussian data.
double robust_sigma(const std::vector<double>& v) {
  const double m = median(v);
  std::vector<double> d(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = std::abs(v[i] - m);
  return 1.4826 * median(std::move(d));
}

struct Blocks {
  int gw = 1, gh = 1;
  std::vector<double> level, xc, yc;  // block median level and centre [px]
  std::vector<int> x0, x1, y0, y1;
};

// Per block, the median of an 8 x 8 grid of samples: robust to fragments covering
// less than half of the block, and cheap (64 reads per block).
template <class T>
Blocks block_medians(const cv::Mat& g, int block) {
  Blocks b;
  b.gw = std::max(1, g.cols / block);
  b.gh = std::max(1, g.rows / block);
  std::vector<int> xs(b.gw + 1), ys(b.gh + 1);
  for (int i = 0; i <= b.gw; ++i)
    xs[i] = i == b.gw ? g.cols : i * block;  // last block takes the rest
  for (int j = 0; j <= b.gh; ++j) ys[j] = j == b.gh ? g.rows : j * block;
  constexpr int kGrid = 8;
  std::vector<double> v;
  for (int j = 0; j < b.gh; ++j)
    for (int i = 0; i < b.gw; ++i) {
      v.clear();
      const int w = xs[i + 1] - xs[i], h = ys[j + 1] - ys[j];
      const int nx = std::min(kGrid, w), ny = std::min(kGrid, h);
      for (int q = 0; q < ny; ++q) {
        const T* row = g.ptr<T>(ys[j] + (2 * q + 1) * h / (2 * ny));
        for (int k = 0; k < nx; ++k) v.push_back(row[xs[i] + (2 * k + 1) * w / (2 * nx)]);
      }
      b.level.push_back(median(v));
      b.xc.push_back(0.5 * (xs[i] + xs[i + 1] - 1));
      b.yc.push_back(0.5 * (ys[j] + ys[j + 1] - 1));
      b.x0.push_back(xs[i]);
      b.x1.push_back(xs[i + 1]);
      b.y0.push_back(ys[j]);
      b.y1.push_back(ys[j + 1]);
    }
  return b;
}

// Least squares on the active blocks through the k x k normal equations (coordinates
// are normalised to [-1, 1], so they are well conditioned); SVD on the small system so a
// degenerate grid still gives an answer.
void fit(Background& bg, const Blocks& b, const std::vector<char>& active) {
  const int k = bg.n_terms();
  cv::Matx66d ata = cv::Matx66d::zeros();
  cv::Vec6d atb = cv::Vec6d::all(0);
  double t[6];
  for (std::size_t i = 0; i < b.level.size(); ++i) {
    if (!active[i]) continue;
    bg.terms(b.xc[i], b.yc[i], t);
    for (int r = 0; r < k; ++r) {
      atb[r] += t[r] * b.level[i];
      for (int c = 0; c < k; ++c) ata(r, c) += t[r] * t[c];
    }
  }
  cv::Mat A(k, k, CV_64F), rhs(k, 1, CV_64F), sol;
  for (int r = 0; r < k; ++r) {
    rhs.at<double>(r) = atb[r];
    for (int c = 0; c < k; ++c) A.at<double>(r, c) = ata(r, c);
  }
  cv::solve(A, rhs, sol, cv::DECOMP_SVD);
  for (int i = 0; i < 6; ++i) bg.c[i] = i < k ? sol.at<double>(i) : 0.0;
}

// Robust fit: refit after rejecting blocks far above (fragments) or below the surface.
Background fit_background(const Blocks& b, int width, int height, std::vector<char>& active) {
  Background bg;
  bg.x_mid = 0.5 * (width - 1);
  bg.y_mid = 0.5 * (height - 1);
  bg.x_scale = std::max(1.0, 0.5 * width);
  bg.y_scale = std::max(1.0, 0.5 * height);
  bg.degree = (b.gw >= 3 && b.gh >= 3) ? 2 : (b.gw >= 2 || b.gh >= 2) ? 1 : 0;
  active.assign(b.level.size(), 1);
  // Start from the median level so the first rejection is not pulled by bright blocks.
  bg.c[0] = median(b.level);
  for (int it = 0; it < 12; ++it) {
    std::vector<double> r(b.level.size()), ra;
    for (std::size_t i = 0; i < r.size(); ++i) {
      r[i] = b.level[i] - bg.eval(b.xc[i], b.yc[i]);
      if (active[i]) ra.push_back(r[i]);
    }
    const double s = std::max(robust_sigma(ra), 0.5);  // floor: about the level quantisation
    std::vector<char> next(r.size());
    std::size_t n_active = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      next[i] = r[i] <= 3 * s && r[i] >= -5 * s;
      n_active += next[i];
    }
    if (n_active < static_cast<std::size_t>(bg.n_terms())) break;
    const bool same = next == active && it > 0;
    active = std::move(next);
    fit(bg, b, active);
    if (same) break;
  }
  return bg;
}

template <class T>
double pixel_noise(const cv::Mat& g, const Blocks& b, const std::vector<char>& active,
                   const Background& bg) {
  std::size_t n_pix = 0;
  for (std::size_t i = 0; i < active.size(); ++i)
    if (active[i]) n_pix += std::size_t(b.x1[i] - b.x0[i]) * (b.y1[i] - b.y0[i]);
  const int stride = std::max<int>(1, static_cast<int>(std::sqrt(double(n_pix) / 2e5)));
  std::vector<double> r;
  for (std::size_t i = 0; i < active.size(); ++i) {
    if (!active[i]) continue;
    for (int y = b.y0[i]; y < b.y1[i]; y += stride) {
      const T* row = g.ptr<T>(y);
      for (int x = b.x0[i]; x < b.x1[i]; x += stride) r.push_back(row[x] - bg.eval(x, y));
    }
  }
  return robust_sigma(r);
}

template <class T>
RowLevels automatic(const cv::Mat& g, int max_level, const ScanParams& p, ThresholdInfo& info) {
  const Blocks b = block_medians<T>(g, p.block_px);
  std::vector<char> active;
  const Background bg = fit_background(b, g.cols, g.rows, active);
  // Floor: quantisation noise of integer levels (1/sqrt(12)) on a noise-free image.
  const double sigma = std::max(pixel_noise<T>(g, b, active, bg), 0.29);
  const double t_min = p.noise_sigmas * sigma;
  info.background_level = bg.eval(0.5 * (g.cols - 1), 0.5 * (g.rows - 1));
  info.noise_sigma = sigma;

  RowLevels rl;
  rl.width = g.cols;
  rl.max_level = max_level;
  rl.degree = bg.degree;
  std::copy(std::begin(bg.c), std::end(bg.c), rl.c);
  rl.x_mid = bg.x_mid;
  rl.y_mid = bg.y_mid;
  rl.x_scale = bg.x_scale;
  rl.y_scale = bg.y_scale;

  // Histogram of the residual above t_min, residual = v - floor(b + 0.5), over about
  // 1000 evenly spaced rows (all rows of a smaller scan): plenty for its mode, the
  // fragment level, at a fraction of a pass over a large scan.
  const int lo = static_cast<int>(std::floor(t_min)) + 1;
  std::vector<std::uint64_t> hist(static_cast<std::size_t>(std::max(0, max_level - lo + 1)), 0);
  std::vector<int> level(static_cast<std::size_t>(g.cols));
  std::uint64_t above = 0;
  rl.offset = 0.5;
  const int stride = std::max(1, g.rows / 1000);
  for (int y = 0; y < g.rows; y += stride) {
    rl.fill_int(y, level.data());
    const T* row = g.ptr<T>(y);
    for (int x = 0; x < g.cols; ++x) {
      const int r = int(row[x]) - level[x];
      if (r >= lo && r <= max_level) {
        ++hist[static_cast<std::size_t>(r - lo)];
        ++above;
      }
    }
  }
  above *= static_cast<std::uint64_t>(stride);  // estimate over all rows
  double contrast = 0;
  if (above >= static_cast<std::uint64_t>(std::max<std::int64_t>(1, p.min_area_px))) {
    // Mode of the histogram smoothed over about one noise sigma, searched only at or above
    // half of its 95th percentile. Below that lie the blur halos and partial edge pixels:
    // without noise the 6-sigma floor is a few grey levels, and the halo's slowly falling
    // tail puts more pixels on each low level than a fragment plateau has (the threshold
    // then sat 2 levels above the background); on a page of small blurred fragments most
    // pixels are partial. The 95th percentile is set by the fragment plateaus.
    const int w = std::max(1, static_cast<int>(std::lround(sigma)));
    std::vector<std::uint64_t> cum(hist.size() + 1, 0);
    for (std::size_t i = 0; i < hist.size(); ++i) cum[i + 1] = cum[i] + hist[i];
    std::size_t q95 = 0;
    while (q95 + 1 < hist.size() && 20 * cum[q95 + 1] < 19 * cum.back()) ++q95;
    const std::size_t from = static_cast<std::size_t>(std::max(0.0, 0.5 * double(lo + q95) - lo));
    std::uint64_t best = 0;
    for (std::size_t i = from; i < hist.size(); ++i) {
      const std::size_t a = i >= std::size_t(w) ? i - w : 0, e = std::min(hist.size(), i + w + 1);
      const std::uint64_t s = cum[e] - cum[a];
      if (s > best) {
        best = s;
        contrast = lo + static_cast<double>(i);
      }
    }
  }
  info.fragment_contrast = contrast;
  const double t = std::max(t_min, p.edge_fraction * contrast);
  info.threshold_level = t;
  rl.offset = t;
  return rl;
}

}  // namespace

void RowLevels::fill_int(int y, int* level) const {
  if (degree < 0) {  // fixed level: v > L exactly when v > floor(L)
    const int l = static_cast<int>(std::floor(offset));
    std::fill(level, level + width, l);
    return;
  }
  const double v = (y - y_mid) / y_scale;
  const double r0 = c[0] + (degree >= 1 ? c[2] * v : 0) + (degree == 2 ? c[5] * v * v : 0);
  const double r1 = degree >= 1 ? c[1] + (degree == 2 ? c[4] * v : 0) : 0;
  const double r2 = degree == 2 ? c[3] : 0;
  // floor(b + offset) by truncation after a shift by 2^17: exact for every level a 16-bit
  // image can have, and it vectorises (std::floor does not without SSE4.1).
  const double inv = 1.0 / x_scale, base = r0 + offset + 131072.0;
  for (int x = 0; x < width; ++x) {
    const double u = (x - x_mid) * inv;
    level[x] = static_cast<int>(base + (r1 + r2 * u) * u) - 131072;
  }
}

void RowLevels::fill(int y, std::uint16_t* level, int* scratch) const {
  fill_int(y, scratch);
  // Levels below 0 (background + threshold < 0, not met in practice) are clamped to 0.
  for (int x = 0; x < width; ++x)
    level[x] = static_cast<std::uint16_t>(std::clamp(scratch[x], 0, max_level));
}

RowLevels foreground_levels(const cv::Mat& grey, int max_level, const ScanParams& p,
                            ThresholdInfo& info) {
  if (p.threshold_mode == ThresholdMode::fixed) {
    info.threshold_level = p.fixed_level;
    RowLevels rl;
    rl.width = grey.cols;
    rl.max_level = max_level;
    rl.degree = -1;
    rl.offset = std::min<double>(p.fixed_level, max_level);
    return rl;
  }
  return grey.depth() == CV_16U ? automatic<std::uint16_t>(grey, max_level, p, info)
                                : automatic<std::uint8_t>(grey, max_level, p, info);
}

namespace {
template <class T>
cv::Mat apply(const cv::Mat& g, const RowLevels& rl) {
  cv::Mat mask(g.rows, g.cols, CV_8UC1);
  std::vector<std::uint16_t> level(static_cast<std::size_t>(g.cols));
  std::vector<int> scratch(static_cast<std::size_t>(g.cols));
  for (int y = 0; y < g.rows; ++y) {
    rl.fill(y, level.data(), scratch.data());
    const T* row = g.ptr<T>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < g.cols; ++x) m[x] = row[x] > level[x] ? 255 : 0;
  }
  return mask;
}
}  // namespace

cv::Mat foreground_mask(const cv::Mat& grey, const RowLevels& rl) {
  return grey.depth() == CV_16U ? apply<std::uint16_t>(grey, rl) : apply<std::uint8_t>(grey, rl);
}

void fill_holes(cv::Mat& mask, int connectivity) {
  cv::Mat inv = mask == 0, labels, stats, centroids;
  // Background uses the dual connectivity so holes and fragments do not leak into each other.
  const int n = cv::connectedComponentsWithStats(inv, labels, stats, centroids,
                                                 connectivity == 8 ? 4 : 8, CV_32S);
  std::vector<char> hole(static_cast<std::size_t>(n), 0);
  for (int l = 1; l < n; ++l) {
    const int x = stats.at<int>(l, cv::CC_STAT_LEFT), y = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    hole[l] = x > 0 && y > 0 && x + w < mask.cols && y + h < mask.rows;
  }
  for (int y = 0; y < mask.rows; ++y) {
    const int* lr = labels.ptr<int>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x)
      if (hole[lr[x]]) m[x] = 255;
  }
}

}  // namespace fragkit::imaging::detail
