// gnuplot, the project's one plotting back end: is it there, which PNG terminal to use,
// and running a script with an error that names the plot. Every module's plots go
// through here (fit's F(m) plots, imaging's shape check, sim's series analyses).
#pragma once

#include <filesystem>
#include <functional>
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
void run_gnuplot(const std::filesystem::path& script, std::string_view who,
                 const std::filesystem::path& target,
                 const std::vector<std::string>& definitions = {});

/// Maps an output file name (e.g. "plot.png") to the path a script should write it to.
using PlotTarget = std::function<std::string(const std::string& name)>;

/// Writes a gnuplot script and the plots it makes into `dir`, nothing half-written:
/// `build(target)` returns the script text, calling `target(name)` for each output. The
/// script is saved as dir/script_name naming the final outputs (so a user can rerun it);
/// it is run with temporary names, and the outputs are renamed into place only after
/// gnuplot succeeded. Returns the script's path followed by the outputs' final paths.
/// Throws fragkit::Error (output) from `who` like run_gnuplot; then no output file exists
/// (temporaries removed) and the saved script stays for inspection.
std::vector<std::filesystem::path> write_and_run_gnuplot(
    const std::filesystem::path& dir, const std::string& script_name,
    const std::function<std::string(const PlotTarget&)>& build, std::string_view who);

/// `s` in single quotes for a POSIX shell or a gnuplot string ('' inside -> '\'').
std::string shell_quote(std::string_view s);

}  // namespace fragkit
