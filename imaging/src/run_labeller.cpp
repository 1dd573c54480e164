#include "run_labeller.hpp"

#include <algorithm>
#include <numeric>

namespace fragkit::imaging::detail {

namespace {

int find(std::vector<int>& parent, int a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];  // path halving
    a = parent[a];
  }
  return a;
}

template <class T>
RunLabelling label(const cv::Mat& g, const RowLevels& levels, int connectivity) {
  // 8-connectivity: runs in adjacent rows touch when they overlap or meet at a corner.
  const int reach = connectivity == 8 ? 1 : 0;
  RunLabelling out;
  std::vector<int> parent{0};
  std::vector<Component> prov{Component{}};
  std::vector<std::uint16_t> level(static_cast<std::size_t>(g.cols));
  std::vector<int> scratch(static_cast<std::size_t>(g.cols));
  std::size_t prev_begin = 0, prev_end = 0;
  for (int y = 0; y < g.rows; ++y) {
    levels.fill(y, level.data(), scratch.data());
    const T* row = g.ptr<T>(y);
    const std::size_t cur_begin = out.runs.size();
    std::size_t j = prev_begin;
    for (int x = 0; x < g.cols;) {
      while (x < g.cols && !(row[x] > level[x])) ++x;
      if (x >= g.cols) break;
      const int x0 = x;
      while (x < g.cols && row[x] > level[x]) ++x;
      const int x1 = x;
      // Previous-row runs ending before this one can reach are skipped for good.
      while (j < prev_end && out.runs[j].x1 + reach <= x0) ++j;
      int l = 0;
      for (std::size_t k = j; k < prev_end && out.runs[k].x0 < x1 + reach; ++k) {
        const int r = find(parent, out.runs[k].label);
        if (l == 0)
          l = r;
        else if (r != l) {
          // Keep the smaller label as root: it was created first (raster order).
          const int lo = std::min(l, r), hi = std::max(l, r);
          parent[hi] = lo;
          l = lo;
        }
      }
      if (l == 0) {
        l = static_cast<int>(parent.size());
        parent.push_back(l);
        Component c;
        c.x0 = x0;
        c.y0 = y;
        c.x1 = x1 - 1;
        c.y1 = y;
        prov.push_back(c);
      }
      Component& c = prov[static_cast<std::size_t>(l)];
      c.sums.add_run(y, x0, x1);
      c.x0 = std::min(c.x0, x0);
      c.x1 = std::max(c.x1, x1 - 1);
      c.y1 = y;
      out.runs.push_back({y, x0, x1, l});
    }
    prev_begin = cur_begin;
    prev_end = out.runs.size();
  }
  // Merge each provisional label into its root (moments are additive), then number the
  // roots 1..n in creation order.
  std::vector<int> final_label(parent.size(), 0);
  out.comps.push_back(Component{});
  for (std::size_t l = 1; l < parent.size(); ++l) {
    const int r = find(parent, static_cast<int>(l));
    if (r == static_cast<int>(l)) {
      final_label[l] = static_cast<int>(out.comps.size());
      out.comps.push_back(prov[l]);
      out.comps.back().label = final_label[l];
    } else {
      Component& root =
          out.comps[static_cast<std::size_t>(final_label[static_cast<std::size_t>(r)])];
      const Component& c = prov[l];
      root.sums.add(c.sums);
      root.x0 = std::min(root.x0, c.x0);
      root.x1 = std::max(root.x1, c.x1);
      root.y0 = std::min(root.y0, c.y0);
      root.y1 = std::max(root.y1, c.y1);
      final_label[l] = final_label[static_cast<std::size_t>(r)];
    }
  }
  for (Run& run : out.runs) run.label = final_label[static_cast<std::size_t>(run.label)];
  return out;
}

}  // namespace

RunLabelling label_runs(const cv::Mat& grey, const RowLevels& levels, int connectivity) {
  return grey.depth() == CV_16U ? label<std::uint16_t>(grey, levels, connectivity)
                                : label<std::uint8_t>(grey, levels, connectivity);
}

cv::Mat paint_labels(const RunLabelling& rl, int rows, int cols) {
  cv::Mat labels(rows, cols, CV_32S, cv::Scalar(0));
  for (const Run& r : rl.runs)
    std::fill(labels.ptr<int>(r.y) + r.x0, labels.ptr<int>(r.y) + r.x1, r.label);
  return labels;
}

}  // namespace fragkit::imaging::detail
