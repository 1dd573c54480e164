#include "fragkit/error.hpp"

#include <fmt/format.h>

#include <system_error>

namespace fragkit {

Error Error::missing_file(std::string_view component, const std::filesystem::path& path,
                          std::string_view what) {
  std::error_code ec;
  std::string why = "file does not exist";
  if (std::filesystem::is_directory(path, ec))
    why = "it is a directory, expected a file";
  else if (std::filesystem::exists(path, ec))
    why = "file exists but cannot be opened";
  return Error(Kind::input_file,
               fmt::format("{}: cannot open '{}' ({}): {}", component, path.string(), what, why));
}

Error Error::bad_file(std::string_view component, const std::filesystem::path& path,
                      std::string_view detail) {
  return Error(Kind::input_file, fmt::format("{}: '{}': {}", component, path.string(), detail));
}

Error Error::parameter(std::string_view owner, std::string_view field, std::string_view value,
                       std::string_view rule) {
  return Error(Kind::parameter,
               fmt::format("{}::{} = {}. Violated constraint: {}", owner, field, value, rule));
}

Error Error::parameter(std::string_view owner, std::string_view field, double value,
                       std::string_view rule) {
  return parameter(owner, field, fmt::format("{:.17g}", value), rule);
}

Error Error::data(std::string_view component, std::string_view detail) {
  return Error(Kind::data, fmt::format("{}: {}", component, detail));
}

Error Error::numerical(std::string_view component, std::string_view detail) {
  return Error(Kind::numerical, fmt::format("{}: {}", component, detail));
}

Error Error::output(std::string_view component, const std::filesystem::path& path,
                    std::string_view detail) {
  return Error(Kind::output,
               fmt::format("{}: cannot write '{}': {}", component, path.string(), detail));
}

}  // namespace fragkit
