#include "fragkit/fit/generate.hpp"

#include <gsl/gsl_randist.h>

#include <cmath>

#include "draw.hpp"
#include "fragkit/error.hpp"

namespace fragkit::fit {

void GeneratorSpec::validate() const {
  const char* o = "GeneratorSpec";
  if (kind != "powerlaw" && kind != "truncated" && kind != "cutoff" && kind != "lognormal" &&
      kind != "exponential")
    throw Error::parameter(o, "kind", kind,
                           "one of powerlaw, truncated, cutoff, lognormal, exponential");
  if (n == 0) throw Error::parameter(o, "n", "0", "n >= 1");
  if (!(xmin > 0) || !std::isfinite(xmin))
    throw Error::parameter(o, "xmin", xmin, "xmin > 0 and finite");
  if (discrete && xmin != std::floor(xmin))
    throw Error::parameter(o, "xmin", xmin, "a whole number >= 1 for discrete samples");
  if (discrete && (kind == "lognormal" || kind == "exponential"))
    throw Error::parameter(o, "discrete", "true",
                           "only powerlaw, truncated or cutoff samples are discrete");
  if (kind == "powerlaw" && !(tau > 1))
    throw Error::parameter(o, "tau", tau, "tau > 1 for a pure power law");
  if (kind == "truncated" && !(xmax > xmin && std::isfinite(xmax)))
    throw Error::parameter(o, "xmax", xmax, "xmin < xmax < inf");
  if ((kind == "cutoff" || kind == "exponential") && !(lambda > 0 && std::isfinite(lambda)))
    throw Error::parameter(o, "lambda", lambda, "lambda > 0 and finite");
  if (kind == "cutoff" && !(tau >= 0))
    throw Error::parameter(o, "tau", tau, "tau >= 0 for the cutoff sampler");
  if (kind == "lognormal" && !(sigma > 0)) throw Error::parameter(o, "sigma", sigma, "sigma > 0");
  if (!std::isfinite(tau)) throw Error::parameter(o, "tau", tau, "finite");
}

std::vector<double> generate(const GeneratorSpec& spec) {
  spec.validate();
  detail::Rng rng(spec.seed, 0);
  std::vector<double> out;
  out.reserve(spec.n);
  if (spec.kind == "lognormal") {
    for (std::size_t i = 0; i < spec.n; ++i)
      out.push_back(gsl_ran_lognormal(rng.get(), spec.mu, spec.sigma));
    return out;
  }
  if (spec.kind == "exponential") {
    for (std::size_t i = 0; i < spec.n; ++i)
      out.push_back(spec.xmin + gsl_ran_exponential(rng.get(), 1 / spec.lambda));
    return out;
  }
  ModelFit f;
  f.model = spec.kind == "powerlaw"    ? Model::powerlaw
            : spec.kind == "truncated" ? Model::truncated
                                       : Model::cutoff;
  f.discrete = spec.discrete;
  f.tau = spec.tau;
  f.xmin = spec.xmin;
  f.xmax = f.model == Model::truncated ? spec.xmax : INFINITY;
  f.lambda = f.model == Model::cutoff ? spec.lambda : 0;
  for (std::size_t i = 0; i < spec.n; ++i) {
    double x = detail::draw(f, 1.0, rng.get());
    if (!std::isfinite(x))
      throw Error::numerical("generate", "the sampler failed for these parameters");
    out.push_back(x);
  }
  return out;
}

}  // namespace fragkit::fit
