// What the three programs share on the command line: CLI11 validators whose refusal names
// the option and the value as the user typed it ("--bootstrap: a count >= 0, not -3",
// "--model: banana not in {auto,powerlaw,...}"), with the allowed values in --help.
// For the programs only (target fragkit::cli, which brings CLI11); libraries never include it.
#pragma once

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <utility>
#include <vector>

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

}  // namespace fragkit::cli
