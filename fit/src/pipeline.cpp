#include "fragkit/fit/pipeline.hpp"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>

#include "fragkit/error.hpp"
#include "fragkit/fit/estimators.hpp"
#include "model_choice.hpp"
#include "numeric.hpp"

namespace fragkit::fit {

ModelChoice parse_model_choice(const std::string& s) {
  if (s == "auto") return ModelChoice::auto_;
  if (s == "powerlaw") return ModelChoice::powerlaw;
  if (s == "truncated") return ModelChoice::truncated;
  if (s == "cutoff") return ModelChoice::cutoff;
  if (s == "all") return ModelChoice::all;
  throw Error::parameter("FitOptions", "model", "'" + s + "'",
                         "one of auto, powerlaw, truncated, cutoff, all");
}

namespace {
bool parse_positive(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(v) && v > 0;
}
}  // namespace

double parse_xmin(const std::string& s) {
  if (s == "auto") return 0;
  double v;
  if (!parse_positive(s, v))
    throw Error::parameter("FitOptions", "xmin", "'" + s + "'", "'auto' or a finite number > 0");
  return v;
}

void parse_xmax(const std::string& s, FitOptions& o) {
  if (s == "auto") {
    o.xmax_mode = XmaxMode::auto_;
    return;
  }
  if (s == "none") {
    o.xmax_mode = XmaxMode::none;
    return;
  }
  double v;
  if (!parse_positive(s, v))
    throw Error::parameter("FitOptions", "xmax", "'" + s + "'",
                           "'auto', 'none' or a finite number > 0");
  o.xmax_mode = XmaxMode::value;
  o.xmax = v;
}

void FitOptions::validate() const {
  const char* w = "FitOptions";
  if (!(xmin >= 0) || !std::isfinite(xmin))
    throw Error::parameter(w, "xmin", xmin, "xmin > 0, or 0 for the KS scan");
  if (xmax_mode == XmaxMode::value && !(xmax > 0 && std::isfinite(xmax)))
    throw Error::parameter(w, "xmax", xmax, "a finite number > 0");
  if (xmax_mode == XmaxMode::value && xmin > 0 && !(xmax > xmin))
    throw Error::parameter(w, "xmax", xmax, fmt::format("xmax > xmin = {:.17g}", xmin));
  if (xmax_mode == XmaxMode::none && model == ModelChoice::truncated)
    throw Error::parameter(w, "xmax", "none",
                           "the truncated model needs an upper end (auto or a value)");
  if (bootstrap > 1000000)
    throw Error::parameter(w, "bootstrap", std::to_string(bootstrap), "bootstrap <= 1000000");
  if (gof != std::numeric_limits<std::size_t>::max() && gof > 1000000)
    throw Error::parameter(w, "gof", std::to_string(gof), "gof <= 1000000");
  if (threads < 1 || threads > 256)
    throw Error::parameter(w, "threads", std::to_string(threads), "1 <= threads <= 256");
  if (!(detection_limit >= 0) || !std::isfinite(detection_limit))
    throw Error::parameter(w, "detection_limit", detection_limit,
                           "detection_limit >= 0 and finite");
  if (xmin > 0 && xmin < detection_limit)
    throw Error::parameter(
        w, "xmin", xmin,
        fmt::format("xmin >= the detection limit {:.17g} of the table", detection_limit));
  if (!(alpha > 0 && alpha < 1)) throw Error::parameter(w, "alpha", alpha, "0 < alpha < 1");
  if (!(bins_per_decade > 0 && bins_per_decade <= 1000))
    throw Error::parameter(w, "bins_per_decade", bins_per_decade, "0 < bins_per_decade <= 1000");
  scan.validate();
}

namespace {

// The whole procedure for one model on one sample: xmin by KS scan (or fixed), then the fit,
// then, for the pure law, the upper-end guard. Used on the data and on every resample.
ModelFit run_model(const Sample& r, Model m, const FitOptions& o, const ScanOptions& sc) {
  detail::Stopwatch clock;
  double xmin = o.xmin, scanned_ks = -1;
  if (!(xmin > 0)) {
    ScanResult scan = scan_xmin(r, m, sc);
    if (!scan.found) {
      ModelFit f;
      f.model = m;
      f.discrete = r.lattice_unit > 0;
      f.status = m == Model::powerlaw && scan.candidates > 0 && scan.guarded == scan.candidates
                     ? FitStatus::not_applicable
                     : FitStatus::unusable;
      f.message = scan.why_not;
      f.seconds = clock.seconds();
      return f;
    }
    xmin = scan.xmin;
    scanned_ks = scan.ks;
  }
  double xmax = INFINITY;
  if (m == Model::truncated) {
    xmax = o.xmax_mode == XmaxMode::value ? o.xmax : r.value.back();
    if (!(xmax > xmin)) {
      ModelFit f;
      f.model = m;
      f.message = fmt::format("xmax = {:.6g} is not above xmin = {:.6g}", xmax, xmin);
      return f;
    }
  }
  ModelFit f;
  if (m == Model::powerlaw && r.lattice_unit == 0 && scanned_ks >= 0) {
    f = fit_powerlaw(r, xmin, false);  // the scan computed the KS distance at this xmin
    f.ks = scanned_ks;
  } else {
    f = fit_model(r, m, xmin, xmax);
  }
  if (m == Model::powerlaw && f.usable()) {
    double lp = upper_end_log_p(f, r.value.back());
    if (lp < std::log(sc.upper_guard_p)) {
      f.status = FitStatus::not_applicable;
      f.message = fmt::format(
          "the largest value {:.6g} is far below where a pure power law (tau = {:.4g} above xmin = "
          "{:.6g}) reaches: P = {:.2g}; the data have an upper cutoff",
          r.value.back(), f.tau, xmin, std::exp(lp));
    }
  }
  f.seconds = clock.seconds();
  return f;
}

std::string g(double v, int digits = 4) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.{}g}", v, digits);
}

// Bootstrap (the chosen model for auto, every usable model otherwise) and goodness of fit of
// the chosen model; the reported error becomes the bootstrap one when a bootstrap ran.
void bootstrap_models(const Sample& s, const FitOptions& o, const ScanOptions& sc, DatasetFit& d) {
  auto procedure = [&o, sc](Model m) -> Procedure {
    return [&o, sc, m](const Sample& r) { return run_model(r, m, o, sc); };
  };
  const int chosen = d.chosen;
  BootstrapOptions bo{o.bootstrap, o.seed, o.threads};
  for (std::size_t i = 0; i < d.models.size(); ++i) {
    if (o.model == ModelChoice::auto_ && static_cast<int>(i) != chosen) continue;
    std::string w = bootstrap_ci(s, procedure(d.models[i].model), d.models[i], bo);
    if (!w.empty()) d.warnings.push_back(w);
  }
  if (chosen >= 0) {
    BootstrapOptions go{o.gof == std::numeric_limits<std::size_t>::max() ? o.bootstrap : o.gof,
                        o.seed, o.threads};
    ModelFit& cf = d.models[static_cast<std::size_t>(chosen)];
    std::string w = goodness_of_fit(s, procedure(cf.model), cf, go);
    if (!w.empty()) d.warnings.push_back(w);
  }
  // --- the reported error: the bootstrap one when a bootstrap ran (it includes the choice
  // of xmin), the Fisher error kept beside it
  for (ModelFit& f : d.models) {
    f.tau_err_fisher = f.tau_err;
    if (f.n_boot >= 2 && std::isfinite(f.boot_err)) f.tau_err = f.boot_err;
  }
}

}  // namespace

DatasetFit fit_dataset(const std::vector<double>& values_in, const std::string& name,
                       const FitOptions& o) {
  o.validate();
  detail::Stopwatch clock;
  DatasetFit d;
  d.dataset = name;
  std::vector<double> values = values_in;
  if (o.exclude_largest && !values.empty()) {
    auto it = std::max_element(values.begin(), values.end());
    d.warnings.push_back(fmt::format("excluded the largest value {:.6g}", *it));
    values.erase(it);
  }
  std::vector<Model> wanted;
  switch (o.model) {
    case ModelChoice::powerlaw:
      wanted = {Model::powerlaw};
      break;
    case ModelChoice::truncated:
      wanted = {Model::truncated};
      break;
    case ModelChoice::cutoff:
      wanted = {Model::cutoff};
      break;
    default:
      wanted = {Model::powerlaw, Model::truncated, Model::cutoff};
      if (o.xmax_mode == XmaxMode::none) wanted = {Model::powerlaw, Model::cutoff};
  }
  Sample s = make_sample(values, name.c_str());
  if (o.continuous) s.lattice_unit = 0;
  d.n = s.total;
  d.discrete = s.lattice_unit > 0;
  d.lattice_unit = s.lattice_unit;
  auto unusable_all = [&](const std::string& why) {
    for (Model m : wanted) {
      ModelFit f;
      f.model = m;
      f.discrete = d.discrete;
      f.status = FitStatus::unusable;
      f.message = why;
      d.models.push_back(f);
    }
    d.verdict = "unusable: " + why;
    if (s.total >= 1) d.binned = log_binned(s, o.bins_per_decade, o.detection_limit);
    d.power_law_rejected = false;
    d.seconds = clock.seconds();
    return d;
  };
  if (s.total < 10)
    return unusable_all(fmt::format("n = {} < 10 points: too few for a power-law fit", s.total));
  if (s.distinct() == 1)
    return unusable_all(
        fmt::format("all {} values are equal ({:.6g}): no spread to fit", s.total, s.value[0]));
  if (s.distinct() < 3)
    return unusable_all(fmt::format(
        "only {} distinct values among {} points: too heavily tied to fit", s.distinct(), s.total));
  if (!d.discrete && static_cast<double>(s.distinct()) < 0.5 * s.total)
    d.warnings.push_back(
        fmt::format("heavy ties: {} distinct values among {} points (rounded data?); continuous "
                    "estimates may be biased",
                    s.distinct(), s.total));
  if (o.xmin > 0 && o.xmin > s.value.back())
    throw Error::parameter(
        "FitOptions", "xmin", o.xmin,
        fmt::format("xmin <= the largest value {:.17g} of '{}'", s.value.back(), name));
  ScanOptions sc = o.scan;
  sc.xmin_floor = std::max(sc.xmin_floor, o.detection_limit);
  sc.xmax = o.xmax_mode == XmaxMode::value ? o.xmax : INFINITY;

  for (Model m : wanted) d.models.push_back(run_model(s, m, o, sc));
  const detail::FittedModels fitted = detail::fitted_models(d);
  detail::test_between_models(s, fitted, d);
  const int chosen = detail::choose_model(wanted.size() == 1, fitted, o.alpha, d);
  d.chosen = chosen;
  detail::test_alternatives(s, d);
  bootstrap_models(s, o, sc, d);
  detail::write_verdict(wanted, fitted.pure, o.alpha, d);
  const ModelFit* c = d.chosen_fit();

  // --- literature slope over the chosen range
  d.binned = log_binned(s, o.bins_per_decade, o.detection_limit);
  double lo = c ? c->xmin : s.value.front(),
         hi = c && std::isfinite(c->xmax) ? c->xmax : s.value.back();
  d.binned_fit = fit_binned(d.binned, lo, hi);
  d.seconds = clock.seconds();
  return d;
}

ModelFit fit_pooled(const std::vector<DatasetFit>& fits,
                    const std::vector<std::vector<double>>& values, Model m) {
  detail::Stopwatch clock;
  ModelFit f;
  f.model = m;
  if (fits.size() != values.size() || fits.empty())
    throw Error::parameter("fit_pooled", "fits", std::to_string(fits.size()),
                           "one fit per dataset, at least one");
  if (m == Model::cutoff) {
    f.message = "pooling is implemented for the powerlaw and truncated models";
    return f;
  }
  // Each dataset keeps its own range; the exponent is shared.
  struct Part {
    double n, su, L;
  };
  std::vector<Part> parts;
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const ModelFit* mf = nullptr;
    for (const auto& x : fits[k].models)
      if (x.model == m && x.usable()) mf = &x;
    if (!mf) continue;
    Part p{0, 0, std::isfinite(mf->xmax) ? std::log(mf->xmax / mf->xmin) : INFINITY};
    for (double x : values[k])
      if (x >= mf->xmin && x <= mf->xmax) {
        p.n += 1;
        p.su += std::log(x / mf->xmin);
      }
    parts.push_back(p);
  }
  if (parts.empty()) {
    f.status = FitStatus::unusable;
    f.message = fmt::format("no dataset has a usable {} fit to pool", to_string(m));
    return f;
  }
  double n = 0, su = 0;
  for (auto& p : parts) {
    n += p.n;
    su += p.su;
  }
  f.n_tail = n;
  if (m == Model::powerlaw) {
    f.tau = 1 + n / su;  // shared-exponent MLE: each dataset above its own xmin
    f.tau_err = (f.tau - 1) / std::sqrt(n);
  } else {
    auto eq = [&](double s) {
      double r = 0;
      for (auto& p : parts) r += p.n * detail::mean_u_bounded(s, p.L) - p.su;
      return r;
    };
    double lo = -1, hi = 1;
    while (eq(lo) > 0 && lo > -1e4) lo *= 2;
    while (eq(hi) < 0 && hi < 1e4) hi *= 2;
    double s = 0;
    if (!detail::brent_root(eq, lo, hi, s)) {
      f.status = FitStatus::failed;
      f.message = "Brent root failed";
      return f;
    }
    double info = 0;
    for (auto& p : parts) info += p.n * detail::var_u_bounded(s, p.L);
    f.tau = 1 - s;
    f.tau_err = 1 / std::sqrt(info);
  }
  f.status = FitStatus::ok;
  f.message = fmt::format("shared tau over {} datasets", parts.size());
  f.seconds = clock.seconds();
  return f;
}

std::string format_report(const DatasetFit& d) {
  std::string out = fmt::format(
      "{}: n = {}{}, {:.3g} s\n", d.dataset, d.n,
      d.discrete ? fmt::format(", discrete (unit {:.6g})", d.lattice_unit) : ", continuous",
      d.seconds);
  out += fmt::format(
      "  {:<11} {:<14} {:>8} {:>8} {:>8} {:>19} {:>10} {:>10} {:>7} {:>7} {:>6} {:>8}\n", "model",
      "status", "tau", "±err", "±Fisher", "95% CI (bootstrap)", "xmin", "xmax", "n_tail", "KS", "p",
      "seconds");
  for (std::size_t i = 0; i < d.models.size(); ++i) {
    const ModelFit& f = d.models[i];
    bool ok = f.usable();
    std::string ci =
        std::isfinite(f.ci_low) ? fmt::format("[{:.4g}, {:.4g}]", f.ci_low, f.ci_high) : "-";
    out += fmt::format(
        "  {:<11} {:<14} {:>8} {:>8} {:>8} {:>19} {:>10} {:>10} {:>7} {:>7} {:>6} {:>8}\n",
        std::string(to_string(f.model)) + (static_cast<int>(i) == d.chosen ? " *" : ""),
        to_string(f.status), ok ? g(f.tau) : "-", ok ? g(f.tau_err, 2) : "-",
        ok ? g(f.tau_err_fisher, 2) : "-", ci, ok ? g(f.xmin) : "-", ok ? g(f.xmax) : "-",
        ok ? g(f.n_tail, 7) : "-", ok ? g(f.ks, 3) : "-", g(f.p_value, 2),
        g(f.seconds + f.boot_seconds + f.gof_seconds, 2));
    if (ok && f.model == Model::cutoff)
      out += fmt::format("  {:<11} lambda = {} ± {}\n", "", g(f.lambda), g(f.lambda_err, 2));
    if (!f.message.empty()) out += fmt::format("  {:<11} note: {}\n", "", f.message);
  }
  if (d.binned_fit.ok)
    out += fmt::format(
        "  binned LSQ (literature style): tau = {:.4g} ± {:.2g} over [{:.4g}, {:.4g}], {} bins\n",
        d.binned_fit.tau, d.binned_fit.tau_err, d.binned_fit.x_low, d.binned_fit.x_high,
        d.binned_fit.bins);
  if (d.chosen >= 0)
    out += fmt::format("  chosen: {} - {}\n",
                       to_string(d.models[static_cast<std::size_t>(d.chosen)].model), d.reason);
  std::string tests;
  if (d.tests.pure_vs_cutoff.ok)
    tests += fmt::format("pure vs cutoff LR = {:.3g} (p = {:.2g}); ", d.tests.pure_vs_cutoff.lr,
                         d.tests.pure_vs_cutoff.p);
  if (d.tests.truncated_vs_cutoff.ok)
    tests += fmt::format("truncated vs cutoff R = {:.3g} (p = {:.2g}); ",
                         d.tests.truncated_vs_cutoff.R, d.tests.truncated_vs_cutoff.p);
  if (d.tests.vs_lognormal.ok)
    tests += fmt::format("vs lognormal R = {:.3g} (p = {:.2g}); ", d.tests.vs_lognormal.R,
                         d.tests.vs_lognormal.p);
  if (d.tests.vs_stretched_exp.ok)
    tests += fmt::format("vs stretched exponential R = {:.3g} (p = {:.2g}); ",
                         d.tests.vs_stretched_exp.R, d.tests.vs_stretched_exp.p);
  if (d.tests.vs_exponential.ok)
    tests += fmt::format("vs exponential R = {:.3g} (p = {:.2g}); ", d.tests.vs_exponential.R,
                         d.tests.vs_exponential.p);
  if (!tests.empty()) out += "  tests: " + tests.substr(0, tests.size() - 2) + "\n";
  out += "  verdict: " + d.verdict + "\n";
  if (d.chosen >= 0 && d.models[static_cast<std::size_t>(d.chosen)].n_boot >= 2)
    out +=
        "  ±err is the bootstrap standard error of the whole procedure (xmin included); "
        "±Fisher the analytic one\n";
  for (const auto& w : d.warnings) out += "  warning: " + w + "\n";
  return out;
}

std::string csv_header() {
  return "dataset,model,tau,tau_err,ci_low,ci_high,xmin,xmax,n_tail,ks,p_value,seconds,chosen,"
         "discrete,status,lambda,lambda_err,boot_err,n_boot,boot_seconds,log_likelihood,message,"
         "tau_err_fisher,exponent_established\n";
}

namespace {
std::string num(double v) { return detail::csv_number(v); }
std::string quoted(const std::string& s) { return detail::csv_quoted(s); }
}  // namespace

std::string csv_rows(const DatasetFit& d) {
  std::string out;
  for (std::size_t i = 0; i < d.models.size(); ++i) {
    const ModelFit& f = d.models[i];
    bool ok = f.usable();
    auto v = [ok](double x) { return ok ? num(x) : std::string(); };
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                       quoted(d.dataset), to_string(f.model), v(f.tau), v(f.tau_err), v(f.ci_low),
                       v(f.ci_high), v(f.xmin), v(f.xmax), v(f.n_tail), v(f.ks), v(f.p_value),
                       num(f.seconds), static_cast<int>(i) == d.chosen ? 1 : 0, f.discrete ? 1 : 0,
                       to_string(f.status), ok && f.model == Model::cutoff ? num(f.lambda) : "",
                       ok && f.model == Model::cutoff ? num(f.lambda_err) : "", v(f.boot_err),
                       f.n_boot, num(f.boot_seconds), v(f.log_likelihood), quoted(f.message),
                       v(f.tau_err_fisher),
                       static_cast<int>(i) == d.chosen ? (d.exponent_established ? "1" : "0") : "");
  }
  const BinnedFit& b = d.binned_fit;
  out += fmt::format("{},binned_lsq,{},{},,,{},{},,,,{},0,0,{},,,,0,0,,{},,\n", quoted(d.dataset),
                     num(b.tau), num(b.tau_err), num(b.x_low), num(b.x_high), num(b.seconds),
                     b.ok ? "ok" : "unusable",
                     quoted(b.ok ? fmt::format("{} bins with >= 5 points", b.bins) : b.message));
  return out;
}

}  // namespace fragkit::fit
