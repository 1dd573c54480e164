// Log-log plot of F(m) with the fitted models, through gnuplot (data + script files are
// written beside the image so the plot can be restyled by hand).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fragkit/fit/pipeline.hpp"

namespace fragkit::fit {

/// Outcome of plotting; a missing gnuplot is reported here, not thrown.
struct PlotResult {
  bool ok = false;
  std::string message;  ///< what was written, or why the image was not made
};

/// Writes <image>.dat and <image>.gp, then runs gnuplot to make `image` (.png: pngcairo,
/// or png when cairo is missing; .svg: svg). All files go through a temporary name.
/// Binned points F(m) per dataset and, for the chosen model, (n_tail/n) f(m) over its range.
/// x_label names the variable on the x axis (gnuplot enhanced text).
PlotResult plot_distributions(const std::vector<DatasetFit>& fits,
                              const std::filesystem::path& image,
                              const std::string& x_label = "m / m_0");

}  // namespace fragkit::fit
