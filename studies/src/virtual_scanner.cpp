#include "fragkit/studies/virtual_scanner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/io/run_file.hpp"
#include "fragkit/sim/render/png_writer.hpp"
#include "fragkit/studies/sweep_file.hpp"

namespace fragkit::studies {

namespace {

constexpr const char* kWho = "fragsim scan";

// An independent stream per purpose and index, so a fragment's rotation does not depend on
// how many fragments came before it.
std::mt19937_64 stream(std::uint64_t seed, std::uint64_t purpose, std::uint64_t index) {
  std::seed_seq s{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                  static_cast<std::uint32_t>(purpose), static_cast<std::uint32_t>(index),
                  static_cast<std::uint32_t>(index >> 32)};
  return std::mt19937_64(s);
}

void add_body(Collection& c, const std::string& run, std::int64_t sample,
              const FragmentTable& table, const std::vector<std::size_t>& rows,
              const std::vector<double>& pos, const std::vector<double>& radius,
              const std::vector<double>& mass, const std::vector<std::int64_t>& fragment,
              const std::vector<std::int64_t>& beam_i, const std::vector<std::int64_t>& beam_j,
              const std::vector<std::int64_t>& beam_intact, const std::filesystem::path& file) {
  const std::size_t n = radius.size();
  if (pos.size() != 3 * n || fragment.size() != n || (!mass.empty() && mass.size() != n))
    throw Error::bad_file(
        kWho, file,
        fmt::format("final state columns differ in length ({} radii, {} positions, "
                    "{} fragment ids)",
                    n, pos.size() / 3, fragment.size()));
  const std::size_t first = c.fragments.size();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::size_t r = rows[k];
    CollectedFragment f;
    f.run = run;
    f.sample = sample;
    f.fragment = static_cast<std::int64_t>(k);
    f.mass_kg = table.mass[r];
    f.n_particles = table.n_particles.empty() ? 0 : table.n_particles[r];
    c.fragments.push_back(std::move(f));
  }
  std::vector<std::int32_t> local(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t id = fragment[i];
    if (id < 0 || static_cast<std::size_t>(id) >= rows.size())
      throw Error::bad_file(
          kWho, file,
          fmt::format("particle {} belongs to fragment {}, but {} has {} fragments", i, id, run,
                      rows.size()));
    auto& b = c.fragments[first + static_cast<std::size_t>(id)].body;
    local[i] = static_cast<std::int32_t>(b.centre.size());
    b.centre.push_back({pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]});
    b.radius.push_back(radius[i]);
    // uniform density: a sweep's final state stores no masses, m ~ r^3 weighs the centre alike
    b.mass.push_back(mass.empty() ? radius[i] * radius[i] * radius[i] : mass[i]);
  }
  if (beam_j.size() != beam_i.size() || beam_intact.size() != beam_i.size())
    throw Error::bad_file(kWho, file,
                          fmt::format("beam columns differ in length ({} pairs, {} states)",
                                      beam_i.size(), beam_intact.size()));
  for (std::size_t k = 0; k < beam_i.size(); ++k) {
    if (!beam_intact[k]) continue;
    const auto i = static_cast<std::size_t>(beam_i[k]), j = static_cast<std::size_t>(beam_j[k]);
    if (i >= n || j >= n)
      throw Error::bad_file(kWho, file,
                            fmt::format("beam {} joins particles {} and {} of {}", k, i, j, n));
    if (fragment[i] != fragment[j])
      throw Error::bad_file(
          kWho, file,
          fmt::format("intact beam {} joins fragments {} and {}", k, fragment[i], fragment[j]));
    c.fragments[first + static_cast<std::size_t>(fragment[i])].body.bonds.push_back(
        {local[i], local[j]});
  }
  for (std::size_t k = first; k < c.fragments.size(); ++k) {
    const auto& f = c.fragments[k];
    if (f.body.centre.empty() ||
        (f.n_particles > 0 && static_cast<std::int64_t>(f.body.centre.size()) != f.n_particles))
      throw Error::bad_file(
          kWho, file,
          fmt::format("fragment {} of {}: the table says {} particles, the final state "
                      "has {}",
                      f.fragment, run, f.n_particles, f.body.centre.size()));
  }
}

}  // namespace

double ScannerParams::gap() const { return gap_px > 0 ? gap_px : 4 + 4 * blur_px; }

void ScannerParams::validate() const {
  auto bad = [](const char* opt, double v, const char* rule) {
    return Error::parameter(kWho, opt, v, rule);
  };
  if (!(std::isfinite(dpi) && dpi >= 10 && dpi <= 20000))
    throw bad("--dpi", dpi, "10 <= dpi <= 20000");
  if (!(std::isfinite(page_width_m) && page_width_m > 0 && page_width_m <= 2))
    throw bad("--page-width", page_width_m, "0 < page width <= 2 m");
  if (!(std::isfinite(page_height_m) && page_height_m > 0 && page_height_m <= 2))
    throw bad("--page-height", page_height_m, "0 < page height <= 2 m");
  const double px = double(std::llround(page_width_m / pixel_m())) *
                    double(std::llround(page_height_m / pixel_m()));
  if (px > double(1ull << 30))
    throw bad("--dpi", dpi, "a page of at most 2^30 pixels (A4 up to 3300 dpi)");
  if (!(touching >= 0 && touching <= 1)) throw bad("--touching", touching, "0 <= fraction <= 1");
  if (!(std::isfinite(blur_px) && blur_px >= 0 && blur_px <= 50))
    throw bad("--blur", blur_px, "0 <= sigma <= 50 px");
  if (!(std::isfinite(noise) && noise >= 0 && noise <= 0.5))
    throw bad("--noise", noise, "0 <= sigma <= 0.5 of full scale");
  if (!(std::isfinite(gradient) && gradient >= 0 && gradient <= 0.5))
    throw bad("--gradient", gradient, "0 <= ramp <= 0.5 of full scale");
  if (dust < 0 || dust > 100000) throw bad("--dust", dust, "0 <= specks per page <= 100000");
  if (!(background >= 0 && background < foreground && foreground <= 1))
    throw bad("--background", background, "0 <= background < foreground <= 1");
  if (bits != 8 && bits != 16) throw bad("--bits", bits, "8 or 16");
  if (!(std::isfinite(gap_px) && gap_px >= 0 && gap_px <= 1000))
    throw bad("--gap", gap_px, "0 <= gap <= 1000 px");
}

Collection collect_fragments(const std::vector<std::filesystem::path>& inputs,
                             const std::filesystem::path& final_states) {
  if (inputs.empty())
    throw Error::parameter(kWho, "RUN", "(none)", "at least one run or sweep file");
  Collection c;
  double m0_sum = 0;
  std::size_t m0_n = 0;
  for (const auto& path : inputs) {
    if (!std::filesystem::exists(path)) throw Error::missing_file(kWho, path, "run or sweep file");
    if (!is_hdf5_file(path))
      throw Error::bad_file(kWho, path, "not an HDF5 file (a fragsim run or sweep file)");
    if (!c.source.empty()) c.source += " ";
    c.source += path.string();
    bool sweep = false;
    {
      H5Reader in(path);
      sweep = in.has("/impacts");
      if (!sweep) {
        if (!in.has("/final"))
          throw Error::bad_file(
              kWho, path, "no /final group: run with output.final_state = true (the default)");
        const FragmentTable t = read_table_group(in);
        const sim::FinalState s = sim::read_final_state(in);
        std::vector<double> pos(3 * s.x.size());
        for (std::size_t i = 0; i < s.x.size(); ++i)
          pos[3 * i] = s.x[i], pos[3 * i + 1] = s.y[i], pos[3 * i + 2] = s.z[i];
        std::vector<std::size_t> rows(t.size());
        for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = r;
        const auto sample = static_cast<std::int64_t>(c.sample_names.size());
        const std::string name = path.stem().string();
        c.sample_names.push_back(name);
        const std::vector<std::int64_t> bi(s.beam_i.begin(), s.beam_i.end()),
            bj(s.beam_j.begin(), s.beam_j.end()),
            intact(s.beam_intact.begin(), s.beam_intact.end());
        add_body(c, name, sample, t, rows, pos, s.radius, s.mass, s.fragment, bi, bj, intact, path);
        m0_sum += t.m0, ++m0_n;
        continue;
      }
    }
    if (final_states.empty())
      throw Error::parameter(
          kWho, "--final-states", "(none)",
          fmt::format("the folder of the final states of the sweep {} (fragsim sweep "
                      "--final-states DIR)",
                      path.string()));
    const sim::SweepFile sw = sim::read_sweep_file(path);
    const FragmentTable& t = sw.fragments;
    for (std::size_t id = 0; id < sw.impacts(); ++id) {
      const std::string name = id < t.sample_names.size() && !t.sample_names[id].empty()
                                   ? t.sample_names[id]
                                   : fmt::format("impact{}", id);
      const auto file = final_states / (name + ".h5");
      if (!std::filesystem::exists(file))
        throw Error::missing_file(kWho, file, "final state of impact " + name);
      H5Reader in(file);
      const auto pos = in.read_doubles("particles/position");
      const auto radius = in.read_doubles("particles/radius");
      const auto frag = in.read_ints("particles/fragment");
      std::vector<std::size_t> rows;
      for (std::size_t r = 0; r < t.size(); ++r)
        if (t.sample[r] == static_cast<std::int64_t>(id)) rows.push_back(r);
      const auto sample = static_cast<std::int64_t>(c.sample_names.size());
      c.sample_names.push_back(name);
      const auto conn = in.read_ints("beams/connectivity");
      const auto state = in.read_ints("beams/state");  // 0 broken, 1 intact, 2 intact after healing
      std::vector<std::int64_t> bi, bj;
      for (std::size_t k = 0; 2 * k + 1 < conn.size(); ++k)
        bi.push_back(conn[2 * k]), bj.push_back(conn[2 * k + 1]);
      add_body(c, name, sample, t, rows, pos, radius, {}, frag, bi, bj, state, file);
      m0_sum += id < sw.m0.size() ? sw.m0[id] : t.m0, ++m0_n;
    }
  }
  c.m0_kg = m0_sum / double(m0_n);
  double mass = 0, volume = 0;
  for (const auto& f : c.fragments) {
    mass += f.mass_kg;
    for (double r : f.body.radius) volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  c.density_kg_m3 = mass / volume;
  return c;
}

std::string ScanReport::summary() const {
  std::string s;
  s += fmt::format("pages        {} of {} x {} px\n", pages.size(), width_px, height_px);
  s += fmt::format("fragments    {} drawn, {} touching pairs\n", rows.size(), touching_pairs);
  s += fmt::format(
      "powder       {} fragments below one pixel, {:.4g} of the mass ({:.4g} of {:.4g} kg)\n",
      powder_fragments, total_mass_kg > 0 ? powder_mass_kg / total_mass_kg : 0.0, powder_mass_kg,
      total_mass_kg);
  s += fmt::format("coverage     exact (largest |sum of pixel coverages - area| {:.2g} px)\n",
                   max_coverage_error_px);
  s += fmt::format("time         {:.2f} s\n", seconds);
  return s;
}

namespace {

struct Member {
  std::size_t fragment;           // index into the collection
  std::vector<Disc> discs;        // in the group's frame [px]
  std::vector<BoundaryArc> arcs;  // the union's boundary (unchanged by moving the discs)
  DiscUnionMoments moments;       // in the group's frame [px]
  RestKind rest;
  std::int64_t row = -1;  // truth row
};
struct Group {
  std::vector<Member> members;
  int w = 0, h = 0;             // box [px] from (0, 0)
  int page = -1, x = 0, y = 0;  // placement
};

void bounds(const std::vector<Disc>& d, double& x0, double& y0, double& x1, double& y1) {
  x0 = y0 = std::numeric_limits<double>::infinity();
  x1 = y1 = -x0;
  for (const auto& c : d) {
    x0 = std::min(x0, c.x - c.r), y0 = std::min(y0, c.y - c.r);
    x1 = std::max(x1, c.x + c.r), y1 = std::max(y1, c.y + c.r);
  }
}

void shift(std::vector<Disc>& d, double dx, double dy) {
  for (auto& c : d) c.x += dx, c.y += dy;
}

// Moves the group so that its box starts at the sub-pixel offset (ox, oy), sets w and h.
void normalise(Group& g, double ox, double oy) {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& m : g.members) {
    double a, b, c, d;
    bounds(m.discs, a, b, c, d);
    x0 = std::min(x0, a), y0 = std::min(y0, b), x1 = std::max(x1, c), y1 = std::max(y1, d);
  }
  for (auto& m : g.members) {
    shift(m.discs, ox - x0, oy - y0);
    m.moments.cx += ox - x0, m.moments.cy += oy - y0;
  }
  g.w = static_cast<int>(std::ceil(x1 - x0 + ox));
  g.h = static_cast<int>(std::ceil(y1 - y0 + oy));
}

// The least shift s to the right of b's discs at which none overlaps one of a's (tangent at s).
double contact_shift(const std::vector<Disc>& a, const std::vector<Disc>& b) {
  double s = -std::numeric_limits<double>::infinity();
  for (const auto& p : a)
    for (const auto& q : b) {
      const double dy = p.y - q.y, rr = p.r + q.r;
      if (std::abs(dy) < rr) s = std::max(s, p.x - q.x + std::sqrt(rr * rr - dy * dy));
    }
  return s;
}

// Separable Gaussian blur, edges clamped; both passes run along rows (vectorised over x).
void gaussian_blur(std::vector<float>& img, int w, int h, double sigma) {
  const int rad = static_cast<int>(std::ceil(4 * sigma));
  std::vector<float> k(2 * static_cast<std::size_t>(rad) + 1);
  double sum = 0;
  for (int i = -rad; i <= rad; ++i)
    sum += (k[i + rad] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma))));
  for (auto& v : k) v = static_cast<float>(v / sum);
  const auto W = static_cast<std::size_t>(w);
  std::vector<float> line(W + 2 * static_cast<std::size_t>(rad)), acc(W);
  for (int y = 0; y < h; ++y) {
    float* row = img.data() + static_cast<std::size_t>(y) * W;
    bool any = false;
    for (std::size_t x = 0; x < W && !any; ++x) any = row[x] != 0.0f;
    if (!any) continue;  // a row without coverage stays zero
    for (int x = -rad; x < w + rad; ++x)
      line[static_cast<std::size_t>(x + rad)] = row[std::clamp(x, 0, w - 1)];
    std::fill(acc.begin(), acc.end(), 0.0f);
    for (int i = 0; i <= 2 * rad; ++i) {
      const float ki = k[static_cast<std::size_t>(i)];
      const float* src = line.data() + i;
      for (std::size_t x = 0; x < W; ++x) acc[x] += ki * src[x];
    }
    std::copy(acc.begin(), acc.end(), row);
  }
  std::vector<float> out(img.size());
  for (int y = 0; y < h; ++y) {
    float* dst = out.data() + static_cast<std::size_t>(y) * W;
    for (int i = -rad; i <= rad; ++i) {
      const float ki = k[static_cast<std::size_t>(i + rad)];
      const float* src = img.data() + static_cast<std::size_t>(std::clamp(y + i, 0, h - 1)) * W;
      for (std::size_t x = 0; x < W; ++x) dst[x] += ki * src[x];
    }
  }
  img.swap(out);
}

void write_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  AtomicOutput out(path);
  {
    std::ofstream os(out.temp_path(), std::ios::binary);
    os.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
    os.close();
    if (!os) throw Error::output(kWho, path, "write failed");
  }
  out.commit();
}

void put16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  b.push_back(v & 0xff), b.push_back(v >> 8);
}
void put32le(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int s = 0; s < 32; s += 8) b.push_back(static_cast<std::uint8_t>(v >> s));
}

}  // namespace

std::vector<std::uint8_t> encode_tiff_grey(std::uint32_t width, std::uint32_t height, int bits,
                                           const std::vector<std::uint16_t>& pixels, double dpi) {
  if (bits != 8 && bits != 16)
    throw Error::data("tiff", fmt::format("{} bits per pixel: 8 or 16", bits));
  const std::uint64_t bytes = std::uint64_t(width) * height * std::uint64_t(bits / 8);
  if (width == 0 || height == 0 || pixels.size() != std::size_t(width) * height ||
      bytes > 0xffffffffull - 4096)
    throw Error::data("tiff", fmt::format("image of {} x {} pixels from {} samples", width, height,
                                          pixels.size()));
  // TIFF 6.0: header, one IFD of 12 entries (ascending tags), two RATIONALs, one strip
  constexpr std::uint32_t kEntries = 12, kIfd = 8, kRational = kIfd + 2 + 12 * kEntries + 4,
                          kData = kRational + 16;
  std::vector<std::uint8_t> b;
  b.reserve(kData + bytes);
  b.insert(b.end(), {'I', 'I', 42, 0});
  put32le(b, kIfd);
  put16(b, kEntries);
  auto entry = [&](std::uint16_t tag, std::uint16_t type, std::uint32_t count,
                   std::uint32_t value) {
    put16(b, tag), put16(b, type), put32le(b, count);
    if (type == 3 && count == 1)
      put16(b, static_cast<std::uint16_t>(value)), put16(b, 0);
    else
      put32le(b, value);
  };
  entry(256, 4, 1, width);                              // ImageWidth
  entry(257, 4, 1, height);                             // ImageLength
  entry(258, 3, 1, bits);                               // BitsPerSample
  entry(259, 3, 1, 1);                                  // Compression: none
  entry(262, 3, 1, 1);                                  // PhotometricInterpretation: BlackIsZero
  entry(273, 4, 1, kData);                              // StripOffsets
  entry(277, 3, 1, 1);                                  // SamplesPerPixel
  entry(278, 4, 1, height);                             // RowsPerStrip: one strip
  entry(279, 4, 1, static_cast<std::uint32_t>(bytes));  // StripByteCounts
  entry(282, 5, 1, kRational);                          // XResolution
  entry(283, 5, 1, kRational + 8);                      // YResolution
  entry(296, 3, 1, 2);                                  // ResolutionUnit: inch
  put32le(b, 0);                                        // no next IFD
  // dpi as a fraction with denominator 1000 (exact for integer and milli-dpi)
  const auto num = static_cast<std::uint32_t>(std::llround(dpi * 1000));
  for (int k = 0; k < 2; ++k) put32le(b, num), put32le(b, 1000);
  if (bits == 8)
    for (auto v : pixels) b.push_back(static_cast<std::uint8_t>(v));
  else
    for (auto v : pixels) put16(b, v);
  return b;
}

namespace {

// 1. each fragment at rest, projected, rotated at random about the glass normal (in pixels);
// fragments below one pixel are counted as powder.
std::vector<Member> project_fragments(const Collection& c, const ScannerParams& p, double px,
                                      ScanReport& rep) {
  std::vector<Member> drawn;
  for (std::size_t k = 0; k < c.fragments.size(); ++k) {
    const auto& f = c.fragments[k];
    rep.total_mass_kg += f.mass_kg;
    auto rng = stream(p.seed, 1, k);
    const RestingPose pose = resting_pose(f.body);
    auto discs =
        project(f.body, pose, std::uniform_real_distribution<double>(0, 2 * std::numbers::pi)(rng));
    for (auto& d : discs) d.x /= px, d.y /= px, d.r /= px;
    Member m{k, std::move(discs), {}, {}, pose.kind};
    m.arcs = union_boundary(m.discs);
    m.moments = union_moments(m.discs, m.arcs);
    if (m.moments.area < 1.0) {  // powder: below one pixel
      ++rep.powder_fragments;
      rep.powder_mass_kg += f.mass_kg;
      continue;
    }
    drawn.push_back(std::move(m));
  }

  return drawn;
}

// 2. groups: single fragments, and touching pairs (b slid against a from the right)
std::vector<Group> form_groups(std::vector<Member>& drawn, const ScannerParams& p,
                               ScanReport& rep) {
  std::vector<std::size_t> order(drawn.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto pair_rng = stream(p.seed, 2, 0);
  std::shuffle(order.begin(), order.end(), pair_rng);
  const auto pairs = static_cast<std::size_t>(std::llround(p.touching * double(drawn.size()) / 2));
  std::vector<Group> groups;
  std::vector<bool> used(drawn.size(), false);
  for (std::size_t q = 0; q < pairs; ++q) {
    Member a = std::move(drawn[order[2 * q]]), b = std::move(drawn[order[2 * q + 1]]);
    used[order[2 * q]] = used[order[2 * q + 1]] = true;
    // centre b on a vertically, then slide it left until it touches
    double ax0, ay0, ax1, ay1, bx0, by0, bx1, by1;
    bounds(a.discs, ax0, ay0, ax1, ay1);
    bounds(b.discs, bx0, by0, bx1, by1);
    const double dy = 0.5 * (ay0 + ay1) - 0.5 * (by0 + by1);
    shift(b.discs, 0, dy);
    b.moments.cy += dy;
    double s = contact_shift(a.discs, b.discs);
    if (!std::isfinite(s))
      s = ax1 - bx0;  // no pair of discs level with each other: boxes side by side
    shift(b.discs, s, 0);
    b.moments.cx += s;
    Group g;
    g.members.push_back(std::move(a));
    g.members.push_back(std::move(b));
    groups.push_back(std::move(g));
  }
  rep.touching_pairs = static_cast<std::int64_t>(pairs);
  for (std::size_t i = 0; i < drawn.size(); ++i)
    if (!used[i]) {
      Group g;
      g.members.push_back(std::move(drawn[i]));
      groups.push_back(std::move(g));
    }
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    auto rng = stream(p.seed, 3, groups[gi].members[0].fragment);
    std::uniform_real_distribution<double> U(0, 1);
    const double ox = U(rng), oy = U(rng);
    normalise(groups[gi], ox, oy);
  }

  return groups;
}

// 3. shelves: tallest first, left to right, a new shelf below, a new page when full; returns
// the page count.
int lay_out(std::vector<Group>& groups, const Collection& c, const ScannerParams& p, int W, int H,
            int gap) {
  std::vector<std::size_t> by_h(groups.size());
  for (std::size_t i = 0; i < by_h.size(); ++i) by_h[i] = i;
  std::stable_sort(by_h.begin(), by_h.end(),
                   [&](std::size_t a, std::size_t b) { return groups[a].h > groups[b].h; });
  struct Shelf {
    int page, y, h;
    std::vector<std::size_t> items;
  };
  std::vector<Shelf> shelves;
  int page = 0, x = gap, y = gap, shelf = 0;
  for (std::size_t gi : by_h) {
    Group& g = groups[gi];
    if (g.w > W - 2 * gap || g.h > H - 2 * gap) {
      const auto& f = c.fragments[g.members[0].fragment];
      throw Error::data(
          kWho,
          fmt::format("fragment {} of {} ({} particles) is {} x {} px, larger than the {} x {} px "
                      "page at {} dpi less the {} px gap; lower --dpi",
                      f.fragment, f.run, f.n_particles, g.w, g.h, W, H, p.dpi, gap));
    }
    if (x + g.w > W - gap) x = gap, y += shelf + gap, shelf = 0;
    if (y + g.h > H - gap) ++page, x = gap, y = gap, shelf = 0;
    if (x == gap) shelves.push_back({page, y, 0, {}});
    g.page = page, g.x = x, g.y = y;
    x += g.w + gap;
    shelf = std::max(shelf, g.h);
    shelves.back().h = shelf;
    shelves.back().items.push_back(gi);
  }
  const int n_pages = groups.empty() ? 0 : page + 1;
  // spread the shelves over the page and the fragments along their shelf, as one lays pieces
  // out on the glass (a scan crowded at the top misleads a background fit); gaps only grow
  for (int pg = 0; pg < n_pages; ++pg) {
    std::vector<Shelf*> on;
    for (auto& sh : shelves)
      if (sh.page == pg) on.push_back(&sh);
    const int spare_y = (H - gap) - (on.back()->y + on.back()->h);
    for (std::size_t k = 0; k < on.size(); ++k) {
      const int dy =
          on.size() > 1
              ? static_cast<int>(std::llround(double(spare_y) * double(k) / double(on.size() - 1)))
              : spare_y / 2;
      const Group& last = groups[on[k]->items.back()];
      const int spare_x = (W - gap) - (last.x + last.w);
      const auto& items = on[k]->items;
      for (std::size_t i = 0; i < items.size(); ++i) {
        Group& g = groups[items[i]];
        const int dx = items.size() > 1
                           ? static_cast<int>(std::llround(double(spare_x) * double(i) /
                                                           double(items.size() - 1)))
                           : spare_x / 2;
        g.x += dx;
        g.y += dy + (on[k]->h - g.h) / 2;
      }
    }
  }

  return n_pages;
}

// Truth rows in page order (page, shelf position).
void fill_truth_rows(std::vector<Group>& groups, const Collection& c, double px, ScanReport& rep) {
  std::vector<std::size_t> placed(groups.size());
  for (std::size_t i = 0; i < placed.size(); ++i) placed[i] = i;
  std::stable_sort(placed.begin(), placed.end(), [&](std::size_t a, std::size_t b) {
    const auto &ga = groups[a], &gb = groups[b];
    return std::tie(ga.page, ga.y, ga.x) < std::tie(gb.page, gb.y, gb.x);
  });
  for (std::size_t gi : placed)
    for (auto& m : groups[gi].members)
      m.row = static_cast<std::int64_t>(rep.rows.size()), rep.rows.emplace_back();
  for (std::size_t gi : placed) {
    const Group& g = groups[gi];
    for (std::size_t k = 0; k < g.members.size(); ++k) {
      const Member& m = g.members[k];
      const auto& f = c.fragments[m.fragment];
      TruthRow& t = rep.rows[static_cast<std::size_t>(m.row)];
      t.id = m.row;
      t.run = f.run, t.sample = f.sample, t.fragment = f.fragment;
      t.page = g.page + 1;
      const double cx = m.moments.cx + g.x, cy = m.moments.cy + g.y;
      t.x_px = cx - 0.5, t.y_px = cy - 0.5;  // pixel centres at integers
      t.x_m = cx * px, t.y_m = cy * px;
      double x0, y0, x1, y1;
      bounds(m.discs, x0, y0, x1, y1);
      t.bbox_x = g.x + static_cast<int>(std::floor(x0)),
      t.bbox_y = g.y + static_cast<int>(std::floor(y0));
      t.bbox_w = g.x + static_cast<int>(std::ceil(x1)) - t.bbox_x;
      t.bbox_h = g.y + static_cast<int>(std::ceil(y1)) - t.bbox_y;
      t.touching = g.members.size() == 2 ? g.members[1 - k].row : -1;
      t.rest = m.rest;
      t.mass_kg = f.mass_kg;
      t.n_particles = f.n_particles;
      t.area_px = m.moments.area;
      t.area_m2 = m.moments.area * px * px;
      t.sqrt_I1_I2 = m.moments.sqrt_i1_i2;
    }
  }
}

// 4. page pg: exact coverage, dust, blur, levels, noise, quantisation; written to out_dir.
void render_page(int pg, const std::vector<Group>& groups, const ScannerParams& p, int W, int H,
                 int gap, const std::filesystem::path& out_dir, ScanReport& rep) {
  const double full = p.bits == 8 ? 255.0 : 65535.0;
  std::vector<float> cov(static_cast<std::size_t>(W) * static_cast<std::size_t>(H), 0.0f);
  auto add = [&](const std::vector<Disc>& discs, const std::vector<BoundaryArc>& arcs, int X, int Y,
                 double* sum) {
    double x0, y0, x1, y1;
    bounds(discs, x0, y0, x1, y1);
    const auto wx = static_cast<std::int64_t>(std::floor(x0)),
               wy = static_cast<std::int64_t>(std::floor(y0));
    const int ww = static_cast<int>(std::ceil(x1) - double(wx)),
              wh = static_cast<int>(std::ceil(y1) - double(wy));
    const auto patch = union_coverage(discs, arcs, wx, wy, ww, wh);
    double s = 0;
    for (int j = 0; j < wh; ++j)
      for (int i = 0; i < ww; ++i) {
        const double v = patch[static_cast<std::size_t>(j) * ww + i];
        s += v;
        float& dst =
            cov[static_cast<std::size_t>(Y + wy + j) * W + static_cast<std::size_t>(X + wx + i)];
        dst = std::min(1.0f, dst + static_cast<float>(v));
      }
    if (sum) *sum = s;
  };
  std::vector<std::array<int, 4>> boxes;
  for (const auto& g : groups) {
    if (g.page != pg) continue;
    boxes.push_back({g.x, g.y, g.w, g.h});
    for (const auto& m : g.members) {
      double s = 0;
      add(m.discs, m.arcs, g.x, g.y, &s);
      rep.max_coverage_error_px = std::max(rep.max_coverage_error_px, std::abs(s - m.moments.area));
    }
  }
  auto rng = stream(p.seed, 4, static_cast<std::uint64_t>(pg));
  std::uniform_real_distribution<double> U(0, 1);
  for (int k = 0; k < p.dust; ++k) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const double r = 0.5 + 0.5 * U(rng), dx = gap + (W - 2 * gap) * U(rng),
                   dy = gap + (H - 2 * gap) * U(rng);
      bool clear = true;
      for (const auto& b : boxes)
        if (dx + r + gap > b[0] && dx - r - gap < b[0] + b[2] && dy + r + gap > b[1] &&
            dy - r - gap < b[1] + b[3]) {
          clear = false;
          break;
        }
      if (!clear) continue;
      add({Disc{dx, dy, r}}, {BoundaryArc{0, 0.0, 2 * std::numbers::pi}}, 0, 0, nullptr);
      boxes.push_back({static_cast<int>(dx - r), static_cast<int>(dy - r), 3, 3});
      break;
    }
  }
  if (p.blur_px > 0) gaussian_blur(cov, W, H, p.blur_px);
  std::vector<std::uint16_t> pix(cov.size());
  std::normal_distribution<double> N(0, 1);
  for (int yy = 0; yy < H; ++yy)
    for (int xx = 0; xx < W; ++xx) {
      const std::size_t i = static_cast<std::size_t>(yy) * W + xx;
      const double bg = p.background + p.gradient * 0.5 * (double(xx) / W + double(yy) / H);
      double v = bg + (p.foreground - p.background) * cov[i];
      if (p.noise > 0) v += p.noise * N(rng);
      pix[i] = static_cast<std::uint16_t>(std::lround(std::clamp(v, 0.0, 1.0) * full));
    }
  const auto path =
      out_dir / fmt::format("page_{:03d}.{}", pg + 1, p.format == PageFormat::png ? "png" : "tif");
  if (p.format == PageFormat::png)
    write_bytes(path, sim::encode_png_grey(static_cast<std::uint32_t>(W),
                                           static_cast<std::uint32_t>(H), p.bits, pix, p.dpi,
                                           1));  // zlib level 1: noisy pages barely compress
  else
    write_bytes(path, encode_tiff_grey(static_cast<std::uint32_t>(W), static_cast<std::uint32_t>(H),
                                       p.bits, pix, p.dpi));
  rep.pages.push_back(path);
}

// 5. the truth table: a fragment table CSV (fragfit reads it) with the scan's facts on top
std::string truth_csv(const Collection& c, const ScannerParams& p, const ScanReport& rep, double px,
                      int W, int H, int n_pages) {
  std::string s;
  s += "# source: simulation\n";
  s += fmt::format("# m0: {:.17g}\n", c.m0_kg);
  s += "# program: fragsim scan\n";
  s += fmt::format("# configuration: {}\n", c.source);
  s += fmt::format("# density_kg_m3: {:.17g}\n", c.density_kg_m3);
  s += fmt::format("# dpi: {}\n# pixel_size_m: {:.17g}\n# page_px: {} x {}\n# pages: {}\n", p.dpi,
                   px, W, H, n_pages);
  s += fmt::format("# fragments_drawn: {}\n# touching_pairs: {}\n", rep.rows.size(),
                   rep.touching_pairs);
  s += fmt::format(
      "# powder_fragments: {}\n# powder_mass_kg: {:.17g}\n# total_mass_kg: {:.17g}\n# "
      "powder_mass_fraction: {:.17g}\n",
      rep.powder_fragments, rep.powder_mass_kg, rep.total_mass_kg,
      rep.total_mass_kg > 0 ? rep.powder_mass_kg / rep.total_mass_kg : 0.0);
  s += fmt::format(
      "# seed: {}\n# blur_px: {}\n# noise: {}\n# gradient: {}\n# dust_per_page: {}\n# bits: {}\n",
      p.seed, p.blur_px, p.noise, p.gradient, p.dust, p.bits);
  s += "# rest: the face of the convex hull of the particle centres nearest the centre of mass "
       "lies on the glass\n";
  s += "# coverage: exact area of the union of discs in each pixel (Green's theorem); area_true_* "
       "exact\n";
  s += "# units: x_px y_px bbox_* area_true_px [px], pixel centres at integers, y down; x_m y_m "
       "[m] from the page's "
       "top-left corner; mass [kg]; area_true_m2 [m^2]\n";
  s += "id,run,sample,fragment,page,x_px,y_px,x_m,y_m,bbox_x,bbox_y,bbox_w,bbox_h,touching,rest,"
       "mass,mass_rel,"
       "n_particles,area_true_m2,area_true_px,sqrt_I1_I2\n";
  for (const auto& t : rep.rows)
    s += fmt::format(
        "{},{},{},{},{},{:.6f},{:.6f},{:.9g},{:.9g},{},{},{},{},{},{},{:.17g},{:.17g},{},{:.9g},{:."
        "9g},{:.9g}\n",
        t.id, t.run, t.sample, t.fragment, t.page, t.x_px, t.y_px, t.x_m, t.y_m, t.bbox_x, t.bbox_y,
        t.bbox_w, t.bbox_h, t.touching, to_string(t.rest), t.mass_kg, t.mass_kg / c.m0_kg,
        t.n_particles, t.area_m2, t.area_px, t.sqrt_I1_I2);
  return s;
}

}  // namespace

ScanReport virtual_scan(const Collection& c, const ScannerParams& p,
                        const std::filesystem::path& out_dir) {
  p.validate();
  const auto t_start = std::chrono::steady_clock::now();
  const double px = p.pixel_m();
  ScanReport rep;
  rep.width_px = static_cast<int>(std::llround(p.page_width_m / px));
  rep.height_px = static_cast<int>(std::llround(p.page_height_m / px));
  const int W = rep.width_px, H = rep.height_px;
  const int gap = static_cast<int>(std::ceil(p.gap()));

  std::vector<Member> drawn = project_fragments(c, p, px, rep);
  std::vector<Group> groups = form_groups(drawn, p, rep);
  const int n_pages = lay_out(groups, c, p, W, H, gap);
  fill_truth_rows(groups, c, px, rep);

  std::filesystem::create_directories(out_dir);
  for (int pg = 0; pg < n_pages; ++pg) render_page(pg, groups, p, W, H, gap, out_dir, rep);

  const std::string s = truth_csv(c, p, rep, px, W, H, n_pages);
  write_file_atomically(out_dir / "truth.csv", s, kWho);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return rep;
}

}  // namespace fragkit::studies
