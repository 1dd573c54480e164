// The steps of fit_dataset after the fits (pipeline.cpp): tests between the models, the
// choice among them, the alternatives on the chosen range and the verdict.
#pragma once

#include <vector>

#include "fragkit/fit/pipeline.hpp"
#include "numeric.hpp"

namespace fragkit::fit::detail {

/// The fits of each model in d.models (nullptr: not fitted).
struct FittedModels {
  const ModelFit* pure = nullptr;
  const ModelFit* trunc = nullptr;
  const ModelFit* cut = nullptr;
};
FittedModels fitted_models(const DatasetFit& d);
/// Index of model m in d.models, -1 if not fitted.
int model_index(const DatasetFit& d, Model m);

/// d.tests: the upper-end guard of the pure law, pure vs cutoff (nested), truncated vs
/// cutoff (Vuong, at a common xmin).
void test_between_models(const Sample& s, const FittedModels& m, DatasetFit& d);
/// The chosen model's index (-1: none usable) and d.reason; one_model: a single model was
/// requested. alpha: significance level of the tests.
int choose_model(bool one_model, const FittedModels& m, double alpha, DatasetFit& d);
/// d.tests against the lognormal, exponential and stretched exponential on the chosen range.
void test_alternatives(const Sample& s, DatasetFit& d);
/// d.verdict, d.power_law_rejected, d.exponent_established and d.caveat from the tests.
void write_verdict(const std::vector<Model>& wanted, const ModelFit* pure, double alpha,
                   DatasetFit& d);

}  // namespace fragkit::fit::detail
