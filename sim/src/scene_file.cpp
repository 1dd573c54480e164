#include "fragkit/sim/scene_file.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <charconv>
#include <fstream>
#include <sstream>

#include "fragkit/error.hpp"

namespace fragkit::sim {

namespace {

std::string allowed_keys(const std::string& section) {
  std::string s;
  for (const auto& k : scene_keys())
    if (k.section == section) s += (s.empty() ? "" : ", ") + k.name;
  return s;
}

std::string allowed_sections() {
  std::string s;
  for (const auto& n : scene_sections()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

const char* type_name(KeyType t) {
  switch (t) {
    case KeyType::real:
      return "a number";
    case KeyType::integer:
      return "an integer";
    case KeyType::boolean:
      return "true or false";
    case KeyType::text:
      return "a string";
    case KeyType::choice:
      return "a string";
  }
  return "?";
}

const char* toml_type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date or time";
  }
}

// The value of a TOML node for key k, or nullopt when its type does not fit.
std::optional<KeyValue> from_node(const SceneKey& k, const toml::node& n) {
  switch (k.type) {
    case KeyType::real:
      if (auto f = n.as_floating_point()) return KeyValue(f->get());
      if (auto i = n.as_integer()) return KeyValue(static_cast<double>(i->get()));
      return std::nullopt;
    case KeyType::integer:
      if (auto i = n.as_integer()) return KeyValue(i->get());
      return std::nullopt;
    case KeyType::boolean:
      if (auto b = n.as_boolean()) return KeyValue(b->get());
      return std::nullopt;
    case KeyType::text:
    case KeyType::choice:
      if (auto s = n.as_string()) return KeyValue(s->get());
      return std::nullopt;
  }
  return std::nullopt;
}

std::string where(const std::string& source, const toml::source_region& r) {
  return fmt::format("scene '{}', line {}", source, r.begin.line);
}

void set_checked(Scene& scene, const SceneKey& k, const KeyValue& v, const std::string& place) {
  if (const std::string broken = k.check(v); !broken.empty())
    throw Error(Error::Kind::parameter,
                fmt::format("{}: {}", place,
                            Error::parameter("Scene", k.full_name(), to_text(v), broken).what()));
  k.set(scene, v);
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw Error::bad_file("scene", source,
                          fmt::format("line {}, column {}: {}", e.source().begin.line,
                                      e.source().begin.column, e.description()));
  }
  Scene scene;
  for (auto&& [name, node] : root) {
    const std::string sec(name.str());
    if (!node.is_table()) {
      const SceneKey* k = find_scene_key(sec);
      if (!k || !k->section.empty())
        throw Error(
            Error::Kind::parameter,
            fmt::format("{}: unknown top-level key '{}'; allowed: name and the sections [{}]",
                        where(source, node.source()), sec, allowed_sections()));
      auto v = from_node(*k, node);
      if (!v)
        throw Error(Error::Kind::parameter,
                    fmt::format("{}: {} must be {}, found {}", where(source, node.source()), sec,
                                type_name(k->type), toml_type_name(node)));
      set_checked(scene, *k, *v, where(source, node.source()));
      continue;
    }
    bool known = false;
    for (const auto& s : scene_sections()) known = known || s == sec;
    if (!known)
      throw Error(Error::Kind::parameter,
                  fmt::format("{}: unknown section [{}]; allowed sections: {}",
                              where(source, node.source()), sec, allowed_sections()));
    for (auto&& [kname, value] : *node.as_table()) {
      const std::string full = sec + "." + std::string(kname.str());
      const SceneKey* k = find_scene_key(full);
      if (!k)
        throw Error(Error::Kind::parameter,
                    fmt::format("{}: unknown key {}; allowed keys in [{}]: {}",
                                where(source, value.source()), full, sec, allowed_keys(sec)));
      auto v = from_node(*k, value);
      if (!v)
        throw Error(Error::Kind::parameter,
                    fmt::format("{}: {} must be {}, found {}", where(source, value.source()), full,
                                type_name(k->type), toml_type_name(value)));
      set_checked(scene, *k, *v, where(source, value.source()));
    }
  }
  try {
    scene.validate();
  } catch (const Error& e) {
    throw Error(e.kind(), fmt::format("scene '{}': {}", source, e.what()));
  }
  return scene;
}

Scene read_scene_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in || std::filesystem::is_directory(path))
    throw Error::missing_file("scene", path, "scene TOML file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), path.string());
}

void apply_override(Scene& scene, std::string_view a) {
  const std::string place = fmt::format("--set '{}'", a);
  const auto eq = a.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw Error(Error::Kind::parameter, place + ": expected section.key=value");
  std::string name(a.substr(0, eq));
  std::string text(a.substr(eq + 1));
  auto trim = [](std::string& s) {
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
  };
  trim(name);
  trim(text);
  const SceneKey* k = find_scene_key(name);
  if (!k) {
    const auto dot = name.find('.');
    const std::string sec = dot == std::string::npos ? "" : name.substr(0, dot);
    bool known = false;
    for (const auto& s : scene_sections()) known = known || s == sec;
    if (known)
      throw Error(Error::Kind::parameter,
                  fmt::format("{}: unknown key {}; allowed keys in [{}]: {}", place, name, sec,
                              allowed_keys(sec)));
    throw Error(Error::Kind::parameter,
                fmt::format("{}: unknown key {}; keys are section.key with sections {} (or name)",
                            place, name, allowed_sections()));
  }
  KeyValue v;
  bool ok = true;
  if (k->optional && text == "none") {
    v = std::monostate{};
  } else {
    switch (k->type) {
      case KeyType::real: {
        double d = 0;
        const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), d);
        ok = ec == std::errc() && p == text.data() + text.size() && !text.empty();
        v = d;
        break;
      }
      case KeyType::integer: {
        std::int64_t i = 0;
        const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), i);
        ok = ec == std::errc() && p == text.data() + text.size() && !text.empty();
        v = i;
        break;
      }
      case KeyType::boolean:
        ok = text == "true" || text == "false";
        v = text == "true";
        break;
      case KeyType::text:
      case KeyType::choice:
        if (text.size() >= 2 && (text.front() == '"' || text.front() == '\'') &&
            text.back() == text.front())
          text = text.substr(1, text.size() - 2);
        v = text;
        break;
    }
  }
  if (!ok)
    throw Error(Error::Kind::parameter,
                fmt::format("{}: {} must be {}{}, found '{}'", place, name, type_name(k->type),
                            k->optional ? " or none" : "", text));
  set_checked(scene, *k, v, place);
}

std::string scene_to_toml(const Scene& scene, bool with_docs) {
  std::string out = "# fragsim scene (SI units; see `fragsim scene --doc`)\n";
  auto value_text = [](const SceneKey& k, const KeyValue& v) {
    if (std::holds_alternative<std::string>(v)) {  // TOML basic string with escapes
      std::string q = "\"";
      for (char c : std::get<std::string>(v)) {
        if (c == '"' || c == '\\') q += '\\';
        q += c;
      }
      return q + "\"";
    }
    std::string s = to_text(v);
    if (k.type == KeyType::real && s.find_first_of(".eni") == std::string::npos) s += ".0";
    return s;
  };
  auto line = [&](const SceneKey& k) {
    const KeyValue v = k.get(scene);
    std::string l = std::holds_alternative<std::monostate>(v) ? "# " + k.name + " =   (absent)"
                                                              : k.name + " = " + value_text(k, v);
    if (with_docs) {
      l.resize(std::max<std::size_t>(l.size(), 34), ' ');
      l += " # " + (k.unit.empty() || k.unit == "1" ? "" : "[" + k.unit + "] ") + k.doc;
    }
    return l + "\n";
  };
  for (const auto& k : scene_keys())
    if (k.section.empty()) out += line(k);
  for (const auto& sec : scene_sections()) {
    out += "\n[" + sec + "]\n";
    for (const auto& k : scene_keys())
      if (k.section == sec) out += line(k);
  }
  return out;
}

std::string scene_documentation() {
  const Scene defaults;
  std::string out =
      fmt::format("{:<36} {:<8} {:<22} {}\n", "key", "type", "default", "rule / meaning");
  for (const auto& k : scene_keys()) {
    const char* t = k.type == KeyType::real      ? "real"
                    : k.type == KeyType::integer ? "integer"
                    : k.type == KeyType::boolean ? "bool"
                    : k.type == KeyType::text    ? "string"
                                                 : "choice";
    out += fmt::format("{:<36} {:<8} {:<22} {}\n{:<68} {}\n", k.full_name(), t,
                       to_text(k.get(defaults)), k.rule(), "", k.doc);
  }
  return out;
}

}  // namespace fragkit::sim
