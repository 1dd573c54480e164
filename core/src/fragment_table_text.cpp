// CSV and plain-text fragment tables, so users can bring their own data.
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/version.hpp"

namespace fragkit {

namespace {

constexpr const char* kComponent = "fragment table";

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

std::optional<double> parse_double(std::string_view s) {
  std::string t = trim(s);
  if (t.empty()) return std::nullopt;
  double v = 0;
  const char* first = t.data();
  if (*first == '+') ++first;
  auto [p, ec] = std::from_chars(first, t.data() + t.size(), v);
  if (ec != std::errc() || p != t.data() + t.size()) {
    // from_chars does not accept "nan"/"inf" spelled in other cases; report them as not finite.
    return std::nullopt;
  }
  return v;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted) {
      out.push_back(trim(cur));
      cur.clear();
    } else
      cur += c;
  }
  out.push_back(trim(cur));
  return out;
}

struct Attributes {
  std::optional<double> m0, detection_limit;
  std::optional<std::string> source, program, version, configuration;
};

// "# key: value" lines; other comments are ignored.
void parse_attribute(const std::string& line, Attributes& a, const std::filesystem::path& path,
                     std::size_t lineno) {
  std::string body = trim(std::string_view(line).substr(1));
  auto colon = body.find(':');
  if (colon == std::string::npos) return;
  std::string key = trim(std::string_view(body).substr(0, colon));
  std::string value = trim(std::string_view(body).substr(colon + 1));
  auto number = [&](std::optional<double>& dst) {
    auto v = parse_double(value);
    if (!v)
      throw Error::bad_file(
          kComponent, path,
          fmt::format("line {}: '{}' = '{}': expected a number", lineno, key, value));
    dst = v;
  };
  if (key == "m0")
    number(a.m0);
  else if (key == "detection_limit")
    number(a.detection_limit);
  else if (key == "source")
    a.source = value;
  else if (key == "program")
    a.program = value;
  else if (key == "version")
    a.version = value;
  else if (key == "configuration") {
    std::string un;
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (value[i] == '\\' && i + 1 < value.size() && value[i + 1] == 'n') {
        un += '\n';
        ++i;
      } else
        un += value[i];
    }
    a.configuration = un;
  }
}

void apply_attributes(FragmentTable& t, const Attributes& a, const std::filesystem::path& path) {
  if (a.m0) t.m0 = *a.m0;
  if (a.detection_limit) t.detection_limit = *a.detection_limit;
  if (a.source) {
    if (*a.source == "experiment")
      t.source = Source::experiment;
    else if (*a.source == "simulation")
      t.source = Source::simulation;
    else if (*a.source == "user")
      t.source = Source::user;
    else
      throw Error::bad_file(
          kComponent, path,
          fmt::format("'source' = '{}': expected experiment, simulation or user", *a.source));
  }
  if (a.program) t.program = *a.program;
  if (a.version) t.version = *a.version;
  if (a.configuration) t.configuration = *a.configuration;
}

std::ifstream open_text(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error::missing_file(kComponent, path, "fragment table");
  std::ifstream in(path);
  if (!in) throw Error::missing_file(kComponent, path, "fragment table");
  return in;
}

// Fills mass from mass_rel (or the reverse) and checks they agree when both are given.
void complete_masses(FragmentTable& t, bool has_mass, bool has_rel,
                     const std::filesystem::path& path) {
  if (!has_mass && !has_rel)
    throw Error::bad_file(kComponent, path, "no 'mass' or 'mass_rel' column in the header line");
  if (!t.calibrated()) {  // m0 = nan: relative masses only
    if (!has_rel)
      throw Error::bad_file(kComponent, path,
                            "m0 = nan (masses not calibrated) needs a 'mass_rel' column");
    t.mass.assign(t.mass_rel.size(), std::numeric_limits<double>::quiet_NaN());
    return;
  }
  if (!has_mass) {
    t.mass.clear();
    for (double r : t.mass_rel) t.mass.push_back(r * t.m0);
    // Recompute so the invariant holds to round-off.
    for (std::size_t i = 0; i < t.mass.size(); ++i) t.mass_rel[i] = t.mass[i] / t.m0;
  } else if (!has_rel) {
    t.mass_rel.clear();
    for (double m : t.mass) t.mass_rel.push_back(m / t.m0);
  }
}

}  // namespace

FragmentTable read_table_text(const std::filesystem::path& path) {
  auto in = open_text(path);
  FragmentTable t;
  Attributes a;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::string s = trim(line);
    if (s.empty()) continue;
    if (s[0] == '#') {
      parse_attribute(s, a, path, lineno);
      continue;
    }
    auto v = parse_double(s);
    if (!v)
      throw Error::bad_file(kComponent, path,
                            fmt::format("line {}: '{}': expected one mass per line", lineno, s));
    if (!std::isfinite(*v) || *v <= 0)
      throw Error::bad_file(kComponent, path,
                            fmt::format("line {}: mass {} is not a finite mass > 0", lineno, *v));
    t.mass.push_back(*v);
  }
  apply_attributes(t, a, path);
  complete_masses(t, true, false, path);
  t.sample.assign(t.mass.size(), 0);
  t.validate(path.string());
  return t;
}

FragmentTable read_table_csv(const std::filesystem::path& path) {
  auto in = open_text(path);
  FragmentTable t;
  Attributes a;
  std::string line;
  std::size_t lineno = 0;
  std::vector<std::string> header;
  std::map<std::string, std::vector<double>> num;  // numeric columns by name
  std::vector<std::string> names;                  // image/run column
  int name_col = -1;
  while (std::getline(in, line)) {
    ++lineno;
    std::string s = trim(line);
    if (s.empty()) continue;
    if (s[0] == '#') {
      if (header.empty()) parse_attribute(s, a, path, lineno);
      continue;
    }
    auto cells = split_csv(s);
    if (header.empty()) {
      header = cells;
      for (std::size_t c = 0; c < header.size(); ++c)
        if (header[c] == "image" || header[c] == "run") name_col = static_cast<int>(c);
      continue;
    }
    if (cells.size() != header.size())
      throw Error::bad_file(kComponent, path,
                            fmt::format("line {}: {} fields, expected {} as in the header", lineno,
                                        cells.size(), header.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (static_cast<int>(c) == name_col) {
        names.push_back(cells[c]);
        continue;
      }
      auto v = parse_double(cells[c]);
      if (!v) {
        // Unknown text columns are allowed (users' own data); known columns must be numbers.
        static const char* known[] = {"mass",       "mass_rel",       "sample",      "label",
                                      "area_px",    "area_m2",        "cx",          "cy",
                                      "sqrt_I1_I2", "touches_border", "n_particles", "velocity_x",
                                      "velocity_y", "velocity_z",     "phi"};
        for (const char* k : known)
          if (header[c] == k)
            throw Error::bad_file(kComponent, path,
                                  fmt::format("line {}, column '{}': '{}' is not a number", lineno,
                                              header[c], cells[c]));
        continue;
      }
      num[header[c]].push_back(*v);
    }
  }
  if (header.empty()) throw Error::bad_file(kComponent, path, "no header line and no data");
  apply_attributes(t, a, path);
  auto take = [&](const char* name, std::vector<double>& dst) {
    auto it = num.find(name);
    if (it == num.end()) return false;
    dst = it->second;
    return true;
  };
  auto take_int = [&](const char* name, auto& dst) {
    auto it = num.find(name);
    if (it == num.end()) return false;
    for (std::size_t r = 0; r < it->second.size(); ++r) {
      double v = it->second[r];
      if (v != std::floor(v))
        throw Error::bad_file(kComponent, path,
                              fmt::format("column '{}' row {}: {} is not an integer", name, r, v));
      dst.push_back(static_cast<typename std::decay_t<decltype(dst)>::value_type>(v));
    }
    return true;
  };
  bool has_mass = take("mass", t.mass);
  bool has_rel = take("mass_rel", t.mass_rel);
  if (has_mass && has_rel && t.mass.size() != t.mass_rel.size())
    throw Error::bad_file(kComponent, path, "columns 'mass' and 'mass_rel' differ in length");
  for (std::size_t i = 0; i < t.mass.size() && t.calibrated(); ++i)
    if (!(std::isfinite(t.mass[i]) && t.mass[i] > 0))
      throw Error::bad_file(
          kComponent, path,
          fmt::format("column 'mass' row {}: {} is not a finite mass > 0", i, t.mass[i]));
  for (std::size_t i = 0; i < t.mass_rel.size(); ++i)
    if (!(std::isfinite(t.mass_rel[i]) && t.mass_rel[i] > 0))
      throw Error::bad_file(
          kComponent, path,
          fmt::format("column 'mass_rel' row {}: {} is not a finite value > 0", i, t.mass_rel[i]));
  complete_masses(t, has_mass, has_rel, path);
  if (!take_int("sample", t.sample)) {
    // Sample ids by first appearance of the image/run name, else all one sample.
    std::map<std::string, std::int64_t> ids;
    for (auto& n : names) {
      auto [it, fresh] = ids.try_emplace(n, static_cast<std::int64_t>(ids.size()));
      if (fresh) t.sample_names.push_back(n);
      t.sample.push_back(it->second);
    }
    if (names.empty()) t.sample.assign(t.mass.size(), 0);
  } else if (!names.empty()) {
    for (std::size_t r = 0; r < names.size() && r < t.sample.size(); ++r) {
      auto id = static_cast<std::size_t>(std::max<std::int64_t>(0, t.sample[r]));
      if (t.sample_names.size() <= id) t.sample_names.resize(id + 1);
      t.sample_names[id] = names[r];
    }
  }
  take_int("label", t.label);
  take_int("area_px", t.area_px);
  take("area_m2", t.area_m2);
  take("cx", t.cx_px);
  take("cy", t.cy_px);
  take("sqrt_I1_I2", t.sqrt_I1_I2);
  take_int("touches_border", t.touches_border);
  take_int("n_particles", t.n_particles);
  std::vector<double> vx, vy, vz;
  if (take("velocity_x", vx) && take("velocity_y", vy) && take("velocity_z", vz)) {
    if (vx.size() != vy.size() || vx.size() != vz.size())
      throw Error::bad_file(kComponent, path, "columns velocity_x/_y/_z differ in length");
    for (std::size_t i = 0; i < vx.size(); ++i) t.velocity.push_back({vx[i], vy[i], vz[i]});
  }
  take("phi", t.phi);
  t.validate(path.string());
  return t;
}

FragmentTable read_table(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error::missing_file(kComponent, path, "fragment table");
  if (is_hdf5_file(path)) return read_table_hdf5(path);
  // Plain text when the first data line is a number, CSV (with a header) otherwise.
  auto in = open_text(path);
  std::string line;
  while (std::getline(in, line)) {
    std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    if (s.find(',') == std::string::npos && parse_double(s)) return read_table_text(path);
    return read_table_csv(path);
  }
  throw Error::data(path.string(),
                    "empty sample: the file holds no fragments (expected at least one)");
}

void write_table_csv(const FragmentTable& t, const std::filesystem::path& path) {
  t.validate(path.string());
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path());
    if (!f) throw Error::output(kComponent, path, "cannot open temporary file");
    std::string conf;
    for (char c : t.configuration) conf += (c == '\n') ? std::string("\\n") : std::string(1, c);
    f << "# fragkit fragment table\n";
    f << "# source: " << to_string(t.source) << "\n";
    f << fmt::format("# m0: {:.17g}\n", t.m0);
    f << fmt::format("# detection_limit: {:.17g}\n", t.detection_limit);
    f << "# program: " << t.program << "\n";
    f << "# version: " << (t.version.empty() ? std::string(FRAGKIT_VERSION) : t.version) << "\n";
    f << "# configuration: " << conf << "\n";
    f << "# units: mass kg; mass_rel 1; area_px pixels; area_m2 m^2; cx, cy pixels (x right, y "
         "down); "
         "velocity m/s; phi rad\n";
    std::vector<std::string> cols;
    const bool named = !t.sample_names.empty();
    if (named) cols.push_back(t.source == Source::experiment ? "image" : "run");
    auto add = [&](bool present, const char* name) {
      if (present) cols.push_back(name);
    };
    add(!t.label.empty(), "label");
    add(!t.area_px.empty(), "area_px");
    add(!t.area_m2.empty(), "area_m2");
    add(!t.cx_px.empty(), "cx");
    add(!t.cy_px.empty(), "cy");
    add(!t.sqrt_I1_I2.empty(), "sqrt_I1_I2");
    add(!t.touches_border.empty(), "touches_border");
    cols.insert(cols.end(), {"mass", "mass_rel", "sample"});
    add(!t.n_particles.empty(), "n_particles");
    if (!t.velocity.empty()) cols.insert(cols.end(), {"velocity_x", "velocity_y", "velocity_z"});
    add(!t.phi.empty(), "phi");
    for (std::size_t c = 0; c < cols.size(); ++c) f << (c ? "," : "") << cols[c];
    f << "\n";
    auto g = [](double v) { return fmt::format("{:.17g}", v); };
    std::vector<std::string> cells;
    for (std::size_t i = 0; i < t.size(); ++i) {
      cells.clear();
      auto cell = [&](std::string c) { cells.push_back(std::move(c)); };
      if (named) {
        auto id = static_cast<std::size_t>(t.sample[i]);
        std::string nm = id < t.sample_names.size() ? t.sample_names[id] : "";
        cell(nm.find(',') != std::string::npos ? "\"" + nm + "\"" : nm);
      }
      if (!t.label.empty()) cell(std::to_string(t.label[i]));
      if (!t.area_px.empty()) cell(std::to_string(t.area_px[i]));
      if (!t.area_m2.empty()) cell(g(t.area_m2[i]));
      if (!t.cx_px.empty()) cell(g(t.cx_px[i]));
      if (!t.cy_px.empty()) cell(g(t.cy_px[i]));
      if (!t.sqrt_I1_I2.empty()) cell(g(t.sqrt_I1_I2[i]));
      if (!t.touches_border.empty()) cell(std::to_string(int(t.touches_border[i])));
      cell(g(t.mass[i]));
      cell(g(t.mass_rel[i]));
      cell(std::to_string(t.sample[i]));
      if (!t.n_particles.empty()) cell(std::to_string(t.n_particles[i]));
      if (!t.velocity.empty())
        for (int k = 0; k < 3; ++k) cell(g(t.velocity[i][k]));
      if (!t.phi.empty()) cell(g(t.phi[i]));
      for (std::size_t c = 0; c < cells.size(); ++c) f << (c ? "," : "") << cells[c];
      f << "\n";
    }
    f.flush();
    if (!f) throw Error::output(kComponent, path, "write failed (disk full?)");
  }
  out.commit();
}

}  // namespace fragkit
