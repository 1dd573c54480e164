#include "fragkit/studies/scan_check.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fit/commands.hpp"
#include "fragkit/fit/model.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/gnuplot.hpp"

namespace fragkit::studies {

namespace {

constexpr const char* kWho = "fragsim scan-check";

struct Truth {
  std::map<std::string, std::string> attrs;
  std::vector<std::string> run;
  std::vector<double> x, y, mass, area, sqrt_i;
  std::vector<std::int64_t> id, page, sample, n_particles, touching;
  std::size_t size() const { return id.size(); }
  double attr(const std::string& key, const std::filesystem::path& path) const {
    const auto it = attrs.find(key);
    if (it == attrs.end()) throw Error::bad_file(kWho, path, fmt::format("no '# {}:' line", key));
    try {
      return std::stod(it->second);
    } catch (const std::exception&) {
      throw Error::bad_file(kWho, path, fmt::format("'# {}: {}' is not a number", key, it->second));
    }
  }
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(s);
  while (std::getline(is, cell, ',')) out.push_back(cell);
  if (!s.empty() && s.back() == ',') out.emplace_back();
  return out;
}

Truth read_truth(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in)
    throw Error::missing_file(kWho, path, "truth table of a virtual scan (fragsim scan --out DIR)");
  Truth t;
  std::string line;
  std::map<std::string, std::size_t> col;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    if (line[0] == '#') {
      const auto colon = line.find(':');
      if (colon == std::string::npos) continue;
      auto key = line.substr(1, colon - 1), value = line.substr(colon + 1);
      key.erase(0, key.find_first_not_of(' '));
      value.erase(0, value.find_first_not_of(' '));
      t.attrs[key] = value;
      continue;
    }
    const auto cells = split(line);
    if (col.empty()) {
      for (std::size_t c = 0; c < cells.size(); ++c) col[cells[c]] = c;
      for (const char* need : {"id", "run", "sample", "page", "x_px", "y_px", "mass", "n_particles",
                               "area_true_px", "sqrt_I1_I2", "touching"})
        if (!col.count(need))
          throw Error::bad_file(kWho, path, fmt::format("no column '{}' in the header", need));
      continue;
    }
    if (cells.size() != col.size())
      throw Error::bad_file(
          kWho, path,
          fmt::format("line {}: {} fields, the header has {}", lineno, cells.size(), col.size()));
    auto num = [&](const char* name) {
      const std::string& s = cells[col[name]];
      try {
        return std::stod(s);
      } catch (const std::exception&) {
        throw Error::bad_file(
            kWho, path, fmt::format("line {}, column '{}': '{}' is not a number", lineno, name, s));
      }
    };
    t.id.push_back(static_cast<std::int64_t>(num("id")));
    t.run.push_back(cells[col["run"]]);
    t.sample.push_back(static_cast<std::int64_t>(num("sample")));
    t.page.push_back(static_cast<std::int64_t>(num("page")));
    t.x.push_back(num("x_px"));
    t.y.push_back(num("y_px"));
    t.mass.push_back(num("mass"));
    t.n_particles.push_back(static_cast<std::int64_t>(num("n_particles")));
    t.area.push_back(num("area_true_px"));
    t.sqrt_i.push_back(num("sqrt_I1_I2"));
    t.touching.push_back(static_cast<std::int64_t>(num("touching")));
  }
  if (t.size() == 0) throw Error::bad_file(kWho, path, "no fragments");
  return t;
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  f.n = x.size();
  if (f.n < 3) return f;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < f.n; ++i) mx += x[i], my += y[i];
  mx /= double(f.n), my /= double(f.n);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < f.n; ++i)
    sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my);
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double ss = 0;
  for (std::size_t i = 0; i < f.n; ++i) {
    const double r = y[i] - f.intercept - f.slope * x[i];
    ss += r * r;
  }
  f.slope_err = std::sqrt(ss / double(f.n - 2) / sxx);
  return f;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

std::filesystem::path find_fragscan(const std::filesystem::path& given) {
  if (!given.empty()) {
    if (!std::filesystem::exists(given))
      throw Error::missing_file(kWho, given, "fragscan program (--fragscan)");
    return given;
  }
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const char* rel :
         {"fragscan", "../imaging/fragscan", "../apps/fragscan", "../bin/fragscan"}) {
      const auto p = self.parent_path() / rel;
      if (std::filesystem::exists(p)) return std::filesystem::weakly_canonical(p);
    }
  if (const char* path = std::getenv("PATH")) {
    std::istringstream is(path);
    std::string dir;
    while (std::getline(is, dir, ':'))
      if (!dir.empty() && ::access((std::filesystem::path(dir) / "fragscan").c_str(), X_OK) == 0)
        return std::filesystem::path(dir) / "fragscan";
  }
  throw Error::parameter(
      kWho, "--fragscan", "(not found)",
      "the fragscan program (build with FRAGKIT_WITH_IMAGING=ON, or give --fragscan PATH, "
      "or --scanned TABLE from an earlier fragscan run)");
}

}  // namespace

void ScanCheckParams::validate() const {
  if (scan_dir.empty())
    throw Error::parameter(kWho, "SCAN_DIR", "(none)", "the folder written by fragsim scan");
  if (out_dir.empty()) throw Error::parameter(kWho, "--out", "(none)", "an output folder");
  if (min_area_px < 1) throw Error::parameter(kWho, "--min-area", double(min_area_px), ">= 1 px");
}

namespace {

// 1. fragscan on the pages, calibrated to the mass on the pages (the powder fell through);
// returns the scanned table's path (p.scanned when given).
std::filesystem::path run_fragscan(const ScanCheckParams& p, const Truth& t, std::int64_t pages,
                                   double m0, ScanCheckReport& rep) {
  double drawn_mass = 0;
  for (double m : t.mass) drawn_mass += m;
  std::filesystem::path scanned = p.scanned;
  if (scanned.empty()) {
    std::vector<std::filesystem::path> files;
    for (std::int64_t k = 1; k <= pages; ++k) {
      bool found = false;
      for (const char* ext : {"png", "tif"}) {
        const auto f = p.scan_dir / fmt::format("page_{:03d}.{}", k, ext);
        if (std::filesystem::exists(f)) files.push_back(f), found = true;
      }
      if (!found)
        throw Error::missing_file(kWho, p.scan_dir / fmt::format("page_{:03d}.png", k),
                                  "page of the scan");
    }
    scanned = p.out_dir / "scanned.h5";
    std::string cmd = shell_quote(find_fragscan(p.fragscan).string());
    for (const auto& f : files) cmd += " " + shell_quote(f.string());
    cmd += fmt::format(
        " --sample-mass {:.17g} --m0 {:.17g} --min-area {} --threshold {} --quiet --out {} "
        "--summary {}",
        drawn_mass, m0, p.min_area_px, shell_quote(p.threshold), shell_quote(scanned.string()),
        shell_quote((p.out_dir / "scanned_summary.csv").string()));
    if (std::system(cmd.c_str()) != 0)
      throw Error::output(kWho, scanned, "fragscan failed: " + cmd);
    rep.files.push_back(scanned);
  }
  return scanned;
}

// 2. match: each truth fragment to the nearest scanned centroid on its page (-1: none); owners:
// the truth fragments matched to each scanned one.
struct Matching {
  std::vector<std::int64_t> match;
  std::vector<std::vector<std::size_t>> owners;
};
Matching match_fragments(const Truth& t, const FragmentTable& s) {
  std::vector<std::int64_t> match(t.size(), -1);
  std::vector<std::vector<std::size_t>> owners(s.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < s.size(); ++j) {
      if (s.sample[j] != t.page[i] - 1) continue;
      const double d = std::hypot(s.cx_px[j] - t.x[i], s.cy_px[j] - t.y[i]);
      if (d < best) best = d, match[i] = static_cast<std::int64_t>(j);
    }
    // a scanned fragment further than the fragment's own size is not it
    if (match[i] >= 0 && best > 2 + std::sqrt(t.area[i]) +
                                    (t.touching[i] >= 0 ? std::sqrt(t.area[t.touching[i]]) : 0))
      match[i] = -1;
    if (match[i] >= 0) owners[static_cast<std::size_t>(match[i])].push_back(i);
  }
  return {std::move(match), std::move(owners)};
}

// The matched fragments' mass and area statistics into rep; writes matched.csv.
void compare_matched(const ScanCheckParams& p, const Truth& t, const FragmentTable& s,
                     const Matching& mt, ScanCheckReport& rep) {
  const std::vector<std::int64_t>& match = mt.match;
  const std::vector<std::vector<std::size_t>>& owners = mt.owners;
  std::vector<double> lw, lwx, lm, ratio, aerr;
  double w32_scan = 0, w32_true = 0;
  double found_mass = 0;
  std::string rows =
      "id,run,page,n_particles,mass_true,mass_scan,area_true_px,area_scan_px,sqrt_I1_I2_true,"
      "sqrt_I1_I2_scan,status\n";
  for (std::size_t i = 0; i < t.size(); ++i) {
    std::string status = "missed";
    double ms = NAN, as = NAN, ss = NAN;
    if (match[i] >= 0) {
      const auto j = static_cast<std::size_t>(match[i]);
      found_mass += t.mass[i];
      if (owners[j].size() == 1) {
        status = "one_to_one";
        ++rep.one_to_one;
        ms = s.mass[j], as = double(s.area_px[j]),
        ss = s.sqrt_I1_I2.empty() ? NAN : s.sqrt_I1_I2[j];
        lw.push_back(std::log(as));
        lwx.push_back(std::log(t.area[i]));
        lm.push_back(std::log(t.mass[i]));
        ratio.push_back(ms / t.mass[i]);
        aerr.push_back(as / t.area[i] - 1);
        w32_scan += std::pow(as, 1.5), w32_true += std::pow(t.area[i], 1.5);
      } else {
        status = "merged";
        ++rep.merged;
      }
    } else {
      ++rep.missed;
    }
    rows += fmt::format("{},{},{},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.6g},{:.6g},{}\n", t.id[i],
                        t.run[i], t.page[i], t.n_particles[i], t.mass[i], ms, t.area[i], as,
                        t.sqrt_i[i], ss, status);
  }
  for (const auto& o : owners)
    if (o.empty()) ++rep.spurious;
  write_file_atomically(p.out_dir / "matched.csv", rows, kWho);
  rep.files.push_back(p.out_dir / "matched.csv");
  rep.recovered_mass_fraction = found_mass / rep.total_mass_kg;
  rep.w32_sum_ratio = w32_true > 0 ? w32_scan / w32_true : NAN;
  // ln m = ln k + 3/2 ln w if the fragments are isotropic (the letter's m ~ w^(3/2))
  rep.log_m_vs_log_w = fit_line(lw, lm);
  rep.log_m_vs_log_w_exact = fit_line(lwx, lm);
  {
    double ss = 0;
    for (double r : ratio) ss += std::log(r) * std::log(r);
    rep.scatter_rms = ratio.empty() ? NAN : std::sqrt(ss / double(ratio.size()));
    rep.scatter_p16 = percentile(ratio, 0.16);
    rep.scatter_p84 = percentile(ratio, 0.84);
    double ae = 0;
    for (double a : aerr) ae += a * a;
    rep.area_error_rms = aerr.empty() ? NAN : std::sqrt(ae / double(aerr.size()));
  }
}

// 3. the same pipeline on (a) the true 3D masses and (b) the w^(3/2) estimates; returns the
// side-by-side report, the exponents into rep.
std::string compare_fits(const ScanCheckParams& p, const Truth& t, const FragmentTable& s,
                         double m0, double pixel, ScanCheckReport& rep) {
  FragmentTable a;
  a.source = Source::simulation;
  a.m0 = m0;
  a.program = "fragsim scan-check";
  a.configuration = "true 3D masses of the fragments on the pages of " + p.scan_dir.string();
  double mmin = std::numeric_limits<double>::infinity();
  std::map<std::string, std::int64_t> ids;
  for (std::size_t i = 0; i < t.size(); ++i) {
    a.mass.push_back(t.mass[i]);
    a.mass_rel.push_back(t.mass[i] / m0);
    const auto [it, fresh] = ids.try_emplace(t.run[i], static_cast<std::int64_t>(ids.size()));
    if (fresh) a.sample_names.push_back(t.run[i]);
    a.sample.push_back(it->second);
    a.n_particles.push_back(t.n_particles[i]);
    a.area_m2.push_back(t.area[i] * pixel * pixel);
    a.sqrt_I1_I2.push_back(t.sqrt_i[i]);
    mmin = std::min(mmin, t.mass[i]);
  }
  a.detection_limit = std::max(mmin, s.detection_limit);
  const auto a_path = p.out_dir / "sim_true_3d.h5", b_path = p.out_dir / "sim_scanned_w32.h5";
  write_table_hdf5(a, a_path);
  FragmentTable b = s;
  b.m0 = m0;
  for (std::size_t i = 0; i < b.size(); ++i) b.mass_rel[i] = b.mass[i] / m0;
  write_table_hdf5(b, b_path);
  rep.files.push_back(a_path);
  rep.files.push_back(b_path);
  fit::CompareCommand cc;
  cc.files = p.others;  // e.g. real scans first, then the simulation's two views
  cc.files.push_back(a_path);
  cc.files.push_back(b_path);
  cc.options.bootstrap = p.bootstrap;
  cc.options.seed = p.seed;
  cc.out_dir = p.out_dir / "compare";
  std::vector<fit::DatasetFit> fits;
  const std::string compare_md = fit::run_compare(cc, &fits);
  if (fits.size() >= 2) {
    const std::size_t ia = fits.size() - 2, ib = fits.size() - 1;
    const auto* fa = fits[ia].chosen_fit();
    const auto* fb = fits[ib].chosen_fit();
    auto err = [](const fit::ModelFit* f) {
      return std::isfinite(f->boot_err) ? f->boot_err : f->tau_err;
    };
    if (fa)
      rep.tau_true = fa->tau, rep.tau_true_err = err(fa),
      rep.model_true = fit::to_string(fa->model);
    if (fb)
      rep.tau_scan = fb->tau, rep.tau_scan_err = err(fb),
      rep.model_scan = fit::to_string(fb->model);
    const auto d = fit::exponent_difference(fits[ib], fits[ia]);
    rep.tau_diff = d.diff, rep.tau_diff_err = d.err, rep.tau_diff_z = d.z, rep.tau_diff_p = d.p;
  }

  return compare_md;
}

// 4. the report's table.
std::string report_table(const ScanCheckParams& p, const ScanCheckReport& rep, std::int64_t pages,
                         double dpi, double pixel) {
  auto num = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.4g}", v) : std::string("-");
  };
  std::string md;
  md += "# The scanner step: true 3D masses against m ~ w^(3/2) of the same fragments\n\n";
  md += fmt::format("Scan: `{}` ({} pages, {:.0f} dpi, pixel {:.4g} m).\n\n", p.scan_dir.string(),
                    pages, dpi, pixel);
  md += "| quantity | value |\n|---|---|\n";
  md += fmt::format("| fragments drawn / found by fragscan | {} / {} |\n", rep.truth, rep.scanned);
  md += fmt::format(
      "| found one-to-one / merged (touching) / missed / spurious | {} / {} / {} / {} |\n",
      rep.one_to_one, rep.merged, rep.missed, rep.spurious);
  md += fmt::format("| powder (below one pixel, not drawn): mass share | {} |\n",
                    num(rep.powder_mass_fraction));
  md += fmt::format("| mass recovery (true mass of the fragments found / all) | {} |\n",
                    num(rep.recovered_mass_fraction));
  md += fmt::format(
      "| slope of ln m against ln w (scanned area; 3/2 if m ~ w^(3/2)) | {} +- {} (n = {}) |\n",
      num(rep.log_m_vs_log_w.slope), num(rep.log_m_vs_log_w.slope_err), rep.log_m_vs_log_w.n);
  md += fmt::format("| the same against the exact projected area | {} +- {} |\n",
                    num(rep.log_m_vs_log_w_exact.slope), num(rep.log_m_vs_log_w_exact.slope_err));
  md += fmt::format("| scatter of m_est / m_true: rms of ln, 16-84 % | {} , {} - {} |\n",
                    num(rep.scatter_rms), num(rep.scatter_p16), num(rep.scatter_p84));
  md += fmt::format("| scanned area / exact area - 1, rms | {} |\n", num(rep.area_error_rms));
  md += fmt::format("| sum of w^(3/2), scanned / exact areas (one-to-one) | {} |\n",
                    num(rep.w32_sum_ratio));
  md += fmt::format("| calibration k in m = k w^(3/2) / density (sphere 0.7523) | {} |\n",
                    num(rep.shape_factor));
  md += fmt::format("| mean sqrt(I1/I2): exact projections / scans | {} / {} |\n",
                    num(rep.shape_mean_true), num(rep.shape_mean_scan));
  md += fmt::format("| tau, true 3D masses ({}) | {} +- {} |\n", rep.model_true, num(rep.tau_true),
                    num(rep.tau_true_err));
  md += fmt::format("| tau, w^(3/2) estimates ({}) | {} +- {} |\n", rep.model_scan,
                    num(rep.tau_scan), num(rep.tau_scan_err));
  md += fmt::format("| tau difference scanned - true | {} +- {} (z = {}, p = {}) |\n\n",
                    num(rep.tau_diff), num(rep.tau_diff_err), num(rep.tau_diff_z),
                    num(rep.tau_diff_p));

  return md;
}

// The plots' data (shape.dat, scatter.dat) and check.png through gnuplot.
void write_plots(const ScanCheckParams& p, const Truth& t, const FragmentTable& s,
                 const Matching& mt, double m0, ScanCheckReport& rep) {
  const std::vector<std::int64_t>& match = mt.match;
  const std::vector<std::vector<std::size_t>>& owners = mt.owners;
  // the data the plots read, beside them
  std::string shape =
      "# mass_rel sqrt_I1_I2 (exact projection of the truth), then the scanned fragments\n";
  for (std::size_t i = 0; i < t.size(); ++i)
    shape += fmt::format("{:.8g} {:.6g}\n", t.mass[i] / m0, t.sqrt_i[i]);
  shape += "\n\n";
  for (std::size_t i = 0; i < s.size(); ++i)
    shape += fmt::format("{:.8g} {:.6g}\n", s.mass[i] / m0,
                         s.sqrt_I1_I2.empty() ? 1.0 : s.sqrt_I1_I2[i]);
  std::vector<std::string> other_names;
  for (const auto& o : p.others) {
    const FragmentTable ot = read_table(o);
    if (ot.sqrt_I1_I2.size() != ot.size()) continue;
    shape += "\n\n";
    for (std::size_t i = 0; i < ot.size(); ++i)
      shape += fmt::format("{:.8g} {:.6g}\n", ot.mass_rel[i], ot.sqrt_I1_I2[i]);
    other_names.push_back(o.stem().string());
  }
  write_file_atomically(p.out_dir / "shape.dat", shape, kWho);
  std::string sc = "# area_scan_px mass_true_rel mass_est_rel (one-to-one)\n";
  for (std::size_t i = 0; i < t.size(); ++i)
    if (match[i] >= 0 && owners[static_cast<std::size_t>(match[i])].size() == 1) {
      const auto j = static_cast<std::size_t>(match[i]);
      sc += fmt::format("{} {:.8g} {:.8g}\n", s.area_px[j], t.mass[i] / m0, s.mass[j] / m0);
    }
  write_file_atomically(p.out_dir / "scatter.dat", sc, kWho);
  const std::string term = gnuplot_png_terminal();
  const auto& lf = rep.log_m_vs_log_w;
  auto written = write_and_run_gnuplot(
      p.out_dir, "check.gp",
      [&](const PlotTarget& target) {
        std::string g;
        g += fmt::format("set terminal {} size 1400,600\nset output '{}'\n", term,
                         target("check.png"));
        g += "set multiplot layout 1,2\nset logscale xy\nset format x \"10^{%L}\"\nset format y "
             "\"10^{%L}\"\nset grid\nset key top left\n";
        g += "set title 'true mass against scanned area'\nset xlabel 'w [px]'\nset ylabel 'm / "
             "m0'\n";
        g +=
            fmt::format("f(x) = exp({:.10g}) * x**{:.10g} / {:.10g}\n", lf.intercept, lf.slope, m0);
        g += fmt::format(
            "plot 'scatter.dat' u 1:2 w p pt 7 ps 0.6 t 'true 3D mass', 'scatter.dat' u 1:3 w p "
            "pt 6 ps "
            "0.6 t 'w^{{3/2}} estimate', f(x) w l lw 2 t 'fit: slope {:.3f}'\n",
            lf.slope);
        g += "unset logscale y\nset format y '%g'\nset title 'shape check (the letter, Fig. 2 "
             "inset)'\nset xlabel 'm / m0'\n"
             "set ylabel 'sqrt(I1/I2)'\nset yrange [1:*]\n";
        g += "plot 'shape.dat' index 0 u 1:2 w p pt 7 ps 0.5 t 'exact projections', 'shape.dat' "
             "index 1 u 1:2 w p pt "
             "6 ps 0.6 t 'scanned'";
        for (std::size_t k = 0; k < other_names.size(); ++k)
          g += fmt::format(", 'shape.dat' index {} u 1:2 w p pt 4 ps 0.6 t '{}'", k + 2,
                           other_names[k]);
        g += "\n";
        g += "unset multiplot\n";
        return g;
      },
      kWho);
  for (const auto& w : written) rep.files.push_back(w);
}

// The same figures for scripts: one key,value a line.
std::string check_csv(const ScanCheckReport& rep) {
  std::string csv = "key,value\n";
  auto kv = [&](const char* k, double v) { csv += fmt::format("{},{:.10g}\n", k, v); };
  kv("fragments_drawn", double(rep.truth));
  kv("fragments_scanned", double(rep.scanned));
  kv("one_to_one", double(rep.one_to_one));
  kv("merged", double(rep.merged));
  kv("missed", double(rep.missed));
  kv("spurious", double(rep.spurious));
  kv("total_mass_kg", rep.total_mass_kg);
  kv("powder_mass_fraction", rep.powder_mass_fraction);
  kv("recovered_mass_fraction", rep.recovered_mass_fraction);
  kv("w32_sum_ratio", rep.w32_sum_ratio);
  kv("slope_log_m_log_w", rep.log_m_vs_log_w.slope);
  kv("slope_log_m_log_w_err", rep.log_m_vs_log_w.slope_err);
  kv("slope_log_m_log_w_exact", rep.log_m_vs_log_w_exact.slope);
  kv("slope_log_m_log_w_exact_err", rep.log_m_vs_log_w_exact.slope_err);
  kv("scatter_rms_ln", rep.scatter_rms);
  kv("scatter_p16", rep.scatter_p16);
  kv("scatter_p84", rep.scatter_p84);
  kv("area_error_rms", rep.area_error_rms);
  kv("shape_factor", rep.shape_factor);
  kv("shape_mean_true", rep.shape_mean_true);
  kv("shape_mean_scan", rep.shape_mean_scan);
  kv("tau_true", rep.tau_true);
  kv("tau_true_err", rep.tau_true_err);
  kv("tau_scan", rep.tau_scan);
  kv("tau_scan_err", rep.tau_scan_err);
  kv("tau_diff", rep.tau_diff);
  kv("tau_diff_err", rep.tau_diff_err);
  kv("tau_diff_z", rep.tau_diff_z);
  kv("tau_diff_p", rep.tau_diff_p);
  return csv;
}

}  // namespace

ScanCheckReport run_scan_check(const ScanCheckParams& p) {
  p.validate();
  fit::disable_gsl_abort();  // every GSL status is checked: a failed fit is a result, no abort
  const auto truth_path = p.scan_dir / "truth.csv";
  const Truth t = read_truth(truth_path);
  ScanCheckReport rep;
  rep.truth = t.size();
  const double m0 = t.attr("m0", truth_path), pixel = t.attr("pixel_size_m", truth_path);
  rep.total_mass_kg = t.attr("total_mass_kg", truth_path);
  rep.powder_mass_fraction = t.attr("powder_mass_fraction", truth_path);
  rep.density_kg_m3 = t.attrs.count("density_kg_m3") ? t.attr("density_kg_m3", truth_path) : 0.0;
  const auto pages = static_cast<std::int64_t>(t.attr("pages", truth_path));
  std::filesystem::create_directories(p.out_dir);

  const std::filesystem::path scanned = run_fragscan(p, t, pages, m0, rep);
  const FragmentTable s = read_table(scanned);
  rep.scanned = s.size();
  if (s.cx_px.size() != s.size() || s.area_px.size() != s.size())
    throw Error::bad_file(kWho, scanned, "not a fragscan table (no cx, cy, area_px)");
  rep.k_kg_m3 = 0;
  {
    double w32 = 0, m = 0;
    for (std::size_t i = 0; i < s.size(); ++i) w32 += std::pow(s.area_m2[i], 1.5), m += s.mass[i];
    rep.k_kg_m3 = m / w32;
  }
  if (rep.density_kg_m3 > 0) rep.shape_factor = rep.k_kg_m3 / rep.density_kg_m3;

  const Matching mt = match_fragments(t, s);
  compare_matched(p, t, s, mt, rep);
  for (double v : t.sqrt_i) rep.shape_mean_true += v / double(t.size());
  for (double v : s.sqrt_I1_I2) rep.shape_mean_scan += v / double(s.size());

  const std::string compare_md = compare_fits(p, t, s, m0, pixel, rep);

  std::string md = report_table(p, rep, pages, t.attr("dpi", truth_path), pixel);

  if (p.plots && gnuplot_available()) {
    write_plots(p, t, s, mt, m0, rep);
    md += "![true mass against scanned area; shape check](check.png)\n\n";
  }
  md += "## Side-by-side fit\n\n" + compare_md.substr(0, compare_md.find("\n![")) +
        "\n\n![F(m)](compare/compare.png)\n";
  rep.markdown = md;
  const std::string csv = check_csv(rep);
  write_file_atomically(p.out_dir / "check.csv", csv, kWho);
  rep.files.push_back(p.out_dir / "check.csv");
  write_file_atomically(p.out_dir / "check.md", md, kWho);
  rep.files.push_back(p.out_dir / "check.md");
  return rep;
}

}  // namespace fragkit::studies
