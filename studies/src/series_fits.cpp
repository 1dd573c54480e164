// F(m) exponent fits of a sweep through the fit module's pipeline, in particles (discrete)
// or in m/M0 (continuous), with the xmin-stability diagnostic.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "fragkit/error.hpp"
#include "fragkit/fit/pipeline.hpp"
#include "fragkit/fit/xmin_stability.hpp"
#include "fragkit/studies/largest_fragments.hpp"
#include "fragkit/studies/series_analysis.hpp"

namespace fragkit::sim {

const char* to_string(MassUnit u) {
  return u == MassUnit::particles ? "particles" : u == MassUnit::mass ? "mass" : "auto";
}

MassUnit parse_mass_unit(const std::string& s) {
  if (s == "auto") return MassUnit::auto_;
  if (s == "particles") return MassUnit::particles;
  if (s == "mass") return MassUnit::mass;
  throw Error::parameter(
      "AnalysisParams", "mass_unit", "'" + s + "'",
      "'particles' (k = n_particles, discrete), 'mass' (m/M0, continuous) or 'auto' "
      "(particles when the table has n_particles)");
}

ParticleMassSpread particle_mass_spread(const SweepFile& f) {
  ParticleMassSpread out;
  const auto& t = f.fragments;
  out.classes = {{1, 1, 0, 0, 0}, {2, 9, 0, 0, 0}, {10, -1, 0, 0, 0}};
  if (t.n_particles.size() != t.size() || f.particles.size() != f.impacts()) {
    out.text = "fragment masses per particle: not measured (no n_particles or particle counts)";
    return out;
  }
  out.available = true;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto id = static_cast<std::size_t>(t.sample[i]);
    const auto k = t.n_particles[i];
    if (k < 1 || f.particles[id] < 1) continue;
    const double mean_particle = f.m0[id] / static_cast<double>(f.particles[id]);  // [kg]
    const double d = t.mass[i] / (static_cast<double>(k) * mean_particle) - 1;
    auto& c = out.classes[k == 1 ? 0 : k < 10 ? 1 : 2];
    ++c.fragments;
    c.rms += d * d;
    c.max_abs = std::max(c.max_abs, std::abs(d));
  }
  out.text = "mass / (k x mean particle mass) - 1:";
  for (auto& c : out.classes) {
    if (c.fragments > 0) c.rms = std::sqrt(c.rms / static_cast<double>(c.fragments));
    const std::string range = c.k_high < 0          ? fmt::format("k >= {}", c.k_low)
                              : c.k_low == c.k_high ? fmt::format("k = {}", c.k_low)
                                                    : fmt::format("k = {}..{}", c.k_low, c.k_high);
    out.text += fmt::format(" {}: rms {:.3g}, max {:.3g} ({} fragments);", range, c.rms, c.max_abs,
                            c.fragments);
  }
  out.text.pop_back();
  return out;
}

namespace {

std::string num(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.10g}", v);
}

// One dataset: its values in the fit variable and the mean particle mass in that variable.
struct Dataset {
  std::vector<double> values;
  // sum over its impacts with a particle count of 1/N (mean particle mass / M0)
  double inv_particles_sum = 0;
  double counted = 0;  // those impacts
  std::vector<char> impact_seen;
  double mean_particle() const { return counted > 0 ? inv_particles_sum / counted : 0; }
};

// The xmin stability of one dataset's fits (fit::xmin_stability) into out (CSV rows, report
// lines, a plot) and r (the chosen model's verdict). particles: the fit variable is the
// particle count; else mp is one particle's mass in m/M0 (0: counts unknown).
fit::StabilityTable stability_of(const std::vector<double>& values, const std::string& name,
                                 const fit::DatasetFit& d, double floor, double detection,
                                 bool particles, double mp, MassFitRow& r, MassFits& out) {
  fit::StabilityTable st;
  fit::StabilityOptions so;
  so.models.clear();
  for (const auto& m : d.models) {
    so.models.push_back(m.model);
    so.xmin_refs.push_back(m.usable() ? m.xmin : floor);
  }
  if (!particles &&
      mp > 0) {  // rungs at (k - 1/2) mean particle masses, the first at one particle's mass
    so.unit = mp;
    double largest_value = *std::max_element(values.begin(), values.end());
    for (double k : fit::xmin_ladder(1, largest_value / mp)) {
      const double x = k == 1 ? detection : (k - 0.5) * mp;
      if (x > 0 && (so.xmins.empty() || x > so.xmins.back())) so.xmins.push_back(x);
    }
  }
  fit::Sample s = fit::make_sample(values, name.c_str());
  st = fit::xmin_stability(s, name, floor, so);
  out.stability_csv += fit::stability_csv_rows(st);
  out.stability_verdicts_csv += fit::stability_verdict_csv_rows(st);
  if (const auto* c = d.chosen_fit())
    if (const auto* sv = st.verdict(c->model)) {
      r.stability = fit::to_string(sv->verdict);
      r.stability_text = sv->text;
    }
  out.report += "  xmin stability (tau at fixed xmin, from each model's chosen xmin up):\n";
  for (const auto& sv : st.verdicts) out.report += "    " + sv.text + "\n";
  const std::string label = particles ? "k_{min} [particles]" : "m_{min} / (mean particle mass)";
  out.stability_plots.push_back({"xmin_stability_" + name, [st, label](const std::string& output) {
                                   return fit::stability_gnuplot_script(st, output, label);
                                 }});
  return st;
}

// The summary CSV rows of one dataset: one per model, then the binned least-squares slope.
std::string summary_rows(const fit::DatasetFit& d, const fit::StabilityTable& st,
                         const std::string& name, double v, const std::string& unit, double floor) {
  std::string rows;
  for (std::size_t i = 0; i < d.models.size(); ++i) {
    const auto& m = d.models[i];
    const fit::StabilityVerdict* sv = st.verdict(m.model);
    const bool ok = m.usable();
    rows += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},\"{}\"\n", name, num(v), unit, num(floor),
        fit::to_string(m.model), static_cast<int>(i) == d.chosen ? 1 : 0, ok ? num(m.tau) : "",
        ok ? num(m.tau_err) : "", ok ? num(m.xmin) : "", ok ? num(m.xmax) : "",
        ok ? num(m.n_tail) : "", num(d.n), fit::to_string(m.status),
        sv ? fit::to_string(sv->verdict) : "", sv ? num(sv->max_abs_z) : "", sv ? sv->text : "");
  }
  const auto& b = d.binned_fit;
  rows += fmt::format(
      "{},{},{},{},binned_lsq,0,{},{},{},{},,{},{},,,\"{}\"\n", name, num(v), unit, num(floor),
      b.ok ? num(b.tau) : "", b.ok ? num(b.tau_err) : "", num(b.x_low), num(b.x_high), num(d.n),
      b.ok ? "ok" : "unusable",
      b.ok ? fmt::format("{} log bins with >= 5 fragments over the chosen model's range", b.bins)
           : b.message);
  return rows;
}

}  // namespace

MassFits fit_mass_distributions(const SweepFile& f, const CriticalVelocity& vc,
                                const AnalysisParams& p) {
  p.validate();
  fit::disable_gsl_abort();
  MassFits out;
  out.available = true;
  out.spread = particle_mass_spread(f);
  const auto rel = f.fragments_relative_to_impact();
  const bool has_k = rel.n_particles.size() == rel.size();
  if (p.mass_unit == MassUnit::particles && !has_k)
    throw Error::data(
        "fragsim analyze",
        "the sweep's fragment table has no n_particles column; fit in m/M0 with --mass-unit mass");
  const bool particles =
      p.mass_unit == MassUnit::particles || (p.mass_unit == MassUnit::auto_ && has_k);
  const std::string unit = particles ? "particles" : "m/M0";
  // index of each impact's largest fragment, to leave it out on request
  std::vector<std::int64_t> largest(f.impacts(), -1);
  for (std::size_t i = 0; i < rel.size(); ++i) {
    auto& k = largest[static_cast<std::size_t>(rel.sample[i])];
    if (k < 0 || rel.mass_rel[i] > rel.mass_rel[static_cast<std::size_t>(k)])
      k = static_cast<std::int64_t>(i);
  }
  std::map<double, Dataset> by_v;
  Dataset pooled;
  auto put = [&](Dataset& d, std::size_t i, std::size_t id) {
    d.values.push_back(particles ? static_cast<double>(rel.n_particles[i]) : rel.mass_rel[i]);
    if (d.impact_seen.empty()) d.impact_seen.assign(f.impacts(), 0);
    if (!d.impact_seen[id]) {
      d.impact_seen[id] = 1;
      if (id < f.particles.size() && f.particles[id] > 0) {
        d.inv_particles_sum += 1.0 / static_cast<double>(f.particles[id]);
        d.counted += 1;
      }
    }
  };
  for (std::size_t i = 0; i < rel.size(); ++i) {
    const auto id = static_cast<std::size_t>(rel.sample[i]);
    const double v = f.velocity[id];
    if (v < vc.v_c) continue;  // paper Fig. 3b: F(m) at and above the critical velocity
    if (p.fit_exclude_largest && largest[id] == static_cast<std::int64_t>(i)) continue;
    put(by_v[v], i, id);
    put(pooled, i, id);
  }
  const double detection = particles ? 0.0 : rel.detection_limit_rel();
  out.csv = fit::csv_header();
  out.summary_csv =
      "dataset,velocity,unit,floor,model,chosen,tau,tau_err,xmin,xmax,n_tail,n,status,stability,"
      "max_abs_z,"
      "stability_text\n";
  out.stability_csv = fit::stability_csv_header();
  out.stability_verdicts_csv = fit::stability_verdict_csv_header();
  const bool counts =
      f.particles.size() == f.impacts() &&
      std::all_of(f.particles.begin(), f.particles.end(), [](std::int64_t n) { return n > 0; });
  out.report = fmt::format(
      "# F(m) fits in {}{}; smallest xmin of the KS scan: {} particle(s){}\n# {}\n\n", unit,
      particles ? " (k = n_particles, discrete estimators)" : " (continuous estimators)",
      p.kmin_floor,
      particles ? ""
      : counts  ? " (in m/M0: (K - 1/2) mean particle masses, at least one particle's mass)"
                : " (in m/M0: particle counts unknown, so one particle's mass)",
      out.spread.text);
  auto add = [&](const Dataset& ds, const std::string& name, double v) {
    const double mp = particles ? 1.0 : ds.mean_particle();  // one particle in the fit variable
    fit::FitOptions o;
    o.bootstrap = static_cast<std::size_t>(p.fit_bootstrap);
    o.seed = p.seed;
    o.detection_limit = detection;
    o.bins_per_decade = p.mass_bins_per_decade;
    // mass unit: (K - 1/2) mean particle masses (mp = 0 without particle counts: the detection
    // limit only)
    o.scan.xmin_floor =
        particles ? p.kmin_floor : (p.kmin_floor > 1 ? (p.kmin_floor - 0.5) * mp : 0.0);
    o.validate();
    const double floor = std::max(o.scan.xmin_floor, detection);
    const auto d = fit::fit_dataset(ds.values, name, o);
    out.csv += fit::csv_rows(d);
    out.report += fit::format_report(d);
    MassFitRow r;
    r.dataset = name;
    r.velocity = v;
    r.verdict = d.verdict;
    r.unit = unit;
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
    const fit::StabilityTable st =
        p.stability && !d.models.empty() && d.n >= 10
            ? stability_of(ds.values, name, d, floor, detection, particles, mp, r, out)
            : fit::StabilityTable{};
    out.report += "\n";
    out.summary_csv += summary_rows(d, st, name, v, unit, floor);
    out.rows.push_back(r);
  };
  for (const auto& [v, ds] : by_v) add(ds, fmt::format("v{:03}", v), v);
  if (!pooled.values.empty()) add(pooled, "at_and_above_vc", 0.0);
  std::vector<TauPoint> points;
  for (const MassFitRow& r : out.rows)
    if (r.velocity > 0) points.push_back({r.velocity, r.tau, r.tau_err});
  out.trend = fit_tau_trend(points, vc.v_c);
  out.report += out.trend.text + "\n";
  return out;
}

}  // namespace fragkit::sim
