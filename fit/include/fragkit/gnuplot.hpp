// gnuplot, the project's one plotting back end: is it there, which PNG terminal to use,
// and running a script with an error that names the plot. Every module's plots go
// through here (fit's F(m) plots, imaging's shape check, sim's series analyses).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace fragkit {

/// True when `gnuplot` is on PATH (checked once per process).
bool gnuplot_available();

/// "pngcairo" when this gnuplot has the cairo terminal, else "png" (checked once).
std::string gnuplot_png_terminal();

/// Runs gnuplot on `script` in the script's folder (so relative data file names work),
/// each of `definitions` passed first as `-e` (e.g. "outfile='x.png'"). Throws
/// fragkit::Error (output) from `who`, naming `target` (the plot the caller wanted),
/// when gnuplot is missing or exits non-zero; the message carries gnuplot's stderr.
void run_gnuplot(const std::filesystem::path& script, std::string_view who, const std::filesystem::path& target,
                 const std::vector<std::string>& definitions = {});

/// `s` in single quotes for a POSIX shell or a gnuplot string ('' inside -> '\'').
std::string shell_quote(std::string_view s);

}  // namespace fragkit
