#include "fragkit/studies/series_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numbers>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/gnuplot.hpp"

namespace fragkit::sim {

namespace {

constexpr const char* kOwner = "AnalysisParams";

// Velocity of each fragment's impact, realizations per velocity.
std::map<double, int> realizations_by_velocity(const SweepFile& f) {
  std::map<double, int> k;
  std::vector<char> seen(f.impacts(), 0);
  for (auto s : f.fragments.sample) {
    const auto id = static_cast<std::size_t>(s);
    if (!seen[id]) {
      seen[id] = 1;
      ++k[f.velocity[id]];
    }
  }
  return k;
}

void write_text(const std::filesystem::path& path, const std::string& text,
                std::vector<std::filesystem::path>& files) {
  write_file_atomically(path, text, "fragsim analyze");
  files.push_back(path);
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : "NaN"; }
// For log-scale plots: values <= 0 become NaN, which gnuplot leaves out (and breaks the line
// there).
std::string pos(double v) { return v > 0 ? num(v) : "NaN"; }

}  // namespace

void AnalysisParams::validate() const {
  if (phi_bins < 1 || phi_bins > 3600)
    throw Error::parameter(kOwner, "phi_bins", std::to_string(phi_bins), "1 <= phi_bins <= 3600");
  if (mass_bins_per_decade < 1 || mass_bins_per_decade > 100)
    throw Error::parameter(kOwner, "mass_bins_per_decade", std::to_string(mass_bins_per_decade),
                           "1 <= mass_bins_per_decade <= 100");
  if (min_particles < 1)
    throw Error::parameter(kOwner, "min_particles", std::to_string(min_particles),
                           "min_particles >= 1");
  if (bootstrap < 0)
    throw Error::parameter(kOwner, "bootstrap", std::to_string(bootstrap), "bootstrap >= 0");
  if (fit_bootstrap < 0)
    throw Error::parameter(kOwner, "fit_bootstrap", std::to_string(fit_bootstrap),
                           "fit_bootstrap >= 0");
  if (kmin_floor < 1 || kmin_floor > 1000000)
    throw Error::parameter(kOwner, "kmin_floor", std::to_string(kmin_floor),
                           "1 <= kmin_floor <= 1000000 [particles]");
}

// Distribution of the angle Phi between fragment velocities and the impact direction, paper Fig. 4.
std::vector<HistogramBin> phi_distribution(const SweepFile& f, const AnalysisParams& p) {
  p.validate();
  const auto& t = f.fragments;
  if (t.phi.size() != t.size())
    throw Error::data(
        "fragsim analyze",
        "the sweep's fragment table has no phi column (angle to the impact direction)");
  const double width = 180.0 / p.phi_bins;
  std::map<double, std::vector<std::int64_t>> counts;
  for (const auto& [v, k] : realizations_by_velocity(f))
    counts[v].assign(static_cast<std::size_t>(p.phi_bins), 0);
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!t.n_particles.empty() && t.n_particles[i] < p.min_particles) continue;
    const double deg = t.phi[i] * 180.0 / std::numbers::pi;
    auto b = static_cast<std::int64_t>(std::floor(deg / width));
    b = std::clamp<std::int64_t>(b, 0, p.phi_bins - 1);  // Phi = 180 exactly goes into the last bin
    counts[f.velocity[static_cast<std::size_t>(t.sample[i])]][static_cast<std::size_t>(b)]++;
  }
  std::vector<HistogramBin> out;
  for (const auto& [v, c] : counts) {
    std::int64_t total = 0;
    for (auto n : c) total += n;
    for (int b = 0; b < p.phi_bins; ++b) {
      HistogramBin h;
      h.velocity = v;
      h.lo = b * width;
      h.hi = (b + 1) * width;
      h.center = 0.5 * (h.lo + h.hi);
      h.count = c[static_cast<std::size_t>(b)];
      h.value =
          total > 0 ? static_cast<double>(h.count) / (static_cast<double>(total) * width) : 0.0;
      out.push_back(h);
    }
  }
  return out;
}

// Fragment mass distribution F(m), paper Fig. 3b: fragments per impact per unit of m/M0.
std::vector<HistogramBin> mass_distribution(const SweepFile& f, const AnalysisParams& p) {
  p.validate();
  const auto rel = f.fragments_relative_to_impact();
  double m_min = 1.0;
  for (double m : rel.mass_rel) m_min = std::min(m_min, m);
  // Bin edges at 10^(k / per_decade), from the edge just below m_min up to 1 (m = 1 in the last
  // bin).
  const double per = p.mass_bins_per_decade;
  const auto k_lo = static_cast<int>(std::floor(std::log10(m_min) * per + 1e-9));
  const int bins = std::max(1, -k_lo);
  auto edge = [&](int k) { return std::pow(10.0, (k_lo + k) / per); };
  const auto realizations = realizations_by_velocity(f);
  std::map<double, std::vector<std::int64_t>> counts;
  for (const auto& [v, k] : realizations) counts[v].assign(static_cast<std::size_t>(bins), 0);
  for (std::size_t i = 0; i < rel.size(); ++i) {
    auto b = static_cast<int>(std::floor(std::log10(rel.mass_rel[i]) * per + 1e-9)) - k_lo;
    b = std::clamp(b, 0, bins - 1);
    counts[f.velocity[static_cast<std::size_t>(rel.sample[i])]][static_cast<std::size_t>(b)]++;
  }
  std::vector<HistogramBin> out;
  for (const auto& [v, c] : counts) {
    const double k = realizations.at(v);
    for (int b = 0; b < bins; ++b) {
      HistogramBin h;
      h.velocity = v;
      h.lo = edge(b);
      h.hi = edge(b + 1);
      h.center = std::sqrt(h.lo * h.hi);
      h.count = c[static_cast<std::size_t>(b)];
      h.value = static_cast<double>(h.count) / (k * (h.hi - h.lo));
      out.push_back(h);
    }
  }
  return out;
}

namespace {

std::string histogram_csv(const std::vector<HistogramBin>& bins, const char* lo, const char* hi,
                          const char* center, const char* value, const std::string& header) {
  std::string s = header;
  s += fmt::format("v0,{},{},{},count,{}\n", lo, hi, center, value);
  for (const auto& b : bins)
    s += fmt::format("{},{},{},{},{},{}\n", num(b.velocity), num(b.lo), num(b.hi), num(b.center),
                     b.count, num(b.value));
  return s;
}

// gnuplot datablocks, one per velocity.
std::string histogram_blocks(const std::vector<HistogramBin>& bins, const std::string& name,
                             bool log_values, std::vector<double>& velocities) {
  std::string s;
  velocities.clear();
  for (std::size_t i = 0; i < bins.size(); ++i) {
    if (i == 0 || bins[i].velocity != bins[i - 1].velocity) {
      if (i > 0) s += "EOD\n";
      s += fmt::format("${}{} << EOD\n", name, velocities.size());
      velocities.push_back(bins[i].velocity);
    }
    s += fmt::format("{} {}\n", num(bins[i].center),
                     log_values ? pos(bins[i].value) : num(bins[i].value));
  }
  if (!bins.empty()) s += "EOD\n";
  return s;
}

std::string plot_lines(const std::string& name, const std::vector<double>& velocities,
                       const char* style) {
  std::string s = "plot ";
  for (std::size_t i = 0; i < velocities.size(); ++i)
    s += fmt::format("{}${}{} using 1:2 with {} title 'v_0 = {} m/s'", i ? ", \\\n     " : "", name,
                     i, style, num(velocities[i]));
  return s + "\n";
}

}  // namespace

namespace {

// Fig. 3a: <M_max>, <M_2nd> against v0 and v0/v_c, and v_c.
void write_largest_tables(const std::vector<VelocityAverage>& agg, const CriticalVelocity& vc,
                          const std::string& source, const std::filesystem::path& dir,
                          std::vector<std::filesystem::path>& files) {
  std::string s =
      source +
      "# masses relative to each impact's sphere mass M0; errors: standard error of the mean\n";
  s += "v0,v0_over_vc,realizations,m_max_mean,m_max_err,m_2nd_mean,m_2nd_err\n";
  for (const auto& a : agg)
    s += fmt::format("{},{},{},{},{},{},{}\n", num(a.velocity),
                     num(vc.v_c > 0 ? a.velocity / vc.v_c : NAN), a.realizations, num(a.m_max_mean),
                     num(a.m_max_err), num(a.m_2nd_mean), num(a.m_2nd_err));
  write_text(dir / "largest_fragments.csv", s, files);
  write_text(
      dir / "critical_velocity.csv",
      source +
          "# v_c: maximum of <M_2nd> (parabola vertex); v_c_err: bootstrap standard deviation\n"
          "v_c,v_c_err,at_edge,bootstrap\n" +
          fmt::format("{},{},{},{}\n", num(vc.v_c), num(vc.v_c_err), vc.at_edge ? 1 : 0,
                      vc.bootstrap),
      files);
}

// One row per impact; a warning when impacts stopped at max_time.
void write_impacts_table(const SweepFile& f, const FragmentTable& rel, const std::string& source,
                         const std::filesystem::path& dir, AnalysisReport& rep) {
  const auto pairs = largest_per_sample(rel);
  std::vector<std::int64_t> n_frag(f.impacts(), 0);
  for (auto id : f.fragments.sample) n_frag[static_cast<std::size_t>(id)]++;
  std::string s =
      source +
      "name,v0,realization,seed,steps,wall_time,stop_reason,energy_error,fragments,m_max,m_2nd\n";
  auto at = [](const auto& v, std::size_t i) {
    return i < v.size() ? num(static_cast<double>(v[i])) : "NaN";
  };
  for (std::size_t i = 0; i < f.impacts(); ++i) {
    const std::string name =
        i < f.fragments.sample_names.size() ? f.fragments.sample_names[i] : std::to_string(i);
    const LargestPair lp = i < pairs.size() ? pairs[i] : LargestPair{};
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", name, num(f.velocity[i]),
                     at(f.realization, i), at(f.seed, i), at(f.steps, i), at(f.wall_time, i),
                     at(f.stop_reason, i), at(f.energy_error, i), n_frag[i], num(lp.m_max),
                     num(lp.m_2nd));
  }
  write_text(dir / "impacts.csv", s, rep.files);
  std::size_t at_max_time = 0;
  for (auto r : f.stop_reason) at_max_time += r == static_cast<std::int64_t>(StopReason::max_time);
  if (at_max_time > 0)
    rep.warnings.push_back(
        fmt::format("{} of {} impacts stopped at integration.max_time before relaxing (paper: "
                    "1000 steps without breaking); their fragments may still break up - "
                    "see stop_reason in impacts.csv and consider a larger max_time",
                    at_max_time, f.impacts()));
}

// Fig. 3b exponents through the fit module's pipeline (when p.fits); rep.fits and
// rep.fit_status.
void write_fits(const SweepFile& f, const CriticalVelocity& vc, const AnalysisParams& p,
                const std::string& source, const std::filesystem::path& dir, AnalysisReport& rep) {
  if (p.fits) {
    rep.fits = fit_mass_distributions(f, vc, p);
    if (rep.fits.available) {
      write_text(dir / "mass_fits.csv", rep.fits.csv, rep.files);
      write_text(dir / "mass_fits.txt", rep.fits.report, rep.files);
      write_text(dir / "mass_fit_summary.csv", source + rep.fits.summary_csv, rep.files);
      write_text(dir / "tau_trend.csv", source + tau_trend_csv(rep.fits.trend), rep.files);
      if (p.stability) {
        write_text(dir / "xmin_stability.csv", rep.fits.stability_csv, rep.files);
        write_text(dir / "xmin_stability_verdicts.csv", rep.fits.stability_verdicts_csv, rep.files);
      }
      if (!rep.fits.rows.empty()) {
        const auto& last = rep.fits.rows.back();
        rep.fit_status = fmt::format(
            "F(m) at and above v_c ({} datasets, in {}): {} tau = {:.4g} +- {:.2g} ({}){}",
            rep.fits.rows.size(), last.unit, last.dataset, last.tau, last.tau_err, last.verdict,
            last.stability.empty() ? "" : "; xmin stability: " + last.stability);
        rep.fit_status += "\n" + rep.fits.trend.text;
      } else {
        rep.fit_status = "F(m) exponent fits: no fragments at or above v_c";
      }
    } else {
      rep.fit_status =
          "F(m) exponent fits not run: fragkit was built without the fit module "
          "(FRAGKIT_WITH_FIT=OFF); run `fragfit fit` on the sweep file (it reads /fragments)";
    }
  } else {
    rep.fit_status = "F(m) exponent fits not asked for";
  }
}

// The gnuplot script of the four figures (PNG and SVG), output names from target.
std::string plot_script(const std::vector<VelocityAverage>& agg, const CriticalVelocity& vc,
                        const std::vector<HistogramBin>& phi, const std::vector<HistogramBin>& mass,
                        bool any_2nd, const PlotTarget& target) {
  std::string g = "# gnuplot script written by fragsim analyze\nset key top right\n";
  g += "$largest << EOD\n";
  for (const auto& a : agg)
    g += fmt::format("{} {} {} {} {} {}\n", num(a.velocity),
                     num(vc.v_c > 0 ? a.velocity / vc.v_c : NAN), pos(a.m_max_mean),
                     num(a.m_max_err), pos(a.m_2nd_mean), num(a.m_2nd_err));
  g += "EOD\n";
  std::vector<double> phi_v, mass_v;
  g += histogram_blocks(phi, "phi", false, phi_v);
  g += histogram_blocks(mass, "mass", true, mass_v);
  const std::array<std::pair<std::string, const char*>, 2> terms{
      {{gnuplot_png_terminal() + " size 900,650 enhanced font ',12'", ".png"},
       {"svg size 900,650 enhanced font ',12'", ".svg"}}};
  for (const auto& [term, ext] : terms) {
    g += fmt::format("set terminal {}\n", term);
    g += "set logscale y\nset format y '10^{%L}'\nset yrange [*:1.5]\nset ylabel 'M / M_0'\n";
    g += fmt::format("set output '{}'\nset xlabel 'v_0 [m/s]'\n",
                     target(std::string("largest_fragments") + ext));
    g += fmt::format("set title 'v_c = {:.4g} +- {:.2g} m/s'\n", vc.v_c, vc.v_c_err);
    g += std::string("plot $largest using 1:3:4 with yerrorlines title '<M_{max}>'") +
         (any_2nd ? ", $largest using 1:5:6 with yerrorlines title '<M_{2nd}>'\n" : "\n");
    g += fmt::format("set output '{}'\nset xlabel 'v_0 / v_c'\n",
                     target(std::string("largest_fragments_scaled") + ext));
    if (vc.v_c > 0)
      g += std::string("plot $largest using 2:3:4 with yerrorlines title '<M_{max}>'") +
           (any_2nd ? ", $largest using 2:5:6 with yerrorlines title '<M_{2nd}>'\n" : "\n");
    g += "unset title\nset autoscale y\n";
    if (!phi.empty()) {
      g += "unset logscale y\nset format y '%g'\nset xrange [0:180]\nset xtics 30\n";
      g += fmt::format(
          "set output '{}'\nset xlabel '{{/Symbol F}} [degrees]'\nset ylabel 'P({{/Symbol F}}) "
          "[1/degree]'\n",
          target(std::string("phi_distribution") + ext));
      g += plot_lines("phi", phi_v, "histeps");
      g += "unset xrange\nset xtics autofreq\n";
    }
    g += "set logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\n";
    g += fmt::format("set output '{}'\nset xlabel 'm / M_0'\nset ylabel 'F(m)'\n",
                     target(std::string("mass_distribution") + ext));
    g += plot_lines("mass", mass_v, "linespoints");
    g += "unset logscale\nset format x '%g'\nset format y '%g'\nset output\n";
  }
  return g;
}

}  // namespace

AnalysisReport analyze_sweep(const std::filesystem::path& sweep_path,
                             const std::filesystem::path& dir, const AnalysisParams& p) {
  p.validate();
  const SweepFile f = read_sweep_file(sweep_path);
  AnalysisReport rep;
  const auto rel = f.fragments_relative_to_impact();
  rep.aggregates = aggregate_sweep(rel, f.velocity, p.bootstrap, p.seed);
  const auto& agg = rep.aggregates.by_velocity;
  const auto& vc = rep.aggregates.critical;
  std::filesystem::create_directories(dir);
  const std::string source = fmt::format("# sweep: {}\n", sweep_path.string());

  write_largest_tables(agg, vc, source, dir, rep.files);

  write_impacts_table(f, rel, source, dir, rep);

  // Fig. 4: P(Phi); Fig. 3b: F(m)
  std::vector<HistogramBin> phi;
  if (f.fragments.phi.size() == f.fragments.size()) {
    phi = phi_distribution(f, p);
    write_text(
        dir / "phi_distribution.csv",
        histogram_csv(
            phi, "phi_lo_deg", "phi_hi_deg", "phi_deg", "p_per_deg",
            source + fmt::format("# Phi: angle of fragment velocity to the impact direction; "
                                 "fragments with >= {} particles; sum p x width = 1 per v0\n",
                                 p.min_particles)),
        rep.files);
  }
  const auto mass = mass_distribution(f, p);
  write_text(dir / "mass_distribution.csv",
             histogram_csv(
                 mass, "m_lo", "m_hi", "m", "F",
                 source + "# m = mass / M0 of its impact; F = fragments per impact per unit m\n"),
             rep.files);

  write_fits(f, vc, p, source, dir, rep);

  if (!p.plots) return rep;
  if (!gnuplot_available())
    throw Error::output("fragsim analyze", dir / "largest_fragments.png",
                        "gnuplot was not found on PATH (tables were written; install gnuplot, e.g. "
                        "`apt-get install "
                        "gnuplot-nox`, or pass --no-plots)");

  // One script, saved beside the plots with their final names (write_and_run_gnuplot).
  // a log-scale curve without any positive point is a gnuplot error: leave it out
  const bool any_2nd = std::any_of(agg.begin(), agg.end(),
                                   [](const VelocityAverage& a) { return a.m_2nd_mean > 0; });
  auto script = [&](const PlotTarget& target) {
    return plot_script(agg, vc, phi, mass, any_2nd, target);
  };
  for (auto& path : write_and_run_gnuplot(dir, "plots.gp", script, "fragsim analyze"))
    rep.files.push_back(path);
  // xmin-stability plots, one per fitted dataset
  for (const auto& sp : rep.fits.stability_plots)
    for (auto& path : write_and_run_gnuplot(
             dir, sp.stem + ".gp",
             [&](const PlotTarget& target) { return sp.script(target(sp.stem + ".png")); },
             "fragsim analyze"))
      rep.files.push_back(path);
  return rep;
}

}  // namespace fragkit::sim
