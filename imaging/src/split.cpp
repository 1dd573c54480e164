#include "split.hpp"

#include <opencv2/imgproc.hpp>
#include <queue>
#include <tuple>

namespace fragkit::imaging::detail {

namespace {

// Pieces of one component, or an empty vector when it has a single marker.
std::vector<Component> split_one(cv::Mat& labels, const Component& c, int& next_label,
                                 const ScanParams& p) {
  const int w = c.x1 - c.x0 + 1, h = c.y1 - c.y0 + 1;
  cv::Mat m(h + 2, w + 2, CV_8UC1, cv::Scalar(0));  // 1-px frame: outside is background
  for (int y = 0; y < h; ++y) {
    const int* r = labels.ptr<int>(c.y0 + y) + c.x0;
    std::uint8_t* o = m.ptr<std::uint8_t>(y + 1) + 1;
    for (int x = 0; x < w; ++x) o[x] = r[x] == c.label ? 255 : 0;
  }
  cv::Mat dist;
  cv::distanceTransform(m, dist, cv::DIST_L2, cv::DIST_MASK_5);
  const float tol = static_cast<float>(p.split_tolerance_px);
  // Markers: the extended maxima of dynamic >= tol, EMAX = RMAX(HMAX_tol(dist)) (Soille,
  // Morphological Image Analysis, 2nd ed., 6.3): HMAX by reconstruction by dilation of
  // (dist - tol) under dist, RMAX of that as the pixels a reconstruction of (HMAX - d)
  // cannot raise back (the flat tops of the domes, however wide).
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  const auto reconstruct = [&](cv::Mat marker, const cv::Mat& mask) {
    cv::Mat prev;
    do {
      prev = marker.clone();
      cv::dilate(marker, marker, k);
      marker = cv::min(marker, mask);
    } while (cv::norm(marker, prev, cv::NORM_INF) > 0);
    return marker;
  };
  const cv::Mat hmax = reconstruct(cv::max(dist - tol, 0.0f), dist);
  constexpr float kDelta = 1e-2f;
  const cv::Mat lowered = reconstruct(hmax - kDelta, hmax);
  cv::Mat markers = (hmax - lowered > 0.5f * kDelta) & (m > 0);
  cv::Mat mk;
  const int n_markers = cv::connectedComponents(markers, mk, 8, CV_32S) - 1;
  if (n_markers <= 1) return {};

  // Flood from the markers in order of decreasing distance (watershed without lines,
  // so every pixel of the component goes to exactly one piece and the area is kept).
  using Item = std::tuple<float, int, int>;
  std::priority_queue<Item> q;
  for (int y = 1; y <= h; ++y)
    for (int x = 1; x <= w; ++x)
      if (mk.at<int>(y, x) > 0) q.emplace(dist.at<float>(y, x), x, y);
  while (!q.empty()) {
    const auto [d, x, y] = q.top();
    q.pop();
    const int l = mk.at<int>(y, x);
    static constexpr int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int i = 0; i < 4; ++i) {
      const int u = x + dx[i], v = y + dy[i];
      if (m.at<std::uint8_t>(v, u) && mk.at<int>(v, u) == 0) {
        mk.at<int>(v, u) = l;
        q.emplace(dist.at<float>(v, u), u, v);
      }
    }
    (void)d;
  }
  // 8-connected diagonal-only pixels not reached by the 4-neighbour flood join a diagonal
  // neighbour.
  for (int y = 1; y <= h; ++y)
    for (int x = 1; x <= w; ++x)
      if (m.at<std::uint8_t>(y, x) && mk.at<int>(y, x) == 0)
        for (int v = y - 1; v <= y + 1 && !mk.at<int>(y, x); ++v)
          for (int u = x - 1; u <= x + 1; ++u)
            if (mk.at<int>(v, u) > 0) {
              mk.at<int>(y, x) = mk.at<int>(v, u);
              break;
            }

  std::vector<Component> pieces(static_cast<std::size_t>(n_markers));
  for (int i = 0; i < n_markers; ++i) {
    pieces[i].label = next_label++;
    pieces[i].x0 = c.x0;  // sums relative to the parent's corner; bbox tightened below
    pieces[i].y0 = c.y0;
    pieces[i].x1 = c.x0;
    pieces[i].y1 = c.y0;
  }
  std::vector<int> bx0(n_markers, c.x1), by0(n_markers, c.y1), bx1(n_markers, c.x0),
      by1(n_markers, c.y0);
  for (int y = 0; y < h; ++y) {
    int* r = labels.ptr<int>(c.y0 + y) + c.x0;
    for (int x = 0; x < w; ++x) {
      const int l = mk.at<int>(y + 1, x + 1);
      if (l <= 0 || r[x] != c.label) continue;
      auto& pc = pieces[static_cast<std::size_t>(l - 1)];
      r[x] = pc.label;
      pc.sums.add_run(y, x, x + 1);
      bx0[l - 1] = std::min(bx0[l - 1], c.x0 + x);
      bx1[l - 1] = std::max(bx1[l - 1], c.x0 + x);
      by0[l - 1] = std::min(by0[l - 1], c.y0 + y);
      by1[l - 1] = std::max(by1[l - 1], c.y0 + y);
    }
  }
  // Re-express sums relative to each piece's own box corner (shape_from_sums uses x0, y0).
  for (int i = 0; i < n_markers; ++i) {
    MomentSums s = pieces[i].sums;
    const std::int64_t ox = bx0[i] - c.x0, oy = by0[i] - c.y0;
    MomentSums t;
    t.n = s.n;
    t.sx = s.sx - ox * s.n;
    t.sy = s.sy - oy * s.n;
    t.sxx = s.sxx - 2 * ox * s.sx + ox * ox * s.n;
    t.syy = s.syy - 2 * oy * s.sy + oy * oy * s.n;
    t.sxy = s.sxy - ox * s.sy - oy * s.sx + ox * oy * s.n;
    pieces[i].sums = t;
    pieces[i].x0 = pieces[i].ox = bx0[i];
    pieces[i].y0 = pieces[i].oy = by0[i];
    pieces[i].x1 = bx1[i];
    pieces[i].y1 = by1[i];
  }
  return pieces;
}

}  // namespace

std::vector<Component> split_touching(cv::Mat& labels, std::vector<Component> comps,
                                      const ScanParams& p) {
  int next_label = static_cast<int>(comps.size());
  std::vector<Component> out;
  out.reserve(comps.size());
  for (const Component& c : comps) {
    // Too small to hold two fragments above the detection limit: keep as is.
    if (c.label == 0 || c.sums.n < 2 * p.min_area_px) {
      out.push_back(c);
      continue;
    }
    std::vector<Component> pieces = split_one(labels, c, next_label, p);
    if (pieces.empty())
      out.push_back(c);
    else
      out.insert(out.end(), pieces.begin(), pieces.end());
  }
  return out;
}

}  // namespace fragkit::imaging::detail
