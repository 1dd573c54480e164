// Errors of the work-precision study against its references and noise floor, and its
// output files: CSV tables, the readable report and the gnuplot work-precision plot.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/gnuplot.hpp"
#include "fragkit/studies/precision.hpp"

namespace fragkit::sim {

namespace {

// Sample standard deviation of the finite values (NaN with fewer than two).
double spread(const std::vector<double>& v) {
  std::vector<double> x;
  for (double a : v)
    if (std::isfinite(a)) x.push_back(a);
  if (x.size() < 2) return std::nan("");
  double m = 0;
  for (double a : x) m += a;
  m /= static_cast<double>(x.size());
  double s = 0;
  for (double a : x) s += (a - m) * (a - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

bool ok(const PrecisionRun& r) { return r.error.empty(); }

QuantityError difference(double value, double reference, double floor, double chaos) {
  QuantityError q;
  q.chaos = chaos;
  q.floor = floor;
  q.defined = std::isfinite(value) && std::isfinite(reference);
  q.error = q.defined ? std::abs(value - reference) : std::nan("");
  // Two independent runs differ by sqrt(2) sigma on average: "above" means beyond ~1.4 of those.
  q.above_floor = q.defined && std::isfinite(floor) && q.error > 2 * floor;
  return q;
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); }
// for gnuplot's log axes: a missing point is NaN
std::string pos(double v) {
  return std::isfinite(v) && v > 0 ? fmt::format("{:.6g}", v) : std::string("NaN");
}

// The names (;-separated) of the quantities of e for which keep(q) holds.
template <class Keep>
std::string quantity_list(const RunErrors& e, Keep keep) {
  std::string s;
  auto add = [&](const QuantityError& q, const char* name) {
    if (!keep(q)) return;
    if (!s.empty()) s += ';';
    s += name;
  };
  add(e.fragments_rel, "fragments");
  add(e.m_max, "m_max");
  add(e.m_2nd, "m_2nd");
  add(e.tau, "tau");
  return s;
}

// Quantities whose difference exceeds the noise floor.
std::string above_list(const RunErrors& e) {
  return quantity_list(e, [](const QuantityError& q) { return q.above_floor; });
}

void write_text(const std::filesystem::path& path, const std::string& text,
                std::vector<std::filesystem::path>& files) {
  write_file_atomically(path, text, "fragsim precision");
  files.push_back(path);
}

// Quantities whose difference exceeds the chaos probe's.
std::string above_chaos_list(const RunErrors& e) {
  return quantity_list(e, [](const QuantityError& q) {
    return q.defined && std::isfinite(q.chaos) && q.error > q.chaos;
  });
}

const char* kRunHeader =
    "integrator,safety,seed,particles,time_step_s,steps,simulated_time_s,stop_reason,wall_time_s,"
    "pack_time_s,"
    "particle_steps_per_second,fragments,m_max_rel,m_2nd_rel,tau,tau_err,tau_model,tau_n_tail,"
    "energy_error,"
    "err_fragments_rel,err_m_max_rel,err_m_2nd_rel,err_tau,err_energy,above_noise_floor,reused,"
    "threads,velocity_m_s";

std::string run_row(const PrecisionRun& r, const RunErrors* e) {
  const double pss = r.wall_time_s > 0 ? static_cast<double>(r.particles) *
                                             static_cast<double>(r.steps) / r.wall_time_s
                                       : std::nan("");
  std::string s = fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                              r.integrator, num(r.safety), r.seed, r.particles, num(r.time_step_s),
                              r.steps, num(r.simulated_time_s), r.stop_reason, num(r.wall_time_s),
                              num(r.pack_time_s), num(pss), r.fragments, num(r.m_max_rel),
                              num(r.m_2nd_rel), num(r.tau.tau), num(r.tau.tau_err), r.tau.model,
                              num(r.tau.n_tail), ok(r) ? num(r.energy_error) : std::string());
  if (e && ok(r))
    s += fmt::format(",{},{},{},{},{},{}", num(e->fragments_rel.error), num(e->m_max.error),
                     num(e->m_2nd.error), num(e->tau.error), num(e->energy.error), above_list(*e));
  else
    s += ",,,,,,";
  return s + fmt::format(",{},{},{:.17g}\n", r.reused ? 1 : 0, r.threads, r.velocity);
}

std::string tau_text(const TauFit& t) {
  return t.usable()
             ? fmt::format("{:.3f} ± {:.3f} ({}, n = {:.0f})", t.tau, t.tau_err, t.model, t.n_tail)
             : "unusable";
}

const PrecisionRun* largest_n(const PrecisionStudy& s) {
  const PrecisionRun* ref = nullptr;
  for (const auto& r : s.n_runs)
    if (ok(r) && (!ref || r.particles > ref->particles)) ref = &r;
  return ref;
}

// Cost of a run from its integrator's cost model (fit_cost_model) [s].
double estimated_cost(const PrecisionStudy& s, const PrecisionRun& r) {
  return fit_cost_model(s.dt_runs, r.integrator).cost(r);
}

// The cheapest (estimated_cost) dt-axis setting whose differences from the reference are
// all within the noise floor and whose energy error is below kEnergyTolerance.
constexpr double kEnergyTolerance = 1e-3;
const PrecisionRun* recommended(const PrecisionStudy& s) {
  if (s.dt_runs.empty()) return nullptr;
  const PrecisionRun& ref = dt_reference(s);
  const PrecisionRun* best = nullptr;
  for (const auto& r : s.dt_runs) {
    if (!ok(r)) continue;
    const RunErrors e = run_errors(r, ref, s.noise_runs, s.chaos_runs);
    if (!above_list(e).empty() || !(std::abs(r.energy_error) < kEnergyTolerance)) continue;
    if (!best || estimated_cost(s, r) < estimated_cost(s, *best)) best = &r;
  }
  return best;
}

// The time-step axis: the table of runs against the reference.
std::string report_dt_runs(const PrecisionStudy& s, const PrecisionRun& ref) {
  std::string m;
  m += "## Time step and integrator\n\n";
  m += fmt::format(
      "Reference: {} at safety {} (dt = {:.4g} s). Error = |value − reference|; the fragment "
      "count "
      "relative to the reference's; the energy error is the run's own (E_end + dissipated + "
      "broken-beam "
      "energy − E_in) / E_in. Gear's automatic dt is safety × half Verlet's bound. The stop rule "
      "counts "
      "steps (quiet_steps), so its simulated duration scales with dt.\n\n",
      ref.integrator, ref.safety, ref.time_step_s);
  m += "| integrator | safety | dt [s] | steps | end [s] (stop) | wall [s] | fragments | "
       "M_max/M0 | M_2nd/M0 | tau | "
       "energy error | above noise floor | above chaos "
       "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : s.dt_runs) {
    if (!ok(r)) {
      m += fmt::format("| {} | {} | | | | | | | | | blow-up | {} | |\n", r.integrator, r.safety,
                       r.error);
      continue;
    }
    const RunErrors e = run_errors(r, ref, s.noise_runs, s.chaos_runs);
    const std::string above = &r == &ref              ? "(reference)"
                              : above_list(e).empty() ? "none"
                                                      : above_list(e);
    const std::string chaos = &r == &ref || s.chaos_runs.empty() ? ""
                              : above_chaos_list(e).empty()      ? "none"
                                                                 : above_chaos_list(e);
    m += fmt::format(
        "| {} | {} | {:.3g} | {} | {:.3g} ({}) | {:.1f} | {} | {:.4f} | {:.4f} | {} | {:+.2e} | "
        "{} | {} |\n",
        r.integrator, r.safety, r.time_step_s, r.steps, r.simulated_time_s, r.stop_reason,
        r.wall_time_s, r.fragments, r.m_max_rel, r.m_2nd_rel, tau_text(r.tau), r.energy_error,
        above, chaos);
  }
  return m;
}

// The time-step axis: the noise floor's seeds and the chaos probe.
std::string report_noise_and_chaos(const PrecisionStudy& s, const PrecisionRun& ref) {
  std::string m;
  m += fmt::format(
      "\nNoise floor: {} packing seeds at the reference dt (different samples, so this is the "
      "realization-to-realization spread, an upper bound on the trajectory chaos alone). A "
      "difference is "
      "*above the floor* when it exceeds 2 × the seeds' standard deviation.\n\n",
      s.noise_runs.size());
  m += "| seed | wall [s] | fragments | M_max/M0 | M_2nd/M0 | tau | energy error "
       "|\n|---|---|---|---|---|---|---|\n";
  std::vector<double> n, mx, m2, t, en;
  for (const auto& r : s.noise_runs) {
    if (!ok(r)) continue;
    m += fmt::format("| {} | {:.1f} | {} | {:.4f} | {:.4f} | {} | {:+.2e} |\n", r.seed,
                     r.wall_time_s, r.fragments, r.m_max_rel, r.m_2nd_rel, tau_text(r.tau),
                     r.energy_error);
    n.push_back(static_cast<double>(r.fragments));
    mx.push_back(r.m_max_rel);
    m2.push_back(r.m_2nd_rel);
    t.push_back(r.tau.usable() ? r.tau.tau : std::nan(""));
    en.push_back(r.energy_error);
  }
  auto sd = [](double v, const char* f) {
    return std::isfinite(v) ? fmt::format(fmt::runtime(f), v) : std::string("n/a");
  };
  m += fmt::format("| std. dev. | | {} | {} | {} | {} | {} |\n\n", sd(spread(n), "{:.3g}"),
                   sd(spread(mx), "{:.3g}"), sd(spread(m2), "{:.3g}"), sd(spread(t), "{:.3g}"),
                   sd(spread(en), "{:.2g}"));
  for (const auto& c : s.chaos_runs) {
    if (!ok(c)) {
      m += fmt::format("Chaos probe (the reference at v0 = {:.12g} m/s) failed: {}\n\n", c.velocity,
                       c.error);
      continue;
    }
    const RunErrors ce = run_errors(c, ref, s.noise_runs, s.chaos_runs);
    m += fmt::format(
        "Chaos probe: the reference rerun with the impact velocity changed by a relative {:.2g} "
        "(v0 = "
        "{:.12g} m/s; same packing, same dt) gives {} fragments, M_max/M0 {:.4f}, M_2nd/M0 "
        "{:.4f}, tau "
        "{}, energy error {:+.2e}: |Δ| = {:.3g} (fragments, rel.), {:.3g} (M_max), {:.3g} "
        "(M_2nd), {} "
        "(tau). Differences between dt settings up to this size are chaos, not discretisation "
        "error "
        "(column *above chaos*).\n\n",
        c.velocity / ref.velocity - 1, c.velocity, c.fragments, c.m_max_rel, c.m_2nd_rel,
        tau_text(c.tau), c.energy_error, ce.fragments_rel.error, ce.m_max.error, ce.m_2nd.error,
        ce.tau.defined ? fmt::format("{:.3g}", ce.tau.error) : std::string("n/a"));
  }
  return m;
}

// The time-step axis: energy errors at the scene's safety, the recommendation, costs.
std::string report_dt_conclusions(const PrecisionStudy& s, const PrecisionRun& ref) {
  std::string m;
  m += "Energy error of each integrator at the scene's safety " + fmt::format("{}", s.base_safety) +
       ": ";
  std::string drift;
  for (const auto& r : s.dt_runs)
    if (ok(r) && r.safety == s.base_safety)
      drift += fmt::format("{}{} {:+.2e} (dt {:.3g} s, {:.1f} s)", drift.empty() ? "" : "; ",
                           r.integrator, r.energy_error, r.time_step_s, r.wall_time_s);
  m += (drift.empty() ? "not in the safety list" : drift) + ".\n\n";
  if (const PrecisionRun* b = recommended(s))
    m += fmt::format(
        "**Recommended: {} at safety {}** (dt = {:.3g} s, {:.1f} s wall time measured, {:.2g}× "
        "the "
        "reference's estimated cost): the cheapest setting whose fragment count, M_max, M_2nd "
        "and tau "
        "differ from the reference by no more than the noise floor and whose energy error "
        "({:+.1e}) is "
        "below {:g}. Cost = the integrator's cost model below, fitted to this study's wall "
        "times (single wall times scatter with the machine's load; the model also counts work "
        "per simulated time, which fewer, larger steps do not save).\n\n",
        b->integrator, b->safety, b->time_step_s, b->wall_time_s,
        estimated_cost(s, *b) / estimated_cost(s, ref), b->energy_error, kEnergyTolerance);
  else
    m += fmt::format(
        "No setting has every difference within the noise floor and an energy error below {:g}: "
        "keep "
        "the reference.\n\n",
        kEnergyTolerance);
  for (const char* name : {"velocity_verlet", "gear5"})
    if (const CostModel c = fit_cost_model(s.dt_runs, name); c.runs > 0)
      m += fmt::format(
          "Cost model, {} ({} runs): wall = {:.3g} s per particle-step + {:.3g} s per particle "
          "and simulated second (work per simulated time, e.g. neighbour-list rebuilds).\n",
          name, c.runs, c.per_particle_step_s, c.per_particle_second_s);
  m += "\n";
  return m;
}

std::string report_n_axis(const PrecisionStudy& s) {
  std::string m;
  m += "## Particle count N\n\n";
  const PrecisionRun* ref = largest_n(s);
  m += fmt::format(
      "Reference: the largest N ({}). Same scene otherwise; dt follows the particle size.\n\n",
      ref ? ref->particles : 0);
  m += "| N | dt [s] | steps | pack [s] | wall [s] | fragments | M_max/M0 | M_2nd/M0 | tau | "
       "energy error |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : s.n_runs) {
    if (!ok(r)) {
      m += fmt::format("| {} | | | | | | | | | blow-up |\n", r.particles);
      continue;
    }
    m += fmt::format(
        "| {} | {:.3g} | {} | {:.1f} | {:.1f} | {} | {:.4f} | {:.4f} | {} | {:+.2e} |\n",
        r.particles, r.time_step_s, r.steps, r.pack_time_s, r.wall_time_s, r.fragments, r.m_max_rel,
        r.m_2nd_rel, tau_text(r.tau), r.energy_error);
  }
  m += "\n";
  return m;
}

std::string report_realizations(const PrecisionStudy& s) {
  std::string m;
  m += "## Realizations\n\n";
  m += fmt::format(
      "K = {} impacts at {} m/s with packing seeds base + r (the impacts of `fragsim sweep -v {} "
      "-k {}`); "
      "F(m) of the first k pooled (m/M0 of each impact). The pure power law's MLE error is (tau "
      "− 1)/sqrt(n_tail) "
      "(Clauset, Shalizi, Newman 2009, Eq. 3.2), so with n_tail growing like k the error falls "
      "like "
      "1/sqrt(k): tau_err × sqrt(k) then stays about constant.\n\n",
      s.realizations.size(), s.velocity, s.velocity, s.realizations.size());
  m += "| k | cumulative wall [s] | fragments | pooled tau | tau_err × sqrt(k) | realization k "
       "alone |\n"
       "|---|---|---|---|---|---|\n";
  std::vector<double> singles;
  for (const auto& r : s.realizations) {
    m += fmt::format(
        "| {} | {:.1f} | {} | {} | {} | {} |\n", r.k, r.cumulative_wall_time_s, r.fragments,
        tau_text(r.pooled),
        r.pooled.usable()
            ? fmt::format("{:.3f}", r.pooled.tau_err * std::sqrt(static_cast<double>(r.k)))
            : "",
        tau_text(r.single));
    if (r.single.usable()) singles.push_back(r.single.tau);
  }
  const double sd = spread(singles);
  const auto& last = s.realizations.back();
  if (std::isfinite(sd) && last.pooled.usable())
    m += fmt::format(
        "\nSpread of the single-realization exponents: std. dev. {:.3f} over {} usable fits; "
        "divided by "
        "sqrt({}) = {:.3f}, to compare with the pooled Fisher error {:.3f} at k = {}.\n",
        sd, singles.size(), singles.size(), sd / std::sqrt(static_cast<double>(singles.size())),
        last.pooled.tau_err, last.k);
  return m;
}

std::string report(const PrecisionStudy& s) {
  std::string m = "# Work–precision study of one impact\n\n";
  m += fmt::format(
      "Impact velocity {} m/s; N and realizations axes at {} with safety {}. Whole study: {:.0f} s "
      "wall "
      "time. Wall times are of the step loop (packing separately), on a machine that may be "
      "shared: "
      "compare them as ratios.\n\n",
      s.velocity, s.base_integrator, s.base_safety, s.total_wall_time_s);
  if (!s.dt_runs.empty()) {
    const PrecisionRun& ref = dt_reference(s);
    m += report_dt_runs(s, ref) + report_noise_and_chaos(s, ref) + report_dt_conclusions(s, ref);
  }
  if (!s.n_runs.empty()) m += report_n_axis(s);
  if (!s.realizations.empty()) m += report_realizations(s);
  return m;
}

}  // namespace

double CostModel::cost(const PrecisionRun& r) const {
  const double n = static_cast<double>(r.particles);
  return per_particle_step_s * static_cast<double>(r.steps) * n +
         per_particle_second_s * r.simulated_time_s * n;
}

CostModel fit_cost_model(const std::vector<PrecisionRun>& dt_runs, const std::string& integrator) {
  // normal equations of wall = a u + b v, u = steps N, v = t_sim N (no intercept)
  double uu = 0, uv = 0, vv = 0, uw = 0, vw = 0;
  CostModel c;
  for (const auto& r : dt_runs) {
    if (!ok(r) || r.reused || r.integrator != integrator || r.steps <= 0 || r.particles <= 0 ||
        !(r.wall_time_s > 0.0))
      continue;
    const double n = static_cast<double>(r.particles);
    const double u = static_cast<double>(r.steps) * n, v = r.simulated_time_s * n;
    uu += u * u, uv += u * v, vv += v * v, uw += u * r.wall_time_s, vw += v * r.wall_time_s;
    ++c.runs;
  }
  if (c.runs == 0) return c;
  const double det = uu * vv - uv * uv;
  c.per_particle_step_s = uw / uu;  // b = 0: the runs cannot separate the two
  c.per_particle_second_s = 0.0;
  if (det > 1e-9 * uu * vv) {
    const double a = (uw * vv - vw * uv) / det, b = (vw * uu - uw * uv) / det;
    if (a >= 0.0 && b >= 0.0) {
      c.per_particle_step_s = a, c.per_particle_second_s = b;
    } else if (a < 0.0 && vv > 0.0) {
      c.per_particle_step_s = 0.0, c.per_particle_second_s = vw / vv;
    }
  }
  return c;
}

const PrecisionRun& dt_reference(const PrecisionStudy& s) {
  for (const auto& r : s.dt_runs)
    if (r.integrator == s.reference_integrator && r.safety == s.reference_safety) {
      if (!ok(r))
        throw Error::data("fragsim precision",
                          "the reference run (smallest dt) failed: " + r.error);
      return r;
    }
  throw Error::data("fragsim precision", "no dt-axis runs: no reference");
}

RunErrors run_errors(const PrecisionRun& run, const PrecisionRun& ref,
                     const std::vector<PrecisionRun>& noise,
                     const std::vector<PrecisionRun>& chaos) {
  std::vector<double> n, mx, m2, t;
  for (const auto& r : noise) {
    if (!ok(r)) continue;
    n.push_back(static_cast<double>(r.fragments));
    mx.push_back(r.m_max_rel);
    m2.push_back(r.m_2nd_rel);
    t.push_back(r.tau.usable() ? r.tau.tau : std::nan(""));
  }
  const double nref = static_cast<double>(ref.fragments);
  auto tau = [](const PrecisionRun& r) { return r.tau.usable() ? r.tau.tau : std::nan(""); };
  // largest |chaos rerun - reference| of a quantity
  auto chaos_of = [&](auto value) {
    double c = std::nan("");
    for (const auto& r : chaos)
      if (ok(r)) {
        const double d = std::abs(value(r) - value(ref));
        if (std::isfinite(d)) c = std::isfinite(c) ? std::max(c, d) : d;
      }
    return c;
  };
  RunErrors e;
  e.fragments_rel = difference(
      static_cast<double>(run.fragments) / nref, 1.0, spread(n) / nref,
      chaos_of([&](const PrecisionRun& r) { return static_cast<double>(r.fragments) / nref; }));
  e.m_max = difference(run.m_max_rel, ref.m_max_rel, spread(mx),
                       chaos_of([](const PrecisionRun& r) { return r.m_max_rel; }));
  e.m_2nd = difference(run.m_2nd_rel, ref.m_2nd_rel, spread(m2),
                       chaos_of([](const PrecisionRun& r) { return r.m_2nd_rel; }));
  e.tau = difference(tau(run), tau(ref), spread(t), chaos_of(tau));
  e.energy.defined = ok(run);
  e.energy.error = std::abs(run.energy_error);
  e.energy.floor = std::nan("");
  e.energy.chaos = chaos_of([](const PrecisionRun& r) { return std::abs(r.energy_error); });
  return e;
}

namespace {

// The four CSV tables (dt axis, noise and chaos runs, N axis, realizations).
void write_tables(const PrecisionStudy& s, const PrecisionRun* dref, const PrecisionRun* nref,
                  const std::filesystem::path& dir, std::vector<std::filesystem::path>& files) {
  std::string dt = std::string(kRunHeader) + "\n";
  for (const auto& r : s.dt_runs) {
    const RunErrors e = run_errors(r, *dref, s.noise_runs, s.chaos_runs);
    dt += run_row(r, &e);
  }
  std::string noise = "role," + std::string(kRunHeader) + "\n";
  for (const auto& r : s.noise_runs) {
    const RunErrors e = run_errors(r, *dref, s.noise_runs, s.chaos_runs);
    noise += "seed," + run_row(r, &e);
  }
  for (const auto& r : s.chaos_runs) {
    const RunErrors e = run_errors(r, *dref, s.noise_runs, s.chaos_runs);
    noise += "chaos," + run_row(r, &e);
  }
  std::string n = std::string(kRunHeader) + "\n";
  for (const auto& r : s.n_runs) {
    if (!nref) {
      n += run_row(r, nullptr);
      continue;
    }
    const RunErrors e = run_errors(r, *nref, {});
    n += run_row(r, &e);
  }
  std::string k =
      "k,cumulative_wall_time_s,fragments,pooled_tau_model,pooled_tau,pooled_tau_err,pooled_n_tail,"
      "pooled_tau_err_x_sqrt_k,single_tau_model,single_tau,single_tau_err,single_n_tail\n";
  for (const auto& r : s.realizations)
    k += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", r.k, num(r.cumulative_wall_time_s),
                     r.fragments, r.pooled.model, num(r.pooled.tau), num(r.pooled.tau_err),
                     num(r.pooled.n_tail),
                     num(r.pooled.tau_err * std::sqrt(static_cast<double>(r.k))), r.single.model,
                     num(r.single.tau), num(r.single.tau_err), num(r.single.n_tail));
  write_text(dir / "precision_dt.csv", dt, files);
  write_text(dir / "precision_noise.csv", noise, files);
  write_text(dir / "precision_n.csv", n, files);
  write_text(dir / "precision_realizations.csv", k, files);
}

// The plot: one panel per axis that ran; a log-scale curve without a positive point is a
// gnuplot error, so such curves are left out.
struct Curve {
  std::string block, title;
  std::vector<std::pair<double, double>> xy;
};
struct Panel {
  std::string title, xlabel, ylabel;
  std::vector<Curve> curves;
  std::vector<std::pair<std::string, double>> floors;  // horizontal lines
  std::string guide;                                   // extra function to plot
};

// The plot's panels: energy error and differences over wall time for the dt axis, the N
// axis, and the pooled tau's error over the realizations.
std::vector<Panel> plot_panels(const PrecisionStudy& s, const PrecisionRun* dref,
                               const PrecisionRun* nref) {
  std::vector<Panel> panels;
  auto add_curve = [](Panel& p, const std::string& title,
                      std::vector<std::pair<double, double>> xy) {
    const bool any = std::any_of(xy.begin(), xy.end(),
                                 [](auto& q) { return std::isfinite(q.second) && q.second > 0; });
    if (any) p.curves.push_back({"", title, std::move(xy)});
  };
  if (dref) {
    Panel energy{"time step: energy error", "wall time [s]", "|energy error|", {}, {}, {}};
    Panel diff{"time step: difference from the reference",
               "wall time [s]",
               "|value - reference|",
               {},
               {},
               {}};
    std::vector<std::string> integ;
    for (const auto& r : s.dt_runs)
      if (std::find(integ.begin(), integ.end(), r.integrator) == integ.end())
        integ.push_back(r.integrator);
    for (const auto& name : integ) {
      std::vector<std::pair<double, double>> en, fr, mx, ta;
      for (const auto& r : s.dt_runs) {
        if (r.integrator != name || !ok(r)) continue;
        const RunErrors e = run_errors(r, *dref, s.noise_runs, s.chaos_runs);
        en.push_back({r.wall_time_s, e.energy.error});
        fr.push_back({r.wall_time_s, e.fragments_rel.error});
        mx.push_back({r.wall_time_s, e.m_max.error});
        ta.push_back({r.wall_time_s, e.tau.error});
      }
      const std::string label = name == "gear5" ? "Gear" : "Verlet";
      add_curve(energy, label, en);
      add_curve(diff, label + " fragments (rel.)", fr);
      add_curve(diff, label + " M_{max}/M_0", mx);
      add_curve(diff, label + " {/Symbol t}", ta);
    }
    const RunErrors fe = run_errors(*dref, *dref, s.noise_runs, s.chaos_runs);
    if (std::isfinite(fe.m_max.floor) && fe.m_max.floor > 0)
      diff.floors.push_back({"noise floor M_{max}", fe.m_max.floor});
    if (std::isfinite(fe.fragments_rel.floor) && fe.fragments_rel.floor > 0)
      diff.floors.push_back({"noise floor fragments", fe.fragments_rel.floor});
    if (std::isfinite(fe.tau.floor) && fe.tau.floor > 0)
      diff.floors.push_back({"noise floor {/Symbol t}", fe.tau.floor});
    if (std::isfinite(fe.m_max.chaos) && fe.m_max.chaos > 0)
      diff.floors.push_back({"chaos M_{max}", fe.m_max.chaos});
    if (!energy.curves.empty()) panels.push_back(energy);
    if (!diff.curves.empty()) panels.push_back(diff);
  }
  if (nref) {
    Panel p{"particle count N: difference from the largest N",
            "wall time [s]",
            "|value - reference|",
            {},
            {},
            {}};
    std::vector<std::pair<double, double>> en, fr, mx, ta;
    for (const auto& r : s.n_runs) {
      if (!ok(r)) continue;
      const RunErrors e = run_errors(r, *nref, {});
      en.push_back({r.wall_time_s, e.energy.error});
      fr.push_back({r.wall_time_s, e.fragments_rel.error});
      mx.push_back({r.wall_time_s, e.m_max.error});
      ta.push_back({r.wall_time_s, e.tau.error});
    }
    add_curve(p, "|energy error|", en);
    add_curve(p, "fragments (rel.)", fr);
    add_curve(p, "M_{max}/M_0", mx);
    add_curve(p, "{/Symbol t}", ta);
    if (!p.curves.empty()) panels.push_back(p);
  }
  if (!s.realizations.empty()) {
    Panel p{"realizations: error of the pooled {/Symbol t}",
            "cumulative wall time [s]",
            "{/Symbol t} error",
            {},
            {},
            {}};
    std::vector<std::pair<double, double>> xy;
    for (const auto& r : s.realizations) xy.push_back({r.cumulative_wall_time_s, r.pooled.tau_err});
    add_curve(p, "Fisher error of pooled {/Symbol t}", xy);
    for (const auto& r : s.realizations)
      if (r.pooled.usable()) {  // 1/sqrt(k) through the first usable point (cost ~ k)
        p.guide =
            fmt::format("{:.6g}*sqrt({:.6g}/x) title '1/sqrt(k)' with lines dt 2 lc rgb 'gray40'",
                        r.pooled.tau_err, r.cumulative_wall_time_s);
        break;
      }
    if (!p.curves.empty()) panels.push_back(p);
  }
  return panels;
}

// The gnuplot script of the panels (PNG and SVG), output names from target.
std::string plot_script(const std::vector<Panel>& panels, const PlotTarget& target) {
  std::string g = "# work-precision plot written by fragsim precision\n";
  for (std::size_t i = 0; i < panels.size(); ++i)
    for (std::size_t c = 0; c < panels[i].curves.size(); ++c) {
      g += fmt::format("$p{}c{} << EOD\n", i, c);
      for (const auto& [x, y] : panels[i].curves[c].xy) g += fmt::format("{} {}\n", pos(x), pos(y));
      g += "EOD\n";
    }
  const int cols = panels.size() > 1 ? 2 : 1;
  const int rows = static_cast<int>((panels.size() + 1) / 2);
  const std::array<std::pair<std::string, const char*>, 2> terms{
      {{gnuplot_png_terminal() +
            fmt::format(" size {},{} enhanced font ',11'", 900 * cols, 520 * rows),
        ".png"},
       {fmt::format("svg size {},{} enhanced font ',11'", 900 * cols, 520 * rows), ".svg"}}};
  for (const auto& [term, ext] : terms) {
    g += fmt::format("set terminal {}\nset output '{}'\n", term,
                     target(std::string("precision") + ext));
    g += fmt::format("set multiplot layout {},{}\n", rows, cols);
    g += "set logscale xy\nset format y '10^{%L}'\nset key outside right top vertical font "
         "',9'\nset grid\n";
    for (std::size_t i = 0; i < panels.size(); ++i) {
      const Panel& p = panels[i];
      g += fmt::format("set title \"{}\"\nset xlabel '{}'\nset ylabel \"{}\"\n", p.title, p.xlabel,
                       p.ylabel);
      std::string cmd = "plot ";
      for (std::size_t c = 0; c < p.curves.size(); ++c)
        cmd += fmt::format("{}$p{}c{} using 1:2 with linespoints title \"{}\"", c ? ", " : "", i, c,
                           p.curves[c].title);
      for (const auto& [title, y] : p.floors)
        cmd += fmt::format(", {:.6g} with lines dt 3 title \"{}\"", y, title);
      if (!p.guide.empty()) cmd += ", " + p.guide;
      g += cmd + "\n";
    }
    g += "unset multiplot\nset output\n";
  }
  return g;
}

}  // namespace

std::vector<std::filesystem::path> write_precision_outputs(const PrecisionStudy& s,
                                                           const PrecisionParams& params,
                                                           const std::filesystem::path& dir,
                                                           bool plots) {
  params.validate();
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw Error::output(
        "fragsim precision", dir,
        "cannot create the output folder" + (ec ? " (" + ec.message() + ")" : std::string()));
  const PrecisionRun* dref = s.dt_runs.empty() ? nullptr : &dt_reference(s);
  const PrecisionRun* nref = largest_n(s);

  write_tables(s, dref, nref, dir, files);
  write_text(dir / "precision.md", report(s), files);

  const std::vector<Panel> panels = plot_panels(s, dref, nref);
  if (!plots || panels.empty()) return files;
  if (!gnuplot_available())
    throw Error::output(
        "fragsim precision", dir / "precision.png",
        "gnuplot was not found on PATH (tables were written; install gnuplot or pass --no-plots)");
  auto script = [&](const PlotTarget& target) { return plot_script(panels, target); };
  for (auto& f : write_and_run_gnuplot(dir, "precision.gnuplot", script, "fragsim precision"))
    files.push_back(f);
  return files;
}

}  // namespace fragkit::sim
