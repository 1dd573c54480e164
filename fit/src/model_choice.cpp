// Tests between the models, model choice, alternatives and verdict of fit_dataset.
#include "model_choice.hpp"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "fragkit/fit/estimators.hpp"

namespace fragkit::fit::detail {
namespace {

std::string g(double v, int digits = 4) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.{}g}", v, digits);
}

}  // namespace

int model_index(const DatasetFit& d, Model m) {
  for (std::size_t i = 0; i < d.models.size(); ++i)
    if (d.models[i].model == m) return static_cast<int>(i);
  return -1;
}

FittedModels fitted_models(const DatasetFit& d) {
  auto at = [&](Model m) {
    const int i = model_index(d, m);
    return i >= 0 ? &d.models[static_cast<std::size_t>(i)] : nullptr;
  };
  return {at(Model::powerlaw), at(Model::truncated), at(Model::cutoff)};
}

void test_between_models(const Sample& s, const FittedModels& m, DatasetFit& d) {
  const ModelFit* pure = m.pure;
  const ModelFit* trunc = m.trunc;
  const ModelFit* cut = m.cut;
  if (pure && std::isfinite(pure->tau))
    d.tests.upper_log_p = upper_end_log_p(*pure, s.value.back());
  // Nested test on the cutoff model's tail: the pure law refitted at the same xmin.
  if (pure && cut && cut->usable()) {
    ModelFit pure_there = fit_model(s, Model::powerlaw, cut->xmin, INFINITY);
    d.tests.pure_vs_cutoff = nested_cutoff_test(pure_there, *cut);
  }
  if (trunc && cut && trunc->usable() && cut->usable() && cut->xmin == trunc->xmin)
    d.tests.truncated_vs_cutoff = vuong_test(
        s, trunc->xmin, trunc->xmax, [&](double x) { return trunc->log_density(x); },
        [&](double x) { return cut->log_density(x); }, "cutoff");
}

int choose_model(bool one_model, const FittedModels& m, double a, DatasetFit& d) {
  const ModelFit* pure = m.pure;
  const ModelFit* trunc = m.trunc;
  const ModelFit* cut = m.cut;
  int chosen = -1;
  if (one_model) {
    if (d.models[0].usable()) {
      chosen = 0;
      d.reason = "requested with --model";
    }
  } else if (pure && pure->usable()) {
    const NestedTest& t = d.tests.pure_vs_cutoff;
    if (cut && cut->usable() && t.ok && t.p < a) {
      chosen = model_index(d, Model::cutoff);
      d.reason = fmt::format(
          "an exponential cutoff improves the pure power law significantly "
          "(nested LR = {:.3g}, p = {:.2g} < {})",
          t.lr, t.p, a);
    } else {
      chosen = model_index(d, Model::powerlaw);
      d.reason = fmt::format(
          "pure power law: no significant cutoff (nested LR p = {}), largest value "
          "consistent with it (P = {})",
          g(t.p, 2), g(std::exp(d.tests.upper_log_p), 2));
    }
  } else if (trunc && trunc->usable()) {
    const VuongTest& v = d.tests.truncated_vs_cutoff;
    std::string why_pure = pure ? pure->message : "not fitted";
    if (cut && cut->usable() && v.ok && v.R < 0 && v.p < a) {
      chosen = model_index(d, Model::cutoff);
      d.reason = fmt::format(
          "the pure power law does not apply ({}); Vuong prefers the exponential "
          "cutoff over the hard one (R = {:.3g}, p = {:.2g})",
          why_pure, v.R, v.p);
    } else {
      chosen = model_index(d, Model::truncated);
      d.reason = fmt::format(
          "the pure power law does not apply ({}); a hard upper cutoff at xmax fits ({})", why_pure,
          v.ok ? fmt::format("Vuong vs exponential cutoff R = {:.3g}, p = {:.2g}", v.R, v.p)
               : std::string("the cutoff model chose another xmin, so no Vuong test"));
    }
  } else if (cut && cut->usable()) {
    chosen = model_index(d, Model::cutoff);
    d.reason = "the only usable model";
  }
  return chosen;
}

void test_alternatives(const Sample& s, DatasetFit& d) {
  const ModelFit* c = d.chosen_fit();
  if (!c) return;
  LognormalFit ln = fit_lognormal(s, c->xmin, c->xmax);
  ExponentialFit ex = fit_exponential(s, c->xmin, c->xmax);
  auto lp = [c](double x) { return c->log_density(x); };
  if (ln.ok)
    d.tests.vs_lognormal = vuong_test(
        s, c->xmin, c->xmax, lp, [&](double x) { return ln.log_density(x); }, "lognormal");
  if (ex.ok)
    d.tests.vs_exponential = vuong_test(
        s, c->xmin, c->xmax, lp, [&](double x) { return ex.log_density(x); }, "exponential");
  // Clauset et al. (2009) Sec. 5: the stretched exponential as a further alternative
  StretchedExpFit se = fit_stretched_exp(s, c->xmin, c->xmax);
  if (se.ok)
    d.tests.vs_stretched_exp = vuong_test(
        s, c->xmin, c->xmax, lp, [&](double x) { return se.log_density(x); },
        "stretched exponential");
  // Do the alternatives differ from a power law on this range? Against the chosen model's
  // power-law limit: the pure law at the same xmin, or the chosen bounded law itself.
  ModelFit pl = c->model == Model::cutoff ? fit_model(s, Model::powerlaw, c->xmin, INFINITY) : *c;
  auto curved = [&](const std::function<double(double)>& alt) {
    NestedTest t;
    if (!pl.usable()) return t;
    double l = 0;
    for (std::size_t i = lower_index(s, c->xmin); i < upper_index(s, c->xmax); ++i)
      if (s.count[i] > 0) l += s.count[i] * alt(s.value[i]);
    if (!std::isfinite(l)) return t;
    t.lr = std::max(0.0, 2 * (l - pl.log_likelihood));
    t.p = t.lr > 0 ? 0.5 * gsl_cdf_chisq_Q(t.lr, 1) : 1.0;  // Self & Liang (1987) boundary mixture
    t.ok = true;
    return t;
  };
  if (ln.ok) d.tests.lognormal_vs_powerlaw = curved([&](double x) { return ln.log_density(x); });
  if (se.ok)
    d.tests.stretched_exp_vs_powerlaw = curved([&](double x) { return se.log_density(x); });
}

void write_verdict(const std::vector<Model>& wanted, const ModelFit* pure, double a,
                   DatasetFit& d) {
  const ModelFit* c = d.chosen_fit();
  std::vector<std::string> against;
  if (!c) {
    if (wanted.size() == 1)
      against.push_back(fmt::format("{} {}: {}", to_string(wanted[0]),
                                    to_string(d.models[0].status), d.models[0].message));
    else
      against.push_back("no model could be fitted");
  } else {
    if (d.tests.vs_lognormal.ok && d.tests.vs_lognormal.R < 0 && d.tests.vs_lognormal.p < a)
      against.push_back(fmt::format("a lognormal fits better (Vuong R = {:.3g}, p = {:.2g})",
                                    d.tests.vs_lognormal.R, d.tests.vs_lognormal.p));
    if (d.tests.vs_stretched_exp.ok && d.tests.vs_stretched_exp.R < 0 &&
        d.tests.vs_stretched_exp.p < a)
      against.push_back(
          fmt::format("a stretched exponential fits better (Vuong R = {:.3g}, p = {:.2g})",
                      d.tests.vs_stretched_exp.R, d.tests.vs_stretched_exp.p));
    if (d.tests.vs_exponential.ok && d.tests.vs_exponential.R < 0 && d.tests.vs_exponential.p < a)
      against.push_back(fmt::format("an exponential fits better (Vuong R = {:.3g}, p = {:.2g})",
                                    d.tests.vs_exponential.R, d.tests.vs_exponential.p));
    if (std::isfinite(c->p_value) && c->p_value <= 0.1)
      against.push_back(fmt::format("goodness of fit p = {:.3g} <= 0.1", c->p_value));
  }
  d.power_law_rejected = !against.empty();
  // A curved alternative that fits as well as the chosen model (Vuong undecided: Clauset et
  // al. 2009, Sec. 5.1) and is significantly curved (not itself a power law on the range)
  // leaves the exponent unestablished.
  std::vector<std::string> ties;
  if (c && !d.power_law_rejected) {
    auto tie = [&](const VuongTest& v, const NestedTest& curv, const char* name) {
      if (v.ok && curv.ok && !(v.R > 0 && v.p < a) && curv.p < a)
        ties.push_back(fmt::format(
            "a {} (Vuong R = {:.3g}, p = {:.2g}; it improves on a power law over the same range "
            "with p = {:.2g})",
            name, v.R, v.p, curv.p));
    };
    tie(d.tests.vs_lognormal, d.tests.lognormal_vs_powerlaw, "lognormal");
    tie(d.tests.vs_stretched_exp, d.tests.stretched_exp_vs_powerlaw, "stretched exponential");
  }
  d.exponent_established = c && !d.power_law_rejected && ties.empty();
  if (!ties.empty()) {
    d.caveat = "the data cannot be told from " + ties[0];
    for (std::size_t i = 1; i < ties.size(); ++i) d.caveat += " or from " + ties[i];
  }
  if (d.power_law_rejected) {
    d.verdict = "power law rejected: " + against[0];
    for (std::size_t i = 1; i < against.size(); ++i) d.verdict += "; " + against[i];
  } else {
    d.verdict = fmt::format("{}{}{} with tau = {:.4g} ± {:.2g}",
                            ties.empty() ? ""
                                         : "no power-law exponent established: " + d.caveat +
                                               "; taken as a power law, ",
                            d.discrete ? "discrete " : "", to_string(c->model), c->tau, c->tau_err);
    if (c->n_boot >= 2) d.verdict += " (bootstrap error)";
    if (pure && !pure->usable() && c->model != Model::powerlaw)
      d.verdict += "; a pure power law does not apply";
    else if (pure && c->model == Model::cutoff)
      d.verdict += fmt::format("; the pure power law is rejected by the nested test (p = {:.2g})",
                               d.tests.pure_vs_cutoff.p);
  }
}

}  // namespace fragkit::fit::detail
