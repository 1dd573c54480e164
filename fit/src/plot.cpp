#include "fragkit/fit/plot.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/gnuplot.hpp"

namespace fragkit::fit {

PlotResult plot_distributions(const std::vector<DatasetFit>& fits,
                              const std::filesystem::path& image, const std::string& x_label) {
  PlotResult r;
  std::string ext = image.extension().string();
  if (ext != ".png" && ext != ".svg")
    throw Error::parameter("plot", "image", image.string(), "a file name ending in .png or .svg");
  std::filesystem::path dat = image, gp = image;
  dat.replace_extension(ext + ".dat");
  gp.replace_extension(ext + ".gp");
  {
    AtomicOutput out(dat);
    std::ofstream f(out.temp_path());
    for (const auto& d : fits) {
      f << "# " << d.dataset << ": binned F(m): m count F\n";
      for (std::size_t k = 0; k < d.binned.center.size(); ++k)
        if (d.binned.count[k] > 0)
          f << fmt::format("{:.10g} {} {:.10g}\n", d.binned.center[k], d.binned.count[k],
                           d.binned.density[k]);
      f << "\n\n# " << d.dataset << ": fitted model (n_tail/n) f(m): m F\n";
      if (const ModelFit* c = d.chosen_fit()) {
        double lo = c->xmin, hi = std::isfinite(c->xmax) ? c->xmax
                                  : d.binned.hi.empty()  ? lo * 10
                                                         : d.binned.hi.back();
        double scale = c->n_tail / d.n / (c->discrete ? d.lattice_unit : 1.0);
        for (int i = 0; i <= 100; ++i) {
          double x = lo * std::pow(hi / lo, i / 100.0);
          f << fmt::format("{:.10g} {:.10g}\n", x, scale * std::exp(c->log_density(x)));
        }
      } else {
        f << "nan nan\n";
      }
      f << "\n\n";
    }
    if (!f) throw Error::output("plot", dat, "write failed");
    f.close();
    out.commit();
  }
  std::string term =
      ext == ".svg" ? "svg size 800,600 dynamic" : gnuplot_png_terminal() + " size 1000,750";
  AtomicOutput img(image);
  {
    AtomicOutput out(gp);
    std::ofstream f(out.temp_path());
    f << "# Made by fragfit: F(m) on log bins (points) and the chosen model (lines).\n";
    f << "set terminal " << term << "\n";
    f << "if (!exists('outfile')) outfile = " << shell_quote(image.filename().string()) << "\n";
    f << "set output outfile\n";
    f << "set logscale xy\nset format xy '10^{%T}'\nset xlabel " << shell_quote(x_label)
      << "\nset ylabel 'F(m)'\nset key top right\n";
    f << "set grid\nplot ";
    bool first = true;
    for (std::size_t i = 0; i < fits.size(); ++i) {
      const auto& d = fits[i];
      bool has_points = false;
      for (double c : d.binned.count) has_points |= c > 0;
      if (!has_points) continue;  // an unusable table (e.g. n < 10) has nothing to draw
      std::string label = d.dataset;
      for (auto& ch : label)
        if (ch == '_') ch = ' ';
      if (!first) f << ", \\\n     ";
      first = false;
      f << fmt::format("'{}' index {} using 1:3 with points pt {} lc {} title '{}'",
                       dat.filename().string(), 2 * i, 7 + 2 * (i % 3), i + 1, label);
      if (const ModelFit* c = d.chosen_fit())
        f << fmt::format(
            ", \\\n     '{}' index {} using 1:2 with lines lw 2 lc {} title '{} {}: tau = {:.3g}'",
            dat.filename().string(), 2 * i + 1, i + 1, label, to_string(c->model), c->tau);
    }
    f << "\n";
    f.close();
    out.commit();
  }
  if (!gnuplot_available()) {
    r.message = fmt::format("gnuplot not found on PATH: {} not made; data in {}, script in {}",
                            image.string(), dat.string(), gp.string());
    return r;
  }
  try {
    run_gnuplot(gp, "plot", image,
                {"outfile='" + std::filesystem::absolute(img.temp_path()).string() + "'"});
  } catch (const Error& e) {
    r.message = e.what();
    return r;
  }
  if (!std::filesystem::exists(img.temp_path())) {
    r.message =
        fmt::format("gnuplot made no image from {}: {} not made", gp.string(), image.string());
    return r;
  }
  img.commit();
  r.ok = true;
  r.message =
      fmt::format("wrote {} (data {}, script {})", image.string(), dat.string(), gp.string());
  return r;
}

}  // namespace fragkit::fit
