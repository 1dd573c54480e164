// F(m) exponent fits of a sweep through the fit module's pipeline (compiled with
// FRAGKIT_SIM_WITH_FIT when the fit module is built; otherwise fits are unavailable).
#include <fmt/format.h>

#include <cmath>
#include <map>

#include "fragkit/sim/largest_fragments.hpp"
#include "fragkit/sim/series_analysis.hpp"

#ifdef FRAGKIT_SIM_WITH_FIT
#include "fragkit/fit/pipeline.hpp"
#endif

namespace fragkit::sim {

#ifdef FRAGKIT_SIM_WITH_FIT

MassFits fit_mass_distributions(const SweepFile& f, const CriticalVelocity& vc, const AnalysisParams& p) {
  p.validate();
  fit::disable_gsl_abort();
  MassFits out;
  out.available = true;
  const auto rel = f.fragments_relative_to_impact();
  // index of each impact's largest fragment, to leave it out on request
  std::vector<std::int64_t> largest(f.impacts(), -1);
  for (std::size_t i = 0; i < rel.size(); ++i) {
    auto& k = largest[static_cast<std::size_t>(rel.sample[i])];
    if (k < 0 || rel.mass_rel[i] > rel.mass_rel[static_cast<std::size_t>(k)]) k = static_cast<std::int64_t>(i);
  }
  std::map<double, std::vector<double>> by_v;
  std::vector<double> pooled;
  for (std::size_t i = 0; i < rel.size(); ++i) {
    const double v = f.velocity[static_cast<std::size_t>(rel.sample[i])];
    if (v < vc.v_c) continue;  // paper Fig. 3b: F(m) at and above the critical velocity
    if (p.fit_exclude_largest && largest[static_cast<std::size_t>(rel.sample[i])] == static_cast<std::int64_t>(i))
      continue;
    by_v[v].push_back(rel.mass_rel[i]);
    pooled.push_back(rel.mass_rel[i]);
  }
  fit::FitOptions o;
  o.bootstrap = static_cast<std::size_t>(p.fit_bootstrap);
  o.seed = p.seed;
  o.detection_limit = rel.detection_limit_rel();
  o.bins_per_decade = p.mass_bins_per_decade;
  o.validate();
  out.csv = fit::csv_header();
  auto add = [&](const std::vector<double>& values, const std::string& name, double v) {
    const auto d = fit::fit_dataset(values, name, o);
    out.csv += fit::csv_rows(d);
    out.report += fit::format_report(d) + "\n";
    MassFitRow r;
    r.dataset = name;
    r.velocity = v;
    r.verdict = d.verdict;
    if (const auto* c = d.chosen_fit()) {
      r.model = fit::to_string(c->model);
      r.tau = c->tau;
      r.tau_err = c->tau_err;
      r.xmin = c->xmin;
      r.n_tail = c->n_tail;
    } else {
      r.model = "none";
      r.tau = r.tau_err = r.xmin = std::nan("");
    }
    out.rows.push_back(r);
  };
  for (const auto& [v, values] : by_v) add(values, fmt::format("v{:03}", v), v);
  if (!pooled.empty()) add(pooled, "at_and_above_vc", 0.0);
  return out;
}

#else

MassFits fit_mass_distributions(const SweepFile&, const CriticalVelocity&, const AnalysisParams& p) {
  p.validate();
  return {};
}

#endif

}  // namespace fragkit::sim
