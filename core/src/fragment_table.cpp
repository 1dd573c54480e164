#include "fragkit/fragment_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "fragkit/error.hpp"

namespace fragkit {

const char* to_string(Source s) {
  switch (s) {
    case Source::experiment:
      return "experiment";
    case Source::simulation:
      return "simulation";
    case Source::user:
      return "user";
  }
  return "user";
}

namespace {

template <class V>
void check_length(const std::string& where, const char* column, const V& v, std::size_t n,
                  bool optional) {
  if (optional && v.empty()) return;
  if (v.size() != n)
    throw Error::data(
        where, fmt::format("column '{}' has {} entries, expected {} (one per fragment)", column,
                           v.size(), n));
}

void check_finite(const std::string& where, const char* column, const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw Error::data(where,
                        fmt::format("column '{}' row {}: value {} is not finite", column, i, v[i]));
}

}  // namespace

void FragmentTable::validate(const std::string& where) const {
  const std::size_t n = mass.size();
  if (n == 0)
    throw Error::data(where, "empty sample: the table holds no fragments (expected at least one)");
  const bool cal = calibrated();
  if (cal && (!std::isfinite(m0) || m0 <= 0))
    throw Error::data(where,
                      fmt::format("attribute 'm0' = {}: expected a finite reference mass > 0 "
                                  "(or nan: masses not calibrated)",
                                  m0));
  if (!std::isfinite(detection_limit) || detection_limit < 0)
    throw Error::data(where,
                      fmt::format("attribute 'detection_limit' = {}: expected a finite value >= 0",
                                  detection_limit));
  check_length(where, "mass_rel", mass_rel, n, false);
  check_length(where, "sample", sample, n, false);
  check_length(where, "label", label, n, true);
  check_length(where, "area_px", area_px, n, true);
  check_length(where, "area_m2", area_m2, n, true);
  check_length(where, "cx", cx_px, n, true);
  check_length(where, "cy", cy_px, n, true);
  check_length(where, "sqrt_I1_I2", sqrt_I1_I2, n, true);
  check_length(where, "touches_border", touches_border, n, true);
  check_length(where, "n_particles", n_particles, n, true);
  check_length(where, "velocity", velocity, n, true);
  check_length(where, "phi", phi, n, true);
  for (std::size_t i = 0; i < n; ++i) {
    if (!cal) {  // only relative masses: mass is NaN, mass_rel carries the distribution
      if (!std::isnan(mass[i]))
        throw Error::data(
            where, fmt::format("column 'mass' row {}: value {} with m0 = nan (not calibrated): "
                               "expected nan",
                               i, mass[i]));
      if (!(std::isfinite(mass_rel[i]) && mass_rel[i] > 0))
        throw Error::data(where,
                          fmt::format("column 'mass_rel' row {}: value {} is not finite and > 0", i,
                                      mass_rel[i]));
      if (sample[i] < 0)
        throw Error::data(
            where, fmt::format("column 'sample' row {}: value {} is negative", i, sample[i]));
      continue;
    }
    if (!(std::isfinite(mass[i]) && mass[i] > 0))
      throw Error::data(
          where,
          fmt::format("column 'mass' row {}: value {} is not a finite mass > 0", i, mass[i]));
    const double expect = mass[i] / m0;
    if (!(std::abs(mass_rel[i] - expect) <= 1e-9 * expect))
      throw Error::data(
          where, fmt::format("column 'mass_rel' row {}: value {} differs from mass/m0 = {}", i,
                             mass_rel[i], expect));
    if (sample[i] < 0)
      throw Error::data(where,
                        fmt::format("column 'sample' row {}: value {} is negative", i, sample[i]));
  }
  check_finite(where, "area_m2", area_m2);
  check_finite(where, "cx", cx_px);
  check_finite(where, "cy", cy_px);
  check_finite(where, "sqrt_I1_I2", sqrt_I1_I2);
  check_finite(where, "phi", phi);
  for (std::size_t i = 0; i < velocity.size(); ++i)
    for (double c : velocity[i])
      if (!std::isfinite(c))
        throw Error::data(
            where, fmt::format("column 'velocity' row {}: component {} is not finite", i, c));
}

FragmentTable FragmentTable::select_sample(std::int64_t id) const {
  FragmentTable out = *this;
  auto keep = [&](auto& dst, const auto& src) {
    dst.clear();
    if (src.empty()) return;
    for (std::size_t i = 0; i < sample.size(); ++i)
      if (sample[i] == id) dst.push_back(src[i]);
  };
  keep(out.mass, mass);
  keep(out.mass_rel, mass_rel);
  keep(out.label, label);
  keep(out.area_px, area_px);
  keep(out.area_m2, area_m2);
  keep(out.cx_px, cx_px);
  keep(out.cy_px, cy_px);
  keep(out.sqrt_I1_I2, sqrt_I1_I2);
  keep(out.touches_border, touches_border);
  keep(out.n_particles, n_particles);
  keep(out.velocity, velocity);
  keep(out.phi, phi);
  keep(out.sample, sample);
  return out;
}

std::size_t FragmentTable::sample_count() const {
  return std::set<std::int64_t>(sample.begin(), sample.end()).size();
}

void FragmentTable::append(const FragmentTable& o) {
  if (o.size() == 0) return;
  if (size() == 0) {
    *this = o;
    return;
  }
  if (!calibrated() || !o.calibrated())
    throw Error::data("fragment table",
                      "cannot append tables whose masses are not calibrated (m0 = nan): "
                      "their relative masses have different normalisations");
  if (o.source != source)
    throw Error::data("fragment table", fmt::format("cannot append a '{}' table to a '{}' table",
                                                    to_string(o.source), to_string(source)));
  std::int64_t shift = 0;
  for (auto s : sample) shift = std::max(shift, s + 1);
  shift = std::max<std::int64_t>(shift, static_cast<std::int64_t>(sample_names.size()));
  auto cat = [&](auto& dst, const auto& src, const char* col) {
    if (dst.empty() != src.empty())
      throw Error::data("fragment table",
                        fmt::format("cannot append: column '{}' present in only one table", col));
    dst.insert(dst.end(), src.begin(), src.end());
  };
  // mass_rel is recomputed against our m0 so the invariant mass_rel = mass/m0 holds.
  for (double m : o.mass) mass_rel.push_back(m / m0);
  mass.insert(mass.end(), o.mass.begin(), o.mass.end());
  for (auto s : o.sample) sample.push_back(s + shift);
  cat(label, o.label, "label");
  cat(area_px, o.area_px, "area_px");
  cat(area_m2, o.area_m2, "area_m2");
  cat(cx_px, o.cx_px, "cx");
  cat(cy_px, o.cy_px, "cy");
  cat(sqrt_I1_I2, o.sqrt_I1_I2, "sqrt_I1_I2");
  cat(touches_border, o.touches_border, "touches_border");
  cat(n_particles, o.n_particles, "n_particles");
  cat(velocity, o.velocity, "velocity");
  cat(phi, o.phi, "phi");
  if (!o.sample_names.empty()) {
    sample_names.resize(static_cast<std::size_t>(shift));
    sample_names.insert(sample_names.end(), o.sample_names.begin(), o.sample_names.end());
  }
  detection_limit = std::max(detection_limit, o.detection_limit);
}

}  // namespace fragkit
