#include "fragkit/fit/sample.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

#include "fragkit/error.hpp"

namespace fragkit::fit {

namespace {

// Sorts positive finite doubles: their bit patterns order as they do, so an LSD radix sort
// on 11-bit digits (digits all keys share are skipped) gives std::sort's result in O(n).
void sort_positive(std::vector<double>& v) {
  if (v.size() < 4096) {
    std::sort(v.begin(), v.end());
    return;
  }
  constexpr int kBits = 11, kBuckets = 1 << kBits;
  thread_local std::vector<std::uint64_t> a, b;  // reused: the bootstrap sorts many samples
  thread_local std::vector<std::size_t> count(kBuckets);
  a.resize(v.size());
  b.resize(v.size());
  std::memcpy(a.data(), v.data(), v.size() * sizeof(double));
  for (int shift = 0; shift < 64; shift += kBits) {
    std::fill(count.begin(), count.end(), 0);
    for (std::uint64_t k : a) ++count[(k >> shift) & (kBuckets - 1)];
    if (count[(a[0] >> shift) & (kBuckets - 1)] == a.size()) continue;  // one digit for all
    std::size_t at = 0;
    for (auto& c : count) at += std::exchange(c, at);
    for (std::uint64_t k : a) b[count[(k >> shift) & (kBuckets - 1)]++] = k;
    a.swap(b);
  }
  std::memcpy(v.data(), a.data(), v.size() * sizeof(double));
}

}  // namespace

Sample make_sample(std::span<const double> values, const char* where) {
  std::vector<double> v(values.begin(), values.end());
  Sample s;
  make_sample_into(v, s, where);
  return s;
}

void make_sample_into(std::vector<double>& v, Sample& s, const char* where) {
  if (v.empty()) throw Error::data(where, "the sample is empty: nothing to fit");
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || v[i] <= 0)
      throw Error::data(where, fmt::format("value {} (row {}) is not finite and > 0", v[i], i));
  sort_positive(v);
  s.value.clear();
  s.log_value.clear();
  s.count.clear();
  s.value.reserve(v.size());
  s.log_value.reserve(v.size());
  s.count.reserve(v.size());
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
