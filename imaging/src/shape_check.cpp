#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/gnuplot.hpp"
#include "fragkit/imaging/batch.hpp"

namespace fragkit::imaging {

std::vector<ShapeBin> shape_check(const FragmentTable& table, int bins_per_decade) {
  if (bins_per_decade < 1)
    throw Error::parameter("shape_check", "bins_per_decade", std::to_string(bins_per_decade),
                           ">= 1");
  if (table.sqrt_I1_I2.size() != table.size())
    throw Error::data("imaging", "shape check needs the sqrt_I1_I2 column (an imaging table)");
  std::map<long, std::vector<double>> bins;
  for (std::size_t i = 0; i < table.size(); ++i)
    bins[static_cast<long>(std::floor(std::log10(table.mass_rel[i]) * bins_per_decade))].push_back(
        table.sqrt_I1_I2[i]);
  std::vector<ShapeBin> out;
  for (const auto& [b, v] : bins) {
    ShapeBin s;
    s.mass_rel_lo = std::pow(10.0, double(b) / bins_per_decade);
    s.mass_rel_hi = std::pow(10.0, double(b + 1) / bins_per_decade);
    s.count = v.size();
    for (double x : v) s.mean += x / double(v.size());
    for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
    s.sd = v.size() > 1 ? std::sqrt(s.sd / double(v.size() - 1)) : 0.0;
    out.push_back(s);
  }
  return out;
}

void write_shape_check_csv(const std::vector<ShapeBin>& bins, const std::filesystem::path& path) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path());
    f << "# shape check (paper Fig. 1 inset): sqrt(I1/I2) binned in m/m0\n";
    f << "mass_rel_lo,mass_rel_hi,count,mean,sd\n";
    for (const auto& b : bins)
      f << fmt::format("{:.9g},{:.9g},{},{:.6f},{:.6f}\n", b.mass_rel_lo, b.mass_rel_hi, b.count,
                       b.mean, b.sd);
    if (!f) throw Error::output("imaging", path, "write failed");
  }
  out.commit();
}

void plot_shape_check(const FragmentTable& table, const std::vector<ShapeBin>& bins,
                      const std::filesystem::path& png_path) {
  AtomicOutput out(png_path);
  const std::filesystem::path data = out.temp_path().string() + ".dat";
  const std::filesystem::path script = out.temp_path().string() + ".gp";
  {
    std::ofstream d(data);
    for (std::size_t i = 0; i < table.size(); ++i)
      d << fmt::format("{:.9g} {:.6f}\n", table.mass_rel[i], table.sqrt_I1_I2[i]);
    d << "\n\n";
    for (const auto& b : bins)
      d << fmt::format("{:.9g} {:.6f} {:.6f}\n", std::sqrt(b.mass_rel_lo * b.mass_rel_hi), b.mean,
                       b.sd);
    std::ofstream g(script);
    g << "set terminal " << gnuplot_png_terminal() << " size 800,560\n"
      << "set output '" << std::filesystem::absolute(out.temp_path()).string() << "'\n"
      << "set logscale x\nset format x '10^{%L}'\nset xlabel 'm/m_0'\nset ylabel 'sqrt(I_1/I_2)'\n"
      << "set yrange [0.9:*]\nset key top right\n"
      << "plot '" << std::filesystem::absolute(data).string()
      << "' index 0 using 1:2 with points pt 7 ps 0.4 lc rgb '#999999' title 'fragments', \\\n"
      << "     '' index 1 using 1:2:3 with yerrorlines lw 2 lc rgb '#cc0000' title 'bin mean +- "
         "sd'\n";
  }
  try {
    run_gnuplot(script, "imaging", png_path);
  } catch (...) {
    std::filesystem::remove(data);
    std::filesystem::remove(script);
    throw;
  }
  std::filesystem::remove(data);
  std::filesystem::remove(script);
  if (!std::filesystem::exists(out.temp_path()))
    throw Error::output("imaging", png_path, "gnuplot made no image from its script");
  out.commit();
}

}  // namespace fragkit::imaging
