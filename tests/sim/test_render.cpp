// Pictures of a final state: the rasterizer (disc size and centre, depth order, shading,
// fragment colours), the PNG encoder (round trip through a decoder written here on zlib),
// the run-file reader and the refusals of bad input.
#include <zlib.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <vector>

#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/io/run_file.hpp"
#include "fragkit/sim/render/png_writer.hpp"
#include "fragkit/sim/render/render.hpp"
#include "render_fixtures.hpp"

using namespace fragkit::sim;
namespace fs = std::filesystem;
using Catch::Contains;

namespace {

fs::path scratch(const std::string& name) {
  fs::create_directories(fs::path(FRAGKIT_TEST_TMP) / "render");
  return fs::path(FRAGKIT_TEST_TMP) / "render" / name;
}

using test::spheres;

// A test-only PNG reader for what encode_png_rgb writes (8-bit RGB, filter 0): checks the
// signature, every chunk's CRC and the IHDR fields, inflates the IDAT data with zlib.
struct Decoded {
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};
std::uint32_t get32(const std::vector<std::uint8_t>& b, std::size_t k) {
  return (std::uint32_t{b.at(k)} << 24) | (std::uint32_t{b.at(k + 1)} << 16) |
         (std::uint32_t{b.at(k + 2)} << 8) | std::uint32_t{b.at(k + 3)};
}
Decoded decode_png(const std::vector<std::uint8_t>& b) {
  const std::vector<std::uint8_t> sig = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() < 8 || !std::equal(sig.begin(), sig.end(), b.begin()))
    throw std::runtime_error("bad signature");
  Decoded d;
  std::vector<std::uint8_t> idat;
  bool end = false;
  for (std::size_t k = 8; k < b.size() && !end;) {
    const std::uint32_t len = get32(b, k);
    const std::string type(b.begin() + k + 4, b.begin() + k + 8);
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), b.data() + k + 4, len + 4);
    if (crc != get32(b, k + 8 + len)) throw std::runtime_error("bad CRC in " + type);
    const auto data = b.begin() + static_cast<std::ptrdiff_t>(k + 8);
    if (type == "IHDR") {
      d.width = get32(b, k + 8);
      d.height = get32(b, k + 12);
      if (b[k + 16] != 8 || b[k + 17] != 2 || b[k + 18] || b[k + 19] || b[k + 20])
        throw std::runtime_error("not 8-bit RGB without interlace");
    } else if (type == "IDAT") {
      idat.insert(idat.end(), data, data + len);
    } else if (type == "IEND") {
      end = true;
    }
    k += 12 + len;
  }
  if (!end) throw std::runtime_error("no IEND");
  const std::size_t row = 3 * std::size_t{d.width};
  std::vector<std::uint8_t> raw((row + 1) * d.height);
  uLongf raw_size = raw.size();
  if (uncompress(raw.data(), &raw_size, idat.data(), idat.size()) != Z_OK || raw_size != raw.size())
    throw std::runtime_error("inflate failed");
  for (std::uint32_t y = 0; y < d.height; ++y) {
    if (raw[y * (row + 1)] != 0) throw std::runtime_error("filter type not 0");
    d.rgb.insert(d.rgb.end(), raw.begin() + y * (row + 1) + 1, raw.begin() + (y + 1) * (row + 1));
  }
  return d;
}

bool is_background(const Image& img, int x, int y) { return img.pixel(x, y) == kBackgroundColour; }

}  // namespace

TEST_CASE("Render: one sphere is a disc of its true radius at its projected centre",
          "[sim][render]") {
  // r = 0.2 mm at 1e5 px/m: 20 px; centre (x, z) = (0.5 mm, 0.4 mm) below the top edge z = 0.7 mm
  const double r = 2e-4;
  const FinalState s = spheres({{5e-4, 3e-4, 4e-4}}, r, {1});
  Camera cam;
  cam.pixels_per_metre = 1e5;
  cam.left = 0.0;
  cam.top = 7e-4;
  cam.width = 100;
  cam.height = 80;
  for (const View v : {View::side, View::top}) {
    cam.view = v;
    const Image img = render_spheres(s, fragment_colours(s.fragment), cam);
    REQUIRE(img.width == 100);
    REQUIRE(img.height == 80);
    double count = 0, sx = 0, sy = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        if (!is_background(img, x, y)) {
          ++count;
          sx += x + 0.5;
          sy += y + 0.5;
        }
    const double pr = r * cam.pixels_per_metre;
    CHECK(count == Approx(M_PI * pr * pr).epsilon(0.02));
    CHECK(sx / count == Approx(50.0).margin(0.05));  // x = 0.5 mm
    // side: image up is z = 0.4 mm -> 30 px below the top; top: image up is y = 0.3 mm -> 40 px
    CHECK(sy / count == Approx(v == View::side ? 30.0 : 40.0).margin(0.05));
  }
}

TEST_CASE("Render: a nearer sphere hides a farther one (depth buffer)", "[sim][render]") {
  // two spheres on one line of sight along y (side view looks along +y: smaller y is nearer)
  Camera cam;
  cam.pixels_per_metre = 1e5;
  cam.top = 1e-3;
  cam.width = cam.height = 100;
  for (const bool grey_in_front : {true, false}) {
    // centres on the centre of pixel (50, 50): (x, z) = (50.5, 100 - 50.5) px / 1e5 px/m
    const FinalState s = spheres(
        {{5.05e-4, grey_in_front ? -1e-3 : 1e-3, 4.95e-4}, {5.05e-4, 0.0, 4.95e-4}}, 3e-4, {0, 1});
    const auto colour = fragment_colours(s.fragment);
    const Image img = render_spheres(s, colour, cam);
    const Rgb c = img.pixel(50, 50);  // centre: the surface faces the viewer
    const Rgb front = grey_in_front ? colour[0] : colour[1];
    // shade at the centre: 0.35 + 0.65 l_w with l_w = 0.70 / |(-0.45, 0.55, 0.70)|
    const double shade = 0.35 + 0.65 * 0.70 / std::sqrt(0.45 * 0.45 + 0.55 * 0.55 + 0.70 * 0.70);
    for (int k = 0; k < 3; ++k) CHECK(std::abs(c[k] - front[k] * shade) <= 1.0);
  }
  // order of drawing does not matter: the far sphere listed last still loses
  const FinalState s = spheres({{5e-4, -1e-3, 5e-4}, {5e-4, 1e-3, 5e-4}}, 3e-4, {0, 1});
  const FinalState t = spheres({{5e-4, 1e-3, 5e-4}, {5e-4, -1e-3, 5e-4}}, 3e-4, {1, 0});
  CHECK(render_spheres(s, fragment_colours(s.fragment), cam).rgb ==
        render_spheres(t, fragment_colours(t.fragment), cam).rgb);
}

TEST_CASE(
    "Render: Lambert shading is brightest towards the light (upper left) and darkest opposite",
    "[sim][render]") {
  Camera cam;
  cam.pixels_per_metre = 1e5;
  cam.top = 1e-3;
  cam.width = cam.height = 100;
  const FinalState s = spheres({{5e-4, 0.0, 5e-4}}, 4e-4, {0});
  const Image img = render_spheres(s, fragment_colours(s.fragment), cam);
  const int lit = img.pixel(38, 36)[0], centre = img.pixel(50, 50)[0], dark = img.pixel(80, 70)[0];
  CHECK(lit > centre);
  CHECK(centre > dark);
  // opposite the light only the ambient term is left: 0.35 x the base grey
  CHECK(dark == Approx(0.35 * kLargestFragmentColour[0]).margin(1.0));
}

TEST_CASE("Render: fragments get their own colours, the largest is grey, single particles dark",
          "[sim][render]") {
  const std::vector<std::int64_t> frag = {0, 0, 1, 1, 2, 2, 3, 4, 5, 5, 6, 6};
  const auto c = fragment_colours(frag);
  CHECK(c[0] == kLargestFragmentColour);
  CHECK(c[6] == kDebrisColour);  // fragment 3 has one particle
  CHECK(c[7] == kDebrisColour);
  CHECK(c[2] == c[3]);
  const std::vector<Rgb> multi = {c[0], c[2], c[4], c[8], c[10]};  // fragments 0, 1, 2, 5, 6
  for (std::size_t a = 0; a < multi.size(); ++a)
    for (std::size_t b = a + 1; b < multi.size(); ++b) CHECK(multi[a] != multi[b]);
  // the coloured ones are not grey (R, G, B not all equal)
  CHECK_FALSE((c[2][0] == c[2][1] && c[2][1] == c[2][2]));
  CHECK_THROWS_WITH(fragment_colours({0, -1}), Contains("particle 1 has fragment id -1"));
}

TEST_CASE("Render: the picture frames the particles, draws the wall, a scale bar and the caption",
          "[sim][render]") {
  // a 2 mm row of touching spheres on the wall
  std::vector<std::array<double, 3>> x;
  std::vector<std::int64_t> f;
  for (int k = 0; k < 10; ++k) {
    x.push_back({(k - 4.5) * 2e-4, 0.0, 1e-4});
    f.push_back(k < 5 ? 0 : 1);
  }
  const FinalState s = spheres(x, 1e-4, f);
  PictureParams p;
  p.width = 500;
  p.caption = "row   v0 = 1 m/s";
  const Image side = render_picture(s, p);
  CHECK(side.width == 500);
  CHECK(side.height > 0);
  std::size_t grey = 0, coloured = 0;
  for (int y = 0; y < side.height; ++y)
    for (int xx = 0; xx < side.width; ++xx) {
      const Rgb c = side.pixel(xx, y);
      grey += c[0] == c[1] && c[1] == c[2] && c[0] > 100 && c[0] < 200 && c[0] != 214;
      coloured += !(c[0] == c[1] && c[1] == c[2]);
    }
  CHECK(grey > 100);
  CHECK(coloured > 100);
  p.views = PictureViews::both;
  const Image both = render_picture(s, p);
  CHECK(both.width == 500);
  CHECK(scale_bar_length(0.7e-3) == Approx(0.5e-3));
  CHECK(scale_bar_length(1.9e-3) == Approx(1e-3));
  CHECK(scale_bar_length(2e-3) == Approx(2e-3));
  CHECK(scale_bar_length(0.03e-3) == Approx(0.02e-3));
}

TEST_CASE("PNG: encode then decode gives the exact pixels back", "[sim][render][png]") {
  const std::uint32_t w = 37, h = 23;  // odd sizes: no row padding assumptions
  std::vector<std::uint8_t> rgb(3 * w * h);
  std::uint32_t state = 12345;  // fixed LCG seed (Numerical Recipes' ranqd1 constants)
  for (auto& v : rgb) {
    state = 1664525u * state + 1013904223u;
    v = static_cast<std::uint8_t>(state >> 24);
  }
  const auto bytes = encode_png_rgb(w, h, rgb);
  const Decoded d = decode_png(bytes);
  CHECK(d.width == w);
  CHECK(d.height == h);
  CHECK(d.rgb == rgb);

  const fs::path file = scratch("roundtrip.png");
  write_png_rgb(file, w, h, rgb);
  std::ifstream is(file, std::ios::binary);
  const std::vector<std::uint8_t> back((std::istreambuf_iterator<char>(is)),
                                       std::istreambuf_iterator<char>());
  CHECK(back == bytes);
  CHECK(decode_png(back).rgb == rgb);

  CHECK_THROWS_WITH(encode_png_rgb(0, 5, {}),
                    Contains("0 x 5 pixels") && Contains("[1, 2^31 - 1]"));
  CHECK_THROWS_WITH(encode_png_rgb(2, 2, std::vector<std::uint8_t>(11)),
                    Contains("needs 12 RGB bytes, got 11"));
}

TEST_CASE("Render: bad input is refused naming what is wrong", "[sim][render]") {
  Camera cam;
  cam.width = cam.height = 10;
  CHECK_THROWS_WITH(render_spheres(FinalState{}, {}, cam), Contains("no particles to draw"));
  FinalState s = spheres({{0, 0, 1e-4}, {1e-4, 0, 1e-4}}, 5e-5, {0, 1});
  const auto colour = fragment_colours(s.fragment);
  Camera zero = cam;
  zero.width = 0;
  CHECK_THROWS_WITH(render_spheres(s, colour, zero),
                    Contains("Camera::width x height = 0 x 10") && Contains("> 0"));
  PictureParams p;
  p.width = 0;
  CHECK_THROWS_WITH(render_picture(s, p),
                    Contains("PictureParams::width = 0") && Contains("[64, 20000]"));
  s.y[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(render_spheres(s, colour, cam),
                    Contains("particle 1 has a non-finite position"));
  s.y[1] = 0.0;
  s.radius[0] = 0.0;
  CHECK_THROWS_WITH(render_picture(s, PictureParams{}), Contains("particle 0 has radius 0 m"));
  s.radius[0] = 5e-5;
  s.fragment.pop_back();
  CHECK_THROWS_WITH(render_picture(s, PictureParams{}),
                    Contains("column fragment has 1 entries, x has 2"));
  CHECK_THROWS_WITH(picture_views_from_string("front"),
                    Contains("--view = front") && Contains("side, top, both, cut or side+cut"));
}

TEST_CASE("Run file: read_final_state returns what the run file holds, or names what is missing",
          "[sim][render]") {
  FinalState s = spheres({{0, 0, 1e-4}, {1e-4, 2e-4, 3e-4}, {5e-4, 0, 1e-4}}, 5e-5, {0, 0, 1});
  s.vx = {1, 2, 3};
  s.beam_i = {0, 1};
  s.beam_j = {1, 2};
  s.beam_intact = {1, 0};
  s.beam_rest_length = {1e-4, 2e-4};
  s.beam_heal_count = {0, 2};
  const fs::path file = scratch("final.h5");
  {
    fragkit::H5Writer w(file);
    RunResult r;
    r.final_state = s;
    Scene sc;
    write_run_groups(w, sc, Packing{}, r);
  }
  const FinalState back = read_final_state(fragkit::H5Reader(file));
  CHECK(back.x == s.x);
  CHECK(back.y == s.y);
  CHECK(back.z == s.z);
  CHECK(back.vx == s.vx);
  CHECK(back.radius == s.radius);
  CHECK(back.fragment == s.fragment);
  CHECK(back.beam_j == s.beam_j);
  CHECK(back.beam_intact == s.beam_intact);
  CHECK(back.beam_heal_count == s.beam_heal_count);

  const fs::path empty = scratch("no_final.h5");
  {
    fragkit::H5Writer w(empty);
    const std::vector<double> m{1.0};
    w.write("fragments/mass", m);
  }
  CHECK_THROWS_WITH(read_final_state(fragkit::H5Reader(empty)),
                    Contains("no_final.h5") && Contains("no final state") &&
                        Contains("output.final_state = false"));
}

TEST_CASE(
    "Render: framing holds the central 98 % of the mass and all of the largest fragment, debris "
    "outside is counted",
    "[sim][render]") {
  // a 7 x 7 x 7 block of spheres (fragment 0) on the wall, and one debris particle 10 cm away
  std::vector<std::array<double, 3>> x;
  for (int k = 0; k < 7; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 7; ++i) x.push_back({(i - 3) * 2e-4, (j - 3) * 2e-4, 1e-4 + k * 2e-4});
  const FinalState ball = spheres(x, 1e-4, std::vector<std::int64_t>(x.size(), 0));
  std::vector<std::array<double, 3>> xd = x;
  xd.push_back({0.1, 0.0, 0.05});
  std::vector<std::int64_t> fd(x.size(), 0);
  fd.push_back(1);
  const FinalState debris = spheres(xd, 1e-4, fd);

  const PictureFrame f = picture_frame(debris, View::side, 0.98);
  CHECK(f.u0 == Approx(-3 * 2e-4 - 1e-4));
  CHECK(f.u1 == Approx(3 * 2e-4 + 1e-4));
  CHECK(f.v0 == 0.0);
  CHECK(f.v1 == Approx(1e-4 + 6 * 2e-4 + 1e-4));
  CHECK(picture_frame(debris, View::side, 1.0).u1 == Approx(0.1 + 1e-4));

  PictureParams p;
  p.width = 400;
  p.views = PictureViews::both;
  p.caption = "block";
  std::int64_t out_ball = -1, out_debris = -1, out_all = -1;
  const Image a = render_picture(ball, p, &out_ball);
  const Image b = render_picture(debris, p, &out_debris);
  CHECK(out_ball == 0);
  CHECK(out_debris == 1);
  REQUIRE(a.height == b.height);
  // the panels are pixel for pixel those of the block alone (only the caption line differs)
  bool same = true;
  for (int y = 0; y < a.height / 2; ++y)
    for (int xx = 0; xx < a.width; ++xx) same = same && a.pixel(xx, y) == b.pixel(xx, y);
  CHECK(same);
  CHECK(a.rgb != b.rgb);  // "1 particle outside the frame" in the caption

  // framing every particle: nothing outside, and the block shrinks to a few pixels
  p.frame_mass_fraction = 1.0;
  const Image c = render_picture(debris, p, &out_all);
  CHECK(out_all == 0);
  auto inked = [](const Image& img) {
    std::size_t n = 0;
    for (int y = 0; y < img.height / 2; ++y)
      for (int xx = 0; xx < img.width; ++xx) n += img.pixel(xx, y) != kBackgroundColour;
    return n;
  };
  CHECK(inked(c) < inked(a) / 4);

  // debris of the largest fragment itself is always framed
  FinalState one = debris;
  one.fragment.back() = 0;
  std::int64_t out_one = -1;
  render_picture(one, PictureParams{}, &out_one);
  CHECK(out_one == 0);
  CHECK(picture_frame(one, View::top, 0.98).u1 == Approx(0.1 + 1e-4));

  p.frame_mass_fraction = 0.0;
  CHECK_THROWS_WITH(render_picture(debris, p),
                    Contains("PictureParams::frame_mass_fraction = 0") && Contains("in (0, 1]"));
}
