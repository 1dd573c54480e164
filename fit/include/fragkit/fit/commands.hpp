// The `fragfit` subcommands as library calls (the program only parses its command line),
// so that tests drive exactly what users run.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fragkit/fit/generate.hpp"
#include "fragkit/fit/pipeline.hpp"

namespace fragkit::fit {

/// `fragfit fit FILE...`.
struct FitCommand {
  std::vector<std::filesystem::path> files;  ///< fragment tables (HDF5, CSV or text)
  FitOptions options;                        ///< detection_limit is taken from each table
  std::filesystem::path csv;                 ///< CSV output (empty = none)
  std::filesystem::path plot;                ///< PNG/SVG plot (empty = none)
  bool pool = false;                         ///< also fit one tau shared by all tables
  /// Fit the particle counts k = n_particles of simulation tables (discrete estimators)
  /// instead of mass_rel; a table without n_particles is refused, naming it.
  bool particles = false;
  double kmin_floor = 2;  ///< [particles] smallest xmin the scan may pick (particles only; >= 1)
};
/// Reads each table (fits mass_rel, xmin never below detection_limit_rel(); or k with
/// xmin >= kmin_floor), fits it and returns the report printed on stdout. Throws
/// fragkit::Error for bad files or options.
std::string run_fit(const FitCommand& c, std::vector<DatasetFit>* fits = nullptr);

/// `fragfit compare A B ... --out DIR`.
struct CompareCommand {
  std::vector<std::filesystem::path> files;  ///< at least two tables
  FitOptions options;                        ///< the identical pipeline for each
  /// gets compare.md, compare.csv, compare_pairs.csv, compare.png, compare.svg
  std::filesystem::path out_dir;
};
/// z-test of two exponents: z = (t1 - t2) / sqrt(e1^2 + e2^2), p = erfc(|z| / sqrt 2).
struct ExponentDifference {
  std::string a, b;  ///< dataset names
  double diff = 0, err = 0, z = 0, p = 1;
};
ExponentDifference exponent_difference(const DatasetFit& a, const DatasetFit& b);
/// Runs the comparison and returns the Markdown it wrote (also printed by fragfit).
std::string run_compare(const CompareCommand& c, std::vector<DatasetFit>* fits = nullptr);

/// `fragfit generate`: writes a sample with known parameters as a fragment table (.h5, .csv,
/// or text for any other extension); mass = mass_rel = the values, m0 = 1.
void run_generate(const GeneratorSpec& spec, const std::filesystem::path& out);

}  // namespace fragkit::fit
