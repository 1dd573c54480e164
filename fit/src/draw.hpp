// Private: draws from fitted or specified models with a caller-owned GSL generator.
#pragma once

#include <gsl/gsl_rng.h>

#include "fragkit/fit/model.hpp"

namespace fragkit::fit::detail {

/// One draw from the model of f (continuous, or discrete on multiples of `unit` when
/// f.discrete). Returns NaN when the model cannot be sampled (e.g. cutoff with tau < 0).
double draw(const ModelFit& f, double unit, gsl_rng* rng);

/// RAII gsl_rng (mt19937) seeded with a 64-bit seed mixed from (seed, stream).
class Rng {
 public:
  Rng(unsigned long long seed, unsigned long long stream);
  ~Rng();
  Rng(const Rng&) = delete;
  Rng& operator=(const Rng&) = delete;
  gsl_rng* get() const { return r_; }

 private:
  gsl_rng* r_;
};

}  // namespace fragkit::fit::detail
