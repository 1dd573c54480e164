// What the three programs share on the command line: CLI11 validators whose refusal names
// the option and the value as the user typed it ("--bootstrap: a count >= 0, not -3",
// "--model: banana not in {auto,powerlaw,...}"), with the allowed values in --help, and the
// one way a program ends main (run_app: one line on stderr, exit status 0, 1 or 2).
// For the programs only (target fragkit::cli, which brings CLI11); libraries never include it.
#pragma once

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fragkit/error.hpp"

namespace fragkit::cli {

/// Exactly one of `names`; refused as "<option>: <value> not in {a,b,c}", listed in --help.
inline CLI::IsMember one_of(std::vector<std::string> names) {
  return CLI::IsMember(std::move(names));
}

namespace detail {

// The whole text read as a finite number (leading blanks allowed, nothing after it).
inline bool read_number(const std::string& s, double& v) {
  const char* begin = s.c_str();
  char* end = nullptr;
  errno = 0;
  v = std::strtod(begin, &end);
  return end != begin && *end == '\0' && errno != ERANGE && std::isfinite(v);
}

}  // namespace detail

/// The numbers `ok` accepts; anything else (a word too) is refused as "<option>: <rule>, not
/// <typed>". `rule` says it in the user's words, e.g. "a mass fraction in (0, 1]".
inline CLI::Validator number_rule(std::function<bool(double)> ok, std::string rule) {
  return CLI::Validator(
      [ok = std::move(ok), rule](std::string& typed) {
        double v = 0.0;
        return detail::read_number(typed, v) && ok(v) ? std::string() : rule + ", not " + typed;
      },
      rule);
}

/// One of `words`, or a number `ok` accepts: "--xmin: auto or a value > 0, not -1".
inline CLI::Validator word_or_number(std::vector<std::string> words, std::function<bool(double)> ok,
                                     std::string rule) {
  return CLI::Validator(
      [words = std::move(words), ok = std::move(ok), rule](std::string& typed) {
        for (const auto& w : words)
          if (typed == w) return std::string();
        double v = 0.0;
        return detail::read_number(typed, v) && ok(v) ? std::string() : rule + ", not " + typed;
      },
      rule);
}

/// A whole number >= 0. Put it on every unsigned option: CLI11 alone reads "-3" as 2^64 - 3.
inline CLI::Validator count(std::string rule = "a count >= 0") {
  return number_rule([](double v) { return v >= 0.0 && v == std::floor(v); }, std::move(rule));
}

/// A whole number >= `least` (e.g. 1 for a number of threads or realizations).
inline CLI::Validator count_at_least(double least, std::string rule) {
  return number_rule([least](double v) { return v >= least && v == std::floor(v); },
                     std::move(rule));
}

/// A number > `bound`; `rule` says it in the user's words, e.g. "a resolution > 0 dpi".
inline CLI::Validator greater_than(double bound, std::string rule) {
  return number_rule([bound](double v) { return v > bound; }, std::move(rule));
}

/// A number >= `bound`.
inline CLI::Validator at_least(double bound, std::string rule) {
  return number_rule([bound](double v) { return v >= bound; }, std::move(rule));
}

/// A number in [lo, hi].
inline CLI::Validator in_range(double lo, double hi, std::string rule) {
  return number_rule([lo, hi](double v) { return v >= lo && v <= hi; }, std::move(rule));
}

/// Exit status of the programs: the work was done (or --help, --version printed).
inline constexpr int kExitOk = 0;
/// The work failed: an input file, the data, a computation or an output (fragkit::Error of any
/// kind but parameter, or any other exception).
inline constexpr int kExitFailure = 1;
/// The command was refused before any work: the command line (an unknown option, a missing
/// argument, a value not allowed) or a parameter or scene key (fragkit::Error, kind parameter).
inline constexpr int kExitUsage = 2;

namespace detail {

// "fragsim picture": the program and the subcommands given on the command line.
inline std::string command_path(const CLI::App& app, std::string_view program) {
  std::string path(program);
  for (const CLI::App* at = &app;;) {
    const auto subs = at->get_subcommands();
    if (subs.empty()) return path;
    at = subs.front();
    path += " " + at->get_name();
  }
}

// One line on stderr: `message` prefixed "<who>: " (or "<who> " before an option name),
// unless it names the program already.
inline void print_error(std::string_view program, const std::string& who,
                        const std::string& message) {
  std::string line = message;
  if (line.rfind(std::string(program), 0) != 0)
    line = who + (line.rfind("--", 0) == 0 ? " " : ": ") + line;
  for (char& c : line)
    if (c == '\n') c = ' ';
  std::fprintf(stderr, "%s\n", line.c_str());
}

}  // namespace detail

/// Parses the command line into `app` (running its subcommands' callbacks) and then `body`,
/// and ends main the one way all programs do: one line on stderr naming the program (and
/// subcommand) for an error, and the exit status kExitOk, kExitFailure or kExitUsage.
inline int run_app(CLI::App& app, int argc, char** argv, std::string_view program,
                   const std::function<void()>& body) {
  try {
    app.parse(argc, argv);
    if (body) body();
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success))
      return app.exit(e);  // --help, --version
    detail::print_error(program, detail::command_path(app, program), e.what());
    return kExitUsage;
  } catch (const Error& e) {
    detail::print_error(program, std::string(program), e.what());
    return e.kind() == Error::Kind::parameter ? kExitUsage : kExitFailure;
  } catch (const std::exception& e) {
    detail::print_error(program, std::string(program), e.what());
    return kExitFailure;
  }
}

}  // namespace fragkit::cli
