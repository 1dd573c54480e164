#include "fragkit/fit/commands.hpp"

#include <fmt/format.h>
#include <gsl/gsl_sf_erf.h>

#include <cmath>
#include <fstream>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fit/plot.hpp"
#include "fragkit/fragment_table.hpp"

namespace fragkit::fit {

namespace {

void write_text(const std::filesystem::path& path, const std::string& text) {
  AtomicOutput out(path);
  std::ofstream f(out.temp_path(), std::ios::binary);
  f << text;
  f.close();
  if (!f) throw Error::output("fragfit", path, "write failed");
  out.commit();
}

// particles: fit k = n_particles with the scan floored at kmin_floor (0: fit mass_rel)
std::vector<DatasetFit> fit_files(const std::vector<std::filesystem::path>& files,
                                  const FitOptions& base, std::vector<std::vector<double>>* values,
                                  double kmin_floor = 0) {
  std::vector<DatasetFit> fits;
  for (const auto& path : files) {
    FragmentTable t = read_table(path);
    FitOptions o = base;
    std::vector<double> x;
    if (kmin_floor > 0) {
      if (t.n_particles.size() != t.size())
        throw Error::bad_file(
            "fragfit", path, "no n_particles column: --particles fits simulation tables (fragsim)");
      x.assign(t.n_particles.begin(), t.n_particles.end());
      o.detection_limit = kmin_floor;
    } else {
      x = t.mass_rel;
      o.detection_limit = t.detection_limit_rel();
    }
    if (o.xmin > 0 && o.xmin < o.detection_limit)
      throw Error::parameter(
          "FitOptions", "xmin", o.xmin,
          kmin_floor > 0
              ? fmt::format("xmin >= the particle floor {:.17g} (--kmin-floor)", kmin_floor)
              : fmt::format("xmin >= the detection limit {:.17g} (relative to m0) of '{}'",
                            o.detection_limit, path.string()));
    fits.push_back(fit_dataset(x, path.stem().string(), o));
    if (values) values->push_back(std::move(x));
  }
  return fits;
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : "-"; }

}  // namespace

std::string run_fit(const FitCommand& c, std::vector<DatasetFit>* out_fits) {
  if (c.files.empty())
    throw Error::parameter("FitCommand", "files", "(none)", "at least one table");
  if (c.particles && !(c.kmin_floor >= 1))
    throw Error::parameter("FitCommand", "kmin_floor", c.kmin_floor, "kmin_floor >= 1 particle");
  // Every output is checked before the first table is read: no fit is lost to a bad path.
  if (!c.csv.empty()) check_output_file(c.csv, "fit", "--csv");
  if (!c.plot.empty()) {
    const std::string ext = c.plot.extension().string();
    if (ext != ".png" && ext != ".svg")
      throw Error(Error::Kind::parameter,
                  fmt::format("fit --plot: '{}': expected a file name ending in .png or .svg",
                              c.plot.string()));
    check_output_file(c.plot, "fit", "--plot");
  }
  std::vector<std::vector<double>> values;
  std::vector<DatasetFit> fits =
      fit_files(c.files, c.options, &values, c.particles ? c.kmin_floor : 0.0);
  std::string text;
  for (const auto& d : fits) text += format_report(d) + "\n";
  if (c.pool) {
    for (Model m : {Model::powerlaw, Model::truncated}) {
      ModelFit p = fit_pooled(fits, values, m);
      text += fmt::format("pooled {}: {} tau = {} ± {} from {} points ({})\n", to_string(m),
                          to_string(p.status), num(p.tau), num(p.tau_err), p.n_tail, p.message);
    }
  }
  if (!c.csv.empty()) {
    std::string csv = csv_header();
    for (const auto& d : fits) csv += csv_rows(d);
    write_text(c.csv, csv);
    text += "wrote " + c.csv.string() + "\n";
  }
  if (!c.plot.empty())
    text +=
        plot_distributions(fits, c.plot, c.particles ? "k [particles]" : "m / m_0").message + "\n";
  if (out_fits) *out_fits = std::move(fits);
  return text;
}

ExponentDifference exponent_difference(const DatasetFit& a, const DatasetFit& b) {
  ExponentDifference r;
  r.a = a.dataset;
  r.b = b.dataset;
  const ModelFit* fa = a.chosen_fit();
  const ModelFit* fb = b.chosen_fit();
  if (!fa || !fb) {
    r.p = NAN;
    r.z = NAN;
    r.diff = NAN;
    r.err = NAN;
    return r;
  }
  // tau_err: the bootstrap error (xmin choice included) when a bootstrap ran, else Fisher,
  // the same error the fit reports.
  double ea = fa->tau_err, eb = fb->tau_err;
  r.diff = fa->tau - fb->tau;
  r.err = std::sqrt(ea * ea + eb * eb);
  r.z = r.diff / r.err;
  r.p = gsl_sf_erfc(std::abs(r.z) / std::sqrt(2.0));
  return r;
}

std::string run_compare(const CompareCommand& c, std::vector<DatasetFit>* out_fits) {
  if (c.files.size() < 2)
    throw Error::parameter("CompareCommand", "files", std::to_string(c.files.size()),
                           "at least two tables to compare");
  if (c.out_dir.empty())
    throw Error::parameter("CompareCommand", "out_dir", "(empty)", "an output folder (--out DIR)");
  check_output_folder(c.out_dir, "compare", "--out");
  std::vector<DatasetFit> fits = fit_files(c.files, c.options, nullptr);
  std::filesystem::create_directories(c.out_dir);
  std::string md =
      "# fragfit compare\n\nThe identical pipeline on each table (chosen model, exponent with its "
      "error: with --bootstrap the bootstrap standard error and 95 % interval of the whole "
      "procedure, else the Fisher error, which is also given on its own).\n\n";
  md +=
      "| dataset | n | model | tau | ± error | ± Fisher | 95 % CI | xmin | xmax | n_tail | GoF p | "
      "binned LSQ tau | verdict |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::string csv =
      "dataset,n,model,tau,tau_err,ci_low,ci_high,boot_err,xmin,xmax,n_tail,p_value,binned_tau,"
      "binned_tau_err,seconds,tau_err_fisher\n";
  for (const auto& d : fits) {
    const ModelFit* f = d.chosen_fit();
    std::string ci = f && std::isfinite(f->ci_low)
                         ? fmt::format("[{:.4g}, {:.4g}]", f->ci_low, f->ci_high)
                         : "-";
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                      d.dataset, d.n, f ? to_string(f->model) : "none", f ? num(f->tau) : "-",
                      f ? num(f->tau_err) : "-", f ? num(f->tau_err_fisher) : "-", ci,
                      f ? num(f->xmin) : "-", f ? num(f->xmax) : "-",
                      f ? fmt::format("{}", f->n_tail) : "-", f ? num(f->p_value) : "-",
                      d.binned_fit.ok ? num(d.binned_fit.tau) : "-", d.verdict);
    auto v = [](double x) { return std::isnan(x) ? std::string() : fmt::format("{:.10g}", x); };
    csv += fmt::format("\"{}\",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", d.dataset, d.n,
                       f ? to_string(f->model) : "none", f ? v(f->tau) : "", f ? v(f->tau_err) : "",
                       f ? v(f->ci_low) : "", f ? v(f->ci_high) : "", f ? v(f->boot_err) : "",
                       f ? v(f->xmin) : "", f ? v(f->xmax) : "", f ? v(f->n_tail) : "",
                       f ? v(f->p_value) : "", v(d.binned_fit.tau), v(d.binned_fit.tau_err),
                       v(d.seconds), f ? v(f->tau_err_fisher) : "");
  }
  md +=
      "\n## Do the exponents differ?\n\nz = (tau_a - tau_b) / sqrt(e_a^2 + e_b^2), e = the "
      "reported error (bootstrap standard error when computed, else Fisher); "
      "p = erfc(|z| / sqrt 2).\n\n| a | b | tau_a - tau_b | error | z | p | differ at 5 %? "
      "|\n|---|---|---|---|---|---|---|\n";
  csv += "\n";
  std::string pairs = "a,b,diff,err,z,p\n";
  for (std::size_t i = 0; i < fits.size(); ++i)
    for (std::size_t j = i + 1; j < fits.size(); ++j) {
      ExponentDifference e = exponent_difference(fits[i], fits[j]);
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", e.a, e.b, num(e.diff), num(e.err),
                        num(e.z), num(e.p), std::isfinite(e.p) ? (e.p < 0.05 ? "yes" : "no") : "-");
      pairs += fmt::format("\"{}\",\"{}\",{:.10g},{:.10g},{:.10g},{:.10g}\n", e.a, e.b, e.diff,
                           e.err, e.z, e.p);
    }
  std::string plots;
  for (const char* name : {"compare.png", "compare.svg"})
    plots += plot_distributions(fits, c.out_dir / name).message + "\n";
  md += "\n![F(m) of all tables with their fits](compare.png)\n";
  write_text(c.out_dir / "compare.csv", csv.substr(0, csv.size() - 1));
  write_text(c.out_dir / "compare_pairs.csv", pairs);
  write_text(c.out_dir / "compare.md", md);
  if (out_fits) *out_fits = std::move(fits);
  return md + "\n" + plots;
}

void run_generate(const GeneratorSpec& spec, const std::filesystem::path& out) {
  check_output_file(out, "generate", "--out");
  std::vector<double> v = generate(spec);
  std::string config = fmt::format(
      "kind={} discrete={} n={} tau={} xmin={} xmax={} lambda={} mu={} sigma={} seed={}", spec.kind,
      spec.discrete, spec.n, spec.tau, spec.xmin, spec.xmax, spec.lambda, spec.mu, spec.sigma,
      spec.seed);
  std::string ext = out.extension().string();
  if (ext == ".h5" || ext == ".hdf5" || ext == ".csv") {
    FragmentTable t;
    t.mass = v;
    t.mass_rel = v;
    t.sample.assign(v.size(), 0);
    t.source = Source::user;
    t.m0 = 1.0;
    t.program = "fragfit generate";
    t.configuration = config;
    if (ext == ".csv")
      write_table_csv(t, out);
    else
      write_table_hdf5(t, out);
    return;
  }
  std::string text = "# fragfit generate: " + config + "\n# m0: 1\n";
  for (double x : v) text += fmt::format("{:.17g}\n", x);
  write_text(out, text);
}

}  // namespace fragkit::fit
