#include "fragkit/gnuplot.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"

namespace fragkit {

bool gnuplot_available() {
  static const bool ok = std::system("command -v gnuplot > /dev/null 2>&1") == 0;
  return ok;
}

std::string gnuplot_png_terminal() {
  static const bool cairo =
      gnuplot_available() && std::system("gnuplot -e 'set terminal' 2>&1 | grep -qw pngcairo") == 0;
  return cairo ? "pngcairo" : "png";
}

std::string shell_quote(std::string_view s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void run_gnuplot(const std::filesystem::path& script, std::string_view who,
                 const std::filesystem::path& target, const std::vector<std::string>& definitions) {
  if (!gnuplot_available())
    throw Error::output(
        who, target,
        "gnuplot was not found on PATH (install it, e.g. `apt-get install gnuplot-nox`); the data "
        "and the script " +
            script.string() + " were kept");
  const std::filesystem::path abs = std::filesystem::absolute(script);
  const std::filesystem::path dir = abs.parent_path();
  const std::string log = abs.string() + ".log";
  // appended piece by piece: "literal" + std::string&& trips GCC 12's false -Wrestrict (PR 105329)
  std::string cmd = "cd ";
  cmd += shell_quote(dir.string());
  cmd += " && gnuplot";
  for (const auto& d : definitions) {
    cmd += " -e ";
    cmd += shell_quote(d);
  }
  cmd += " ";
  cmd += shell_quote(abs.filename().string());
  cmd += " > /dev/null 2> ";
  cmd += shell_quote(log);
  const int rc = std::system(cmd.c_str());
  std::string text;
  {
    std::ifstream f(log);
    text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  std::filesystem::remove(log);
  if (rc != 0)
    throw Error::output(who, target,
                        "gnuplot failed on " + abs.string() + ": " + text.substr(0, 2000));
}

std::vector<std::filesystem::path> write_and_run_gnuplot(
    const std::filesystem::path& dir, const std::string& script_name,
    const std::function<std::string(const PlotTarget&)>& build, std::string_view who) {
  std::vector<std::filesystem::path> outputs;
  const std::string saved = build([&](const std::string& name) {
    outputs.push_back(dir / name);
    return outputs.back().string();
  });
  if (outputs.empty())
    throw Error::output(who, dir / script_name, "the gnuplot script names no output file");
  std::vector<std::unique_ptr<AtomicOutput>> temps;
  const std::string run = build([&](const std::string& name) {
    temps.push_back(std::make_unique<AtomicOutput>(dir / name));
    return std::filesystem::absolute(temps.back()->temp_path()).string();  // gnuplot runs in dir
  });
  write_file_atomically(dir / script_name, saved, who);
  AtomicOutput run_script(dir / script_name);
  write_file_atomically(run_script.temp_path(), run, who);
  run_gnuplot(run_script.temp_path(), who, outputs.front());
  std::vector<std::filesystem::path> files{dir / script_name};
  for (auto& t : temps) {
    t->commit();
    files.push_back(t->final_path());
  }
  return files;
}

}  // namespace fragkit
