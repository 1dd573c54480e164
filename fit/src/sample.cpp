#include "fragkit/fit/sample.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fragkit/error.hpp"

namespace fragkit::fit {

Sample make_sample(std::span<const double> values, const char* where) {
  if (values.empty()) throw Error::data(where, "the sample is empty: nothing to fit");
  std::vector<double> v(values.begin(), values.end());
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || v[i] <= 0)
      throw Error::data(where, fmt::format("value {} (row {}) is not finite and > 0", v[i], i));
  std::sort(v.begin(), v.end());
  Sample s;
  for (double x : v) {
    if (s.value.empty() || x != s.value.back()) {
      s.value.push_back(x);
      s.log_value.push_back(std::log(x));
      s.count.push_back(1);
    } else {
      s.count.back() += 1;
    }
  }
  s.total = static_cast<double>(v.size());
  s.lattice_unit = detect_lattice_unit(s);
  return s;
}

double detect_lattice_unit(const Sample& s) {
  if (s.value.empty()) return 0;
  auto multiples_of = [&](double u) {
    for (double x : s.value) {
      double k = x / u;
      if (k > 1e9 || std::abs(k - std::round(k)) > 1e-9 * k) return false;
    }
    return true;
  };
  bool integers =
      std::all_of(s.value.begin(), s.value.end(), [](double x) { return x == std::round(x); });
  if (integers && s.value.back() <= 1e9) return 1.0;
  if (multiples_of(s.value.front())) return s.value.front();
  return 0;
}

std::size_t lower_index(const Sample& s, double x) {
  return static_cast<std::size_t>(std::lower_bound(s.value.begin(), s.value.end(), x) -
                                  s.value.begin());
}

std::size_t upper_index(const Sample& s, double x) {
  return static_cast<std::size_t>(std::upper_bound(s.value.begin(), s.value.end(), x) -
                                  s.value.begin());
}

}  // namespace fragkit::fit
