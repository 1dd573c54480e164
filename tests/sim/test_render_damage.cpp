// Crack pictures: the broken share of each particle's beams, its colour ramp, the mid-plane
// cut (which particles the slab keeps) and both in render_picture.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <vector>

#include "fragkit/error.hpp"
#include "fragkit/sim/render/damage.hpp"
#include "fragkit/sim/render/render.hpp"
#include "render_fixtures.hpp"

using namespace fragkit::sim;
using Catch::Contains;

namespace {

using test::spheres;

void beam(FinalState& s, int i, int j, bool intact) {
  s.beam_i.push_back(i);
  s.beam_j.push_back(j);
  s.beam_intact.push_back(intact ? 1 : 0);
  s.beam_rest_length.push_back(1e-4);
  s.beam_heal_count.push_back(0);
}

bool reddish(const Rgb& c) { return c[0] > c[1] + 60 && c[0] > c[2] + 60; }
bool grey(const Rgb& c) { return c[0] == c[1] && c[1] == c[2]; }

}  // namespace

TEST_CASE("Damage: each particle's share is its broken / initial beams, healing beams ignored",
          "[sim][render][damage]") {
  FinalState s =
      spheres({{0, 0, 1}, {1, 0, 1}, {2, 0, 1}, {3, 0, 1}, {4, 0, 1}}, 0.1, {0, 0, 0, 0, 1});
  beam(s, 0, 1, true);
  beam(s, 0, 2, false);
  beam(s, 0, 3, false);
  beam(s, 1, 2, true);
  beam(s, 2, 3, false);  // made for healing (after the 4 initial beams), broken again
  const auto share = broken_beam_share(s, 4);
  REQUIRE(share.size() == 5);
  CHECK(share[0] == Approx(2.0 / 3.0));  // 3 beams, 2 broken
  CHECK(share[1] == 0.0);
  CHECK(share[2] == 0.5);  // (0,2) broken, (1,2) intact; (2,3) is not an initial beam
  CHECK(share[3] == 1.0);
  CHECK(share[4] == -1.0);                // no beam
  const auto all = broken_beam_share(s);  // every listed beam counts
  CHECK(all[2] == Approx(2.0 / 3.0));
  CHECK(all[3] == 1.0);
  CHECK_THROWS_WITH(broken_beam_share(s, 6), Contains("6 initial beams, but the state lists 5"));
  s.beam_j[1] = 7;
  CHECK_THROWS_WITH(broken_beam_share(s, 4), Contains("beam 1 joins particles 0 and 7 of 5"));
  s.beam_intact.pop_back();
  CHECK_THROWS_WITH(broken_beam_share(s), Contains("beam columns"));
}

TEST_CASE("Damage: the colour ramp runs grey -> orange -> red -> dark red, linear between stops",
          "[sim][render][damage]") {
  CHECK(damage_colour(0.0) == Rgb{200, 200, 200});
  CHECK(damage_colour(0.15) == Rgb{253, 208, 120});
  CHECK(damage_colour(0.35) == Rgb{245, 140, 50});
  CHECK(damage_colour(0.6) == Rgb{210, 30, 30});
  CHECK(damage_colour(1.0) == Rgb{80, 0, 30});
  CHECK(damage_colour(2.0) == Rgb{80, 0, 30});    // clamped
  CHECK(damage_colour(0.8) == Rgb{145, 15, 30});  // halfway between red and dark red
  CHECK(damage_colour(-1.0) == kNoBeamColour);
  // darker (sum of channels) with every step of damage
  int last = 1000;
  for (int k = 0; k <= 20; ++k) {
    const Rgb c = damage_colour(k / 20.0);
    const int sum = c[0] + c[1] + c[2];
    CHECK(sum <= last);
    last = sum;
  }
}

TEST_CASE("Damage: render_spheres shades a damage colour like any other at the disc centre",
          "[sim][render][damage]") {
  // one sphere per share, centres on pixel centres, camera of known mapping
  FinalState s = spheres(
      {{1.05e-4, 0, 5.05e-4}, {3.05e-4, 0, 5.05e-4}, {5.05e-4, 0, 5.05e-4}, {7.05e-4, 0, 5.05e-4}},
      0.8e-4, {0, 0, 0, 0});
  beam(s, 0, 1, true);
  beam(s, 1, 2, false);
  beam(s, 2, 3, false);
  beam(s, 1, 3, true);
  const auto share = broken_beam_share(s);  // 0, 1/3, 1, 1/2
  REQUIRE(share == std::vector<double>{0.0, 1.0 / 3.0, 1.0, 0.5});
  Camera cam;
  cam.pixels_per_metre = 1e5;
  cam.top = 1e-3;
  cam.width = cam.height = 100;
  const Image img = render_spheres(s, damage_colours(share), cam);
  const double shade = 0.35 + 0.65 * 0.70 / std::sqrt(0.45 * 0.45 + 0.55 * 0.55 + 0.70 * 0.70);
  for (std::size_t i = 0; i < 4; ++i) {
    const Rgb want = damage_colour(share[i]);
    const Rgb got = img.pixel(10 + 20 * static_cast<int>(i), 49);
    for (int k = 0; k < 3; ++k) CHECK(std::abs(got[k] - want[k] * shade) <= 1.0);
  }
}

TEST_CASE("Cut: the slab keeps exactly the particles with |y - y_c| < slab / 2",
          "[sim][render][damage]") {
  // y_c is the mass-weighted mean y: masses 1, 1, 2, 1, 1 at y = -3, -1, 0.5, 1, 3 -> 1 / 6
  FinalState s =
      spheres({{0, -3, 1}, {0, -1, 1}, {0, 0.5, 1}, {0, 1, 1}, {0, 3, 1}}, 0.25, {0, 0, 0, 0, 0});
  s.mass[2] = 2e-6;
  const double yc = cut_plane_y(s);
  CHECK(yc == Approx(1.0 / 6.0).epsilon(1e-12));
  CHECK(cut_slab_mask(s, yc, 2.0) == std::vector<std::uint8_t>{0, 0, 1, 1, 0});  // |y - yc| < 1
  CHECK(cut_slab_mask(s, yc, 2.5) == std::vector<std::uint8_t>{0, 1, 1, 1, 0});
  CHECK(cut_slab_mask(s, 0.0, 2.0) == std::vector<std::uint8_t>{0, 0, 1, 0, 0});  // |1| not < 1
  CHECK(cut_slab_mask(s, yc, 7.0) == std::vector<std::uint8_t>{1, 1, 1, 1, 1});
  CHECK(default_cut_slab(s) == Approx(1.0));  // 2 diameters of r = 0.25
  s.mass.clear();                             // without masses the weights are r^3: equal here
  CHECK(cut_plane_y(s) == Approx(0.5 / 5.0));
}

TEST_CASE("Cut: the cut panel drops the particles in front of the slab, damage adds a colour bar",
          "[sim][render][damage]") {
  // A in the centre plane (fragment 0, grey); B in front of it (viewer at -y) and C behind it,
  // one fragment of two (a hue); y_c = 0, default slab 2 diameters keeps only A.
  const double r = 1e-4;
  const FinalState s =
      spheres({{0, 0, 2 * r}, {0, -5 * r, 2 * r}, {0, 5 * r, 2 * r}}, r, {0, 1, 1});
  PictureParams p;
  p.width = 400;
  p.frame_mass_fraction = 1.0;
  auto count_coloured = [](const Image& img, int x0, int x1, int rows) {
    int n = 0;
    for (int y = 0; y < rows; ++y)
      for (int x = x0; x < x1; ++x) n += !grey(img.pixel(x, y));
    return n;
  };
  p.views = PictureViews::side_cut;
  const Image both = render_picture(s, p);
  const int rows = both.height * 2 / 3;              // the panels, above the scale bar and caption
  CHECK(count_coloured(both, 0, 200, rows) > 100);   // side: B hides A
  CHECK(count_coloured(both, 200, 400, rows) == 0);  // cut: only A, grey
  int a_pixels = 0;  // A is drawn there: shaded grey, not background, wall or label ink
  for (int y = 0; y < rows; ++y)
    for (int x = 200; x < 400; ++x) {
      const Rgb c = both.pixel(x, y);
      a_pixels += grey(c) && c[0] != 255 && c[0] != 214 && c[0] != 90 && c[0] != 110;
    }
  CHECK(a_pixels > 100);
  p.views = PictureViews::cut;
  const Image cut = render_picture(s, p);
  CHECK(cut.width == 400);
  CHECK(count_coloured(cut, 0, 400, cut.height * 2 / 3) == 0);
  p.slab = 12 * r;  // a slab holding B: its hue is back
  CHECK(count_coloured(render_picture(s, p), 0, 400, cut.height * 2 / 3) > 100);

  // damage: A intact, B and C broken -> the side view is reddish in front, the cut grey;
  // the colour bar (below the panels) has the ramp's end colours unshaded
  FinalState d = s;
  beam(d, 0, 1, true);
  beam(d, 1, 2, false);
  beam(d, 0, 2, true);
  beam(d, 1, 2, false);
  // shares: A 0, B 2/3, C 2/3
  p.slab = 0;
  p.views = PictureViews::side_cut;
  p.colour = PictureColour::damage;
  const Image dmg = render_picture(d, p);
  int red_side = 0, red_cut = 0, bar_end = 0;
  for (int y = 0; y < dmg.height; ++y)
    for (int x = 0; x < dmg.width; ++x) {
      const Rgb c = dmg.pixel(x, y);
      if (y < rows) (x < 200 ? red_side : red_cut) += reddish(c);
      bar_end += c == damage_colour(1.0);
    }
  CHECK(red_side > 100);
  CHECK(red_cut == 0);
  CHECK(bar_end > 0);
  p.slab = -1;
  CHECK_THROWS_WITH(render_picture(d, p), Contains("PictureParams::slab = -1"));
  CHECK(picture_views_from_string("side+cut") == PictureViews::side_cut);
  CHECK(picture_views_from_string("cut") == PictureViews::cut);
  CHECK(picture_colour_from_string("damage") == PictureColour::damage);
  CHECK_THROWS_WITH(picture_colour_from_string("red"),
                    Contains("--colour = red") && Contains("fragment or damage"));
}
