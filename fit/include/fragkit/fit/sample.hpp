// A sample of positive values held as distinct sorted values with multiplicities, so
// that ties, integer data and bootstrap resamples (new multiplicities over the same
// values) share one representation and every scan is a single pass.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace fragkit::fit {

/// Distinct values of a sample in ascending order with their multiplicities.
/// Values are in the unit of the data (for fragment tables: mass / m0, dimensionless).
struct Sample {
  std::vector<double> value;      ///< distinct values, ascending, all finite and > 0
  std::vector<double> log_value;  ///< ln(value)
  /// multiplicity of each value (whole numbers, may be 0 in a resample)
  std::vector<double> count;
  double total = 0;  ///< sum of counts: the number of data points
  /// > 0 when every value is a whole multiple of it (counts of particles, integer data):
  /// the discrete models then apply to k = value / lattice_unit. 0 for continuous data.
  double lattice_unit = 0;

  std::size_t distinct() const { return value.size(); }
};

/// Builds a Sample from raw values (any order). Throws fragkit::Error (data) naming
/// `where` and the first value that is not finite and > 0, or when `values` is empty.
Sample make_sample(std::span<const double> values, const char* where = "fit");

/// The same into `out`, reusing its storage, with `values` sorted in place (the semi-parametric
/// bootstrap builds thousands of samples of the same size).
void make_sample_into(std::vector<double>& values, Sample& out, const char* where = "fit");

/// Lattice detection: the unit u (1 for integers, else the smallest value) when all values
/// are whole multiples of u within 1e-9 relative and value/u <= 1e9; otherwise 0.
double detect_lattice_unit(const Sample& s);

/// Index of the first distinct value >= x (distinct() when none).
std::size_t lower_index(const Sample& s, double x);
/// Index one past the last distinct value <= x.
std::size_t upper_index(const Sample& s, double x);

}  // namespace fragkit::fit
