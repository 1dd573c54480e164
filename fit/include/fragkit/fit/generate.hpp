// Seeded samples with known parameters: ground truth for tests, benchmarks, the
// sample tables in data-samples/tables and `fragfit generate`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fragkit/fit/model.hpp"

namespace fragkit::fit {

/// Parameters of a generated sample.
struct GeneratorSpec {
  std::string kind = "powerlaw";  ///< powerlaw | truncated | cutoff | lognormal | exponential
  bool discrete = false;          ///< draw integers k >= xmin (powerlaw/truncated/cutoff only)
  std::size_t n = 1000;           ///< number of values
  double tau = 2.0;               ///< exponent [1]
  double xmin = 1.0;              ///< lower end [unit of x] (integer >= 1 when discrete)
  double xmax = 1e4;              ///< upper end of `truncated` [unit of x]
  double lambda = 1e-3;      ///< cutoff rate of `cutoff` and rate of `exponential` [1/unit of x]
  double mu = 0, sigma = 1;  ///< lognormal parameters of ln x [1]
  std::uint64_t seed = 1;    ///< seed of the GSL mt19937 generator

  /// Throws fragkit::Error (parameter) naming GeneratorSpec::<field> for a bad value.
  void validate() const;
};

/// Draws spec.n values; same spec and seed, same values.
std::vector<double> generate(const GeneratorSpec& spec);

}  // namespace fragkit::fit
