#include "fragkit/fit/xmin_stability.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fragkit/error.hpp"
#include "fragkit/fit/estimators.hpp"
#include "fragkit/gnuplot.hpp"
#include "numeric.hpp"

namespace fragkit::fit {

const char* to_string(Stability s) {
  switch (s) {
    case Stability::plateau:
      return "plateau";
    case Stability::drift:
      return "drift";
    default:
      return "undecided";
  }
}

void StabilityOptions::validate() const {
  const char* w = "StabilityOptions";
  for (std::size_t i = 0; i < xmins.size(); ++i) {
    if (!(xmins[i] > 0) || !std::isfinite(xmins[i]))
      throw Error::parameter(w, "xmins", xmins[i], "every xmin finite and > 0");
    if (i > 0 && !(xmins[i] > xmins[i - 1]))
      throw Error::parameter(w, "xmins", xmins[i], "strictly ascending");
  }
  if (models.empty()) throw Error::parameter(w, "models", "(none)", "at least one model");
  if (!xmin_refs.empty() && xmin_refs.size() != models.size())
    throw Error::parameter(w, "xmin_refs", std::to_string(xmin_refs.size()) + " values",
                           fmt::format("empty or one per model ({})", models.size()));
  if (!(unit >= 0) || !std::isfinite(unit))
    throw Error::parameter(w, "unit", unit, "unit >= 0 and finite");
  if (min_tail < 2)
    throw Error::parameter(w, "min_tail", std::to_string(min_tail), "min_tail >= 2");
  if (verdict_min_tail < min_tail)
    throw Error::parameter(w, "verdict_min_tail", std::to_string(verdict_min_tail),
                           fmt::format("verdict_min_tail >= min_tail = {}", min_tail));
  if (!(drift_z > 0) || !std::isfinite(drift_z))
    throw Error::parameter(w, "drift_z", drift_z, "drift_z > 0 and finite");
}

const StabilityVerdict* StabilityTable::verdict(Model m) const {
  for (const auto& v : verdicts)
    if (v.model == m) return &v;
  return nullptr;
}

std::vector<double> xmin_ladder(double unit, double largest) {
  static constexpr double kSteps[] = {1.3, 2, 3, 5, 8, 10};  // x 10^d: 13, 20, ..., 80, 100
  std::vector<double> out;
  for (double k : {1.0, 2.0, 3.0, 5.0, 8.0})
    if (k * unit <= largest) out.push_back(k * unit);
  for (double dec = 10; dec < 1e12; dec *= 10)
    for (double st : kSteps)
      if (st * dec * unit <= largest) out.push_back(st * dec * unit);
  return out;
}

namespace {

double tail_count(const Sample& s, double xmin) {
  double n = 0;
  for (std::size_t i = lower_index(s, xmin); i < s.distinct(); ++i) n += s.count[i];
  return n;
}

StabilityVerdict judge(std::vector<StabilityRow*>& rows, Model m, double xmin_ref,
                       const StabilityOptions& o) {
  StabilityVerdict v;
  v.model = m;
  const double need = static_cast<double>(o.verdict_min_tail);
  const StabilityRow* ref = nullptr;
  for (auto* r : rows) {
    if (!r->fit.usable() || r->fit.n_tail < need || r->xmin < xmin_ref * (1 - 1e-9)) continue;
    if (!ref) {
      ref = r;
      v.xmin_ref = r->xmin;
      v.tau_ref = v.tau_low = v.tau_high = r->fit.tau;
      v.tau_ref_err = r->fit.tau_err;
      v.rungs = 1;
      continue;
    }
    const double var = r->fit.tau_err * r->fit.tau_err * (1 - r->fit.n_tail / ref->fit.n_tail);
    if (!(var > 0)) continue;
    r->z = (r->fit.tau - ref->fit.tau) / std::sqrt(var);
    ++v.rungs;
    v.tau_low = std::min(v.tau_low, r->fit.tau);
    v.tau_high = std::max(v.tau_high, r->fit.tau);
    if (!(std::abs(r->z) <= v.max_abs_z)) {
      v.max_abs_z = std::abs(r->z);
      v.xmin_at_max = r->xmin;
    }
  }
  const char* name = to_string(m);
  if (!ref) {
    v.text = fmt::format("{}: no usable rung >= {:.6g} with >= {} tail points", name, xmin_ref,
                         o.verdict_min_tail);
  } else if (v.max_abs_z > o.drift_z) {
    v.verdict = Stability::drift;
    v.text = fmt::format(
        "{}: drift - tau = {:.3g} ± {:.2g} at xmin = {:.6g} but {:.1f} sigma away at xmin = "
        "{:.6g}; "
        "tau spans [{:.3g}, {:.3g}] over {} rungs",
        name, v.tau_ref, v.tau_ref_err, v.xmin_ref, v.max_abs_z, v.xmin_at_max, v.tau_low,
        v.tau_high, v.rungs);
  } else if (v.rungs >= 3) {
    v.verdict = Stability::plateau;
    v.text = fmt::format(
        "{}: plateau - tau = {:.3g} ± {:.2g} from xmin = {:.6g}, within {:.1f} sigma over {} rungs "
        "(tau in [{:.3g}, {:.3g}])",
        name, v.tau_ref, v.tau_ref_err, v.xmin_ref, v.max_abs_z, v.rungs, v.tau_low, v.tau_high);
  } else {
    v.text = fmt::format("{}: undecided - only {} rung(s) >= {:.6g} with >= {} tail points", name,
                         v.rungs, v.xmin_ref, o.verdict_min_tail);
  }
  return v;
}

std::string num(double v) { return detail::csv_number(v); }
std::string quoted(const std::string& s) { return detail::csv_quoted(s); }

}  // namespace

StabilityTable xmin_stability(const Sample& s, const std::string& dataset, double xmin_ref,
                              const StabilityOptions& o) {
  o.validate();
  StabilityTable t;
  t.dataset = dataset;
  t.discrete = s.lattice_unit > 0;
  t.unit = o.unit > 0   ? o.unit
           : t.discrete ? s.lattice_unit
                        : (s.distinct() ? s.value.front() : 1.0);
  if (s.distinct() == 0) return t;
  const double largest = s.value.back();
  const std::vector<double> ladder = o.xmins.empty() ? xmin_ladder(t.unit, largest) : o.xmins;
  for (std::size_t mi = 0; mi < o.models.size(); ++mi) {
    const Model m = o.models[mi];
    std::vector<StabilityRow*> mine;
    const std::size_t first = t.rows.size();
    for (double x : ladder) {
      if (tail_count(s, x) < static_cast<double>(o.min_tail) || !(x < largest)) break;
      StabilityRow r;
      r.model = m;
      r.xmin = x;
      r.fit = fit_model(s, m, x, largest);
      t.rows.push_back(r);
    }
    for (std::size_t i = first; i < t.rows.size(); ++i) mine.push_back(&t.rows[i]);
    t.verdicts.push_back(judge(mine, m, o.xmin_refs.empty() ? xmin_ref : o.xmin_refs[mi], o));
  }
  return t;
}

std::string stability_csv_header() {
  return "dataset,model,xmin,xmin_unit,tau,tau_err,n_tail,ks,z,status,in_verdict\n";
}

std::string stability_csv_rows(const StabilityTable& t) {
  std::string out;
  for (const auto& r : t.rows) {
    const bool ok = r.fit.usable();
    const StabilityVerdict* v = t.verdict(r.model);
    const bool in =
        ok && v && std::isfinite(v->xmin_ref) && (r.xmin == v->xmin_ref || std::isfinite(r.z));
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", quoted(t.dataset), to_string(r.model),
                       num(r.xmin), num(r.xmin / t.unit), ok ? num(r.fit.tau) : "",
                       ok ? num(r.fit.tau_err) : "", num(r.fit.n_tail), ok ? num(r.fit.ks) : "",
                       num(r.z), to_string(r.fit.status), in ? 1 : 0);
  }
  return out;
}

std::string stability_verdict_csv_header() {
  return "dataset,model,verdict,xmin_ref,tau_ref,tau_ref_err,max_abs_z,xmin_at_max,tau_low,"
         "tau_high,rungs,text\n";
}

std::string stability_verdict_csv_rows(const StabilityTable& t) {
  std::string out;
  for (const auto& v : t.verdicts)
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", quoted(t.dataset),
                       to_string(v.model), to_string(v.verdict), num(v.xmin_ref), num(v.tau_ref),
                       num(v.tau_ref_err), num(v.max_abs_z), num(v.xmin_at_max), num(v.tau_low),
                       num(v.tau_high), v.rungs, quoted(v.text));
  return out;
}

std::string stability_gnuplot_script(const StabilityTable& t, const std::string& output,
                                     const std::string& x_label) {
  std::string g = "# xmin-stability plot written by fragkit (fit/xmin_stability)\n";
  std::vector<Model> models;  // the models with at least one usable rung
  std::vector<const StabilityVerdict*> verdicts;
  for (const auto& v : t.verdicts)
    for (const auto& r : t.rows)
      if (r.model == v.model && r.fit.usable()) {
        models.push_back(v.model);
        verdicts.push_back(&v);
        break;
      }
  for (std::size_t k = 0; k < models.size(); ++k) {
    g += fmt::format("$m{} << EOD\n", k);
    // small horizontal offsets so that the error bars of the models do not hide each other
    const double shift = std::pow(1.04, static_cast<double>(k) - 0.5 * (models.size() - 1.0));
    for (const auto& r : t.rows)
      if (r.model == models[k] && r.fit.usable())
        g += fmt::format("{} {} {}\n", num(r.xmin / t.unit * shift), num(r.fit.tau),
                         num(r.fit.tau_err));
    g += "EOD\n";
  }
  std::string refs;  // each model's reference rung (where its verdict starts)
  for (std::size_t k = 0; k < models.size(); ++k) {
    const double shift = std::pow(1.04, static_cast<double>(k) - 0.5 * (models.size() - 1.0));
    if (std::isfinite(verdicts[k]->xmin_ref))
      refs += fmt::format("{} {}\n", num(verdicts[k]->xmin_ref / t.unit * shift),
                          num(verdicts[k]->tau_ref));
  }
  if (!refs.empty()) g += "$ref << EOD\n" + refs + "EOD\n";
  g += fmt::format("set terminal {} size 900,600 enhanced font ',12'\n", gnuplot_png_terminal());
  g += fmt::format("set output {}\n", shell_quote(output));
  g += "set logscale x\nset key outside right top\nset grid\n";
  g += fmt::format("set xlabel {}\nset ylabel 'tau (fit from x_{{min}} up)'\n",
                   shell_quote(x_label));
  g += fmt::format("set title {} noenhanced\n",
                   shell_quote(t.dataset + ": tau against a fixed lower end"));
  g += "plot ";
  for (std::size_t k = 0; k < models.size(); ++k) {
    const StabilityVerdict& v = *verdicts[k];
    g += fmt::format("{}$m{} using 1:2:3 with yerrorlines pt {} title {}", k ? ", \\\n     " : "",
                     k, 5 + 2 * k,
                     shell_quote(fmt::format("{} ({})", to_string(v.model), to_string(v.verdict))));
  }
  if (!refs.empty())
    g += ", \\\n     $ref using 1:2 with points pt 6 ps 2.5 lc rgb 'black' title 'reference "
         "x_{min}'";
  g += "\nset output\n";
  return g;
}

std::vector<std::filesystem::path> plot_xmin_stability(const StabilityTable& t,
                                                       const std::filesystem::path& dir,
                                                       const std::string& stem,
                                                       const std::string& x_label,
                                                       const std::string& who) {
  const bool any = std::any_of(t.rows.begin(), t.rows.end(),
                               [](const StabilityRow& r) { return r.fit.usable(); });
  if (!any) return {};  // nothing to draw (gnuplot refuses a plot without points)
  return write_and_run_gnuplot(
      dir, stem + ".gp",
      [&](const PlotTarget& target) {
        return stability_gnuplot_script(t, target(stem + ".png"), x_label);
      },
      who);
}

}  // namespace fragkit::fit
