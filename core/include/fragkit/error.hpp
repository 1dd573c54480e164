// fragkit's one error type. Libraries throw it (never exit); programs turn it into
// one line on stderr and a non-zero exit code.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fragkit {

/// An error that a user can act on. what() starts with the component and names the
/// file, dataset, key or value, what was expected and what was found.
class Error : public std::runtime_error {
 public:
  /// Broad class of the error; programs may map kinds to exit codes.
  enum class Kind {
    input_file,  ///< a file is missing, unreadable or malformed
    parameter,   ///< a parameter or configuration key is unknown or out of range
    data,        ///< the data cannot be used (empty sample, NaN, negative mass, ...)
    numerical,   ///< a computation became unstable (NaN, blow-up) and was stopped
    output,      ///< an output could not be written
  };

  Error(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const noexcept { return kind_; }

  /// "<component>: cannot open '<path>' (<what>): file does not exist" and similar.
  static Error missing_file(std::string_view component, const std::filesystem::path& path,
                            std::string_view what);
  /// "<component>: '<path>': <detail>" for a file that exists but cannot be used.
  static Error bad_file(std::string_view component, const std::filesystem::path& path,
                        std::string_view detail);
  /// Ceres style: "<Struct>::<field> = <value>. Violated constraint: <rule>".
  static Error parameter(std::string_view owner, std::string_view field, std::string_view value,
                         std::string_view rule);
  /// Convenience overload formatting a double value with full precision.
  static Error parameter(std::string_view owner, std::string_view field, double value,
                         std::string_view rule);
  /// "<component>: <detail>" for data that cannot be used.
  static Error data(std::string_view component, std::string_view detail);
  /// "<component>: <detail>" for a computation stopped because it became unstable.
  static Error numerical(std::string_view component, std::string_view detail);
  /// "<component>: cannot write '<path>': <detail>".
  static Error output(std::string_view component, const std::filesystem::path& path,
                      std::string_view detail);

 private:
  Kind kind_;
};

}  // namespace fragkit
