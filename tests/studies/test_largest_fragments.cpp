#include <catch2/catch.hpp>
#include <cmath>

#include "fragkit/error.hpp"
#include "fragkit/studies/largest_fragments.hpp"

using fragkit::FragmentTable;

namespace {
// One impact per (velocity, realization): a residue of mass 1 - m2 - rest, a second piece m2,
// and ten small pieces of 1e-3 each.
void add_impact(FragmentTable& t, std::int64_t id, double m2) {
  const double small = 1e-3;
  const double big = 1.0 - m2 - 10 * small;
  for (double m : {big, m2}) {
    t.mass.push_back(m);
    t.sample.push_back(id);
  }
  for (int k = 0; k < 10; ++k) {
    t.mass.push_back(small);
    t.sample.push_back(id);
  }
}
FragmentTable finish(FragmentTable t) {
  t.m0 = 1.0;
  t.mass_rel = t.mass;
  return t;
}
}  // namespace

TEST_CASE("Largest fragments: M_max and M_2nd per impact", "[sim][sweep]") {
  FragmentTable t;
  add_impact(t, 0, 0.2);
  add_impact(t, 1, 0.05);
  t = finish(t);
  auto p = fragkit::sim::largest_per_sample(t);
  REQUIRE(p.size() == 2);
  CHECK(p[0].m_max == Approx(0.79));
  CHECK(p[0].m_2nd == Approx(0.2));
  CHECK(p[1].m_max == Approx(0.94));
  CHECK(p[1].m_2nd == Approx(0.05));
}

TEST_CASE("Largest fragments: v_c is the vertex of a parabolic <M_2nd> peak", "[sim][sweep]") {
  // <M_2nd>(v) = 0.3 - 1e-4 (v - 37)^2 sampled at 10, 20, ..., 60 m/s, three realizations each
  // (identical), so the parabola through the top three points is exact: v_c = 37 m/s.
  FragmentTable t;
  std::vector<double> velocity;
  std::int64_t id = 0;
  for (double v = 10; v <= 60; v += 10)
    for (int r = 0; r < 3; ++r) {
      add_impact(t, id++, 0.3 - 1e-4 * (v - 37) * (v - 37));
      velocity.push_back(v);
    }
  t = finish(t);
  auto avg = fragkit::sim::average_by_velocity(t, velocity);
  REQUIRE(avg.size() == 6);
  CHECK(avg[2].velocity == 30);
  CHECK(avg[2].realizations == 3);
  CHECK(avg[2].m_2nd_mean == Approx(0.3 - 1e-4 * 49));
  CHECK(avg[2].m_2nd_err == Approx(0).margin(1e-15));
  auto c = fragkit::sim::critical_velocity(t, velocity, 50, 7);
  CHECK(c.v_c == Approx(37));
  CHECK_FALSE(c.at_edge);
  CHECK(c.v_c_err == Approx(0).margin(1e-9));  // identical realizations: no spread
}

TEST_CASE("Largest fragments: scatter between realizations gives a bootstrap error on v_c",
          "[sim][sweep]") {
  FragmentTable t;
  std::vector<double> velocity;
  std::int64_t id = 0;
  for (double v = 10; v <= 60; v += 10)
    for (int r = 0; r < 4; ++r) {
      const double noise = 0.02 * ((r % 2) ? 1 : -1) * (v == 40 ? 2 : 1);
      add_impact(t, id++, std::max(0.01, 0.3 - 1e-4 * (v - 37) * (v - 37) + noise));
      velocity.push_back(v);
    }
  t = finish(t);
  auto a = fragkit::sim::critical_velocity(t, velocity, 200, 3);
  auto b = fragkit::sim::critical_velocity(t, velocity, 200, 3);
  CHECK(a.v_c == Approx(37).margin(1e-9));  // the means are unchanged by symmetric noise
  CHECK(a.v_c_err > 0.1);
  CHECK(a.v_c_err < 10);
  CHECK(a.v_c_err == b.v_c_err);  // seeded
}

TEST_CASE("Largest fragments: a maximum at the last velocity is flagged", "[sim][sweep]") {
  FragmentTable t;
  std::vector<double> velocity;
  for (int k = 0; k < 3; ++k) {
    add_impact(t, k, 0.1 * (k + 1));
    velocity.push_back(20.0 * (k + 1));
  }
  t = finish(t);
  auto c = fragkit::sim::critical_velocity(t, velocity);
  CHECK(c.at_edge);
  CHECK(c.v_c == 60);
  CHECK_THROWS_WITH(fragkit::sim::critical_velocity(t, {20.0, 40.0}),
                    Catch::Contains("sample id 2 has no impact velocity"));
}
