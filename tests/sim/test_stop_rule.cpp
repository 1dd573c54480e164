// The stop rule (stop_rule.hpp, docs/model.md §6): the quiet window's bookkeeping on scripted
// events, and whole runs: a particle and a ball bouncing off the wall, a flickering pair,
// debris lying on the wall.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "engine_fixtures.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/fragments.hpp"
#include "fragkit/sim/simulation.hpp"
#include "fragkit/sim/stop_rule.hpp"

using namespace fragkit::sim;

namespace {
constexpr double kR = 1e-4;

// Books `n` steps from `from` on: counting as given, no events; returns whether it filled.
bool quiet_steps(QuietWindow& w, std::int64_t& step, std::int64_t n, bool counting,
                 const std::vector<std::int32_t>& heal_count) {
  bool full = false;
  for (std::int64_t k = 0; k < n && !full; ++k) full = w.book(++step, counting, {}, {}, heal_count);
  return full;
}

// A beam (0) that breaks every `period` steps from step 1 on and heals `heal_after` steps
// later, for `n` steps, all counting; returns the step at which the window filled, or -1.
std::int64_t flicker(QuietCounts counts, std::int64_t window, std::int64_t lag, std::int64_t period,
                     std::int64_t heal_after, std::int64_t n) {
  QuietWindow w(counts, window, lag);
  std::vector<std::int32_t> heal_count{0};
  const std::vector<std::int32_t> beam{0};
  for (std::int64_t s = 1; s <= n; ++s) {
    const bool brk = s % period == 1, heal = s > heal_after && (s - heal_after) % period == 1;
    if (heal) ++heal_count[0];
    if (w.book(s, true, brk ? beam : std::vector<std::int32_t>{},
               heal ? beam : std::vector<std::int32_t>{}, heal_count))
      return s;
  }
  return -1;
}

// A scene for a lone particle or small ball: frictionless, no damping, one thread.
Scene bounce_scene(double dt, double quiet_time) {
  Scene sc = test::unbreakable_scene();
  sc.integration.time_step = dt;
  sc.integration.quiet_steps = 100;
  sc.integration.quiet_time = quiet_time;
  sc.integration.max_time = 2e-5;
  sc.output.progress = false;
  sc.output.bond_log = false;
  sc.output.final_state = false;
  return sc;
}
// A bonded, slightly overlapping pair on the wall (healing with t_h = 0, one thread), and
// its drop at 10 m/s.
Scene pair_scene(QuietCounts counts, double quiet_time) {
  Scene sc;
  sc.integration.threads = 1;
  sc.integration.safety = 0.05;
  sc.integration.quiet_steps = 100;
  sc.integration.quiet_time = quiet_time;
  sc.integration.quiet_counts = counts;
  sc.healing.healing_time = 0.0;
  return sc;
}
Packing bonded_pair() {
  Packing p;
  p.position = {{0, 0, kR}, {2 * kR - 1e-3 * kR, 0, kR}};
  p.radius = {kR, kR};
  p.bonds = {{0, 1}};
  return place_on_wall(p);
}
void drop(Engine& e) {
  for (V3& v : e.mutable_state().v) v = {0, 0, -10.0};
  e.refresh();
}
}  // namespace

TEST_CASE("Stop rule: the window is max(quiet_steps, quiet_time / dt) steps, fixed in time",
          "[sim][stop]") {
  IntegrationParams ip;
  ip.quiet_steps = 1000;
  ip.quiet_time = 10e-6;
  CHECK(quiet_window_steps(ip, 1e-9) == 10000);
  CHECK(quiet_window_steps(ip, 2.5e-9) == 4000);
  CHECK(quiet_window_steps(ip, 1.5e-8) == 1000);  // quiet_steps is the floor
  CHECK(quiet_window_steps(ip, 3e-9) == 3334);    // rounded up: at least quiet_time
  Scene sc;
  sc.integration.quiet_counts = QuietCounts::openings;
  CHECK(opening_lag_steps(sc, 1e-9) == 0);    // brittle: every break is an opening
  CHECK(split_persist_steps(sc, 1e-9) == 0);  // brittle: a split is final at once
  sc.healing.healing_time = 0.0;
  CHECK(opening_lag_steps(sc, 1e-9) == 2);
  CHECK(split_persist_steps(sc, 1e-9) == 1000);  // split_time 1 us
  sc.healing.healing_time = 2.5e-8;
  CHECK(opening_lag_steps(sc, 1e-9) == 27);
  sc.integration.quiet_counts = QuietCounts::breaks;
  CHECK(opening_lag_steps(sc, 1e-9) == 0);
  sc.healing.healing_time = 2.5e-6;  // D is at least t_h + 2 steps
  CHECK(split_persist_steps(sc, 1e-9) == 2502);
}

TEST_CASE("Stop rule: counted steps fill the window, steps that do not count leave it as is",
          "[sim][stop]") {
  const std::vector<std::int32_t> none;
  QuietWindow w(QuietCounts::openings, 50, 0);
  std::int64_t step = 0;
  CHECK_FALSE(quiet_steps(w, step, 1000, false, none));  // before contact / on the wall
  CHECK(w.quiet() == 0);
  CHECK_FALSE(quiet_steps(w, step, 30, true, none));
  CHECK_FALSE(quiet_steps(w, step, 500, false, none));
  CHECK(w.quiet() == 30);
  CHECK(quiet_steps(w, step, 100, true, none));
  CHECK(w.quiet() == 50);
  CHECK(step == 1530 + 20);
}

TEST_CASE("Stop rule: a break that stays open restarts the window from its own step",
          "[sim][stop]") {
  std::vector<std::int32_t> heal_count{0, 0};
  const std::vector<std::int32_t> beam1{1};
  QuietWindow w(QuietCounts::openings, 100, 5);
  std::int64_t step = 0;
  REQUIRE_FALSE(quiet_steps(w, step, 60, true, heal_count));
  REQUIRE_FALSE(w.book(++step, true, beam1, {}, heal_count));  // step 61: beam 1 breaks
  // undecided for 5 steps: the resolved count waits at step 60
  REQUIRE_FALSE(quiet_steps(w, step, 4, true, heal_count));
  CHECK(w.quiet() == 60);
  CHECK(w.frontier() == 60);
  REQUIRE_FALSE(quiet_steps(w, step, 1, true, heal_count));  // step 66: not healed -> opening
  CHECK(w.frontier() == 66);
  CHECK(w.quiet() == 5);  // steps 62 ... 66
  REQUIRE_FALSE(quiet_steps(w, step, 94, true, heal_count));
  CHECK(quiet_steps(w, step, 1, true, heal_count));
  CHECK(step == 61 + 100);  // the window after the opening's step
}

TEST_CASE("Stop rule: a flickering beam stops a run under openings, not under breaks or events",
          "[sim][stop]") {
  // breaks every 40 steps and heals 1 step later (t_h = 0: lag 2); window 500 steps
  CHECK(flicker(QuietCounts::openings, 500, 2, 40, 1, 20000) == 500);  // no opening at all
  CHECK(flicker(QuietCounts::breaks, 500, 2, 40, 1, 20000) == -1);
  CHECK(flicker(QuietCounts::breaks_and_heals, 500, 2, 40, 1, 20000) == -1);
  // healed only after 3 steps: each break is an opening
  CHECK(flicker(QuietCounts::openings, 500, 2, 40, 3, 20000) == -1);
  // one break at step 1, healed at step 2: the window after the last event
  CHECK(flicker(QuietCounts::breaks, 500, 2, 20001, 1, 20000) == 1 + 500);
  CHECK(flicker(QuietCounts::breaks_and_heals, 500, 2, 20001, 1, 20000) == 2 + 500);
  CHECK(flicker(QuietCounts::openings, 500, 2, 20001, 3, 20000) == 1 + 500);
}

TEST_CASE("Stop rule: the fragment partition shows a split once it lasted, a join at once",
          "[sim][stop]") {
  // the chain 0 - 1 - 2 - 3 (beams 0, 1, 2); a broken beam still links for D = 5 steps
  BeamSet b;
  b.i = {0, 1, 2};
  b.j = {1, 2, 3};
  b.intact = {1, 1, 1};
  b.broken_step = {-1, -1, -1};
  const std::int64_t D = 5;
  FragmentPartition part;
  CHECK_FALSE(part.update(4, b, 0, D));  // the first call records
  CHECK(part.roots() == std::vector<std::int32_t>{0, 0, 0, 0});
  b.intact[1] = 0, b.broken_step[1] = 10;  // beam 1 breaks at step 10
  CHECK_FALSE(part.update(4, b, 12, D));
  CHECK_FALSE(part.update(4, b, 14, D));  // 4 steps: still flicker
  CHECK(part.update(4, b, 15, D));        // 5 steps: split
  CHECK(part.roots() == std::vector<std::int32_t>{0, 0, 2, 2});
  CHECK_FALSE(part.update(4, b, 16, D));
  b.intact[1] = 1;  // heals at step 20: a join shows at once
  CHECK(part.update(4, b, 20, D));
  CHECK(part.roots() == std::vector<std::int32_t>{0, 0, 0, 0});
  b.intact[2] = 0, b.broken_step[2] = 30;  // breaks at 30, heals at 32: never split
  CHECK_FALSE(part.update(4, b, 31, D));
  b.intact[2] = 1;
  CHECK_FALSE(part.update(4, b, 33, D));
  CHECK_FALSE(part.update(4, b, 40, D));
  // without healing there are no break steps: a split is final at once
  BeamSet brittle = b;
  brittle.broken_step.clear();
  FragmentPartition p2;
  CHECK_FALSE(p2.update(4, brittle, 0, D));
  brittle.intact[0] = 0;
  CHECK(p2.update(4, brittle, 1, D));
  CHECK(p2.roots() == std::vector<std::int32_t>{0, 1, 1, 1});
  // link_fragments with persist 0 is the partition over the intact beams
  std::vector<std::int32_t> parent;
  b.intact[0] = 0, b.broken_step[0] = 50;
  link_fragments(4, b, 51, 0, parent);
  CHECK(cluster_root(parent, 1) == 1);
  link_fragments(4, b, 51, D, parent);
  CHECK(cluster_root(parent, 1) == 0);
}

TEST_CASE("Stop rule: the window's state restores to the same decisions", "[sim][stop]") {
  // beams 0 and 1 break every 7 steps and heal 2 steps later (no openings); beam 3 breaks
  // for good every 11 steps up to step 200 (openings); 4 of 5 steps count
  std::vector<std::int32_t> heal_count{0, 0, 0};
  QuietWindow a(QuietCounts::openings, 40, 4), b(QuietCounts::openings, 40, 4);
  std::int64_t fill_a = -1, fill_b = -1;
  for (std::int64_t s = 1; s <= 400; ++s) {
    std::vector<std::int32_t> brk, heal;
    if (s % 7 == 0) brk.push_back(static_cast<std::int32_t>(s % 2));
    if (s % 7 == 2 && s > 7) {
      heal.push_back(static_cast<std::int32_t>((s - 2) % 2));
      ++heal_count[heal[0]];
    }
    if (s % 11 == 0 && s < 200) brk.push_back(2);
    const bool counting = s % 5 != 0;
    if (s == 155) {  // restore mid-way, with undecided breaks
      REQUIRE(a.frontier() < s - 1);
      b.restore(a.state());
    }
    if (s >= 155 && fill_b < 0 && b.book(s, counting, brk, heal, heal_count)) fill_b = s;
    if (fill_a < 0 && a.book(s, counting, brk, heal, heal_count)) fill_a = s;
  }
  CHECK(fill_a > 200);
  CHECK(fill_a == fill_b);
  CHECK(a.quiet() == b.quiet());
}

TEST_CASE("Stop rule: a particle dropped on the wall stops one window after the Hertz contact",
          "[sim][stop]") {
  // t_c = 2.87 (m^2 / (R E*^2 v0))^(1/5) (Johnson 1985, as in the contact test); the window
  // counts from the first step off the wall, so the run ends W steps after the contact
  const double v0 = 10.0, quiet_time = 2e-6;
  double window_us[2] = {0, 0};
  int k = 0;
  for (const double dt : {1e-9, 2.5e-9}) {
    Scene sc = bounce_scene(dt, quiet_time);
    sc.impact.velocity = v0;
    Packing p;
    p.position = {{0, 0, 0}};
    p.radius = {kR};
    const RunResult r = run_impact(sc, p);
    REQUIRE(r.summary.stop_reason == StopReason::quiet);
    Engine probe(sc, place_on_wall(p));
    const double m = probe.state().mass[0], es = probe.contact_law().e_star_wall;
    const double tc = 2.87 * std::pow(m * m / (kR * es * es * v0), 0.2);
    REQUIRE(r.summary.time_step == dt);
    CHECK(r.summary.quiet_window_steps == std::llround(quiet_time / dt));
    // within 3 steps, plus the 2e-3 accuracy of the 2.87 prefactor (contact test)
    CHECK(std::abs(r.summary.simulated_time - (tc + quiet_time)) <= 3 * dt + 2e-3 * tc);
    CHECK(r.fragments.velocity[0][2] == Approx(v0).epsilon(1e-3));  // bounced off
    window_us[k++] = 1e6 * r.summary.quiet_window_time;
  }
  // the window in time does not shrink with dt (the old 1000 steps did: 1 us vs 2.5 us)
  CHECK(window_us[0] == Approx(2.0));
  CHECK(window_us[1] == Approx(2.0));
}

TEST_CASE("Stop rule: an unbreakable ball at 1 m/s stops one window after it leaves the wall",
          "[sim][stop]") {
  // the old rule stopped while the ball was still pressed on the wall
  Scene sc = bounce_scene(0.0, 1e-6);
  sc.integration.time_step.reset();
  sc.impact.velocity = 1.0;
  sc.integration.max_time = 4e-5;
  sc.output.time_series_interval = 1e-9;  // to find the end of the contact in the wall force
  const Packing p = test::lattice_ball(6 * 2.2e-4, 2.2e-4, 1.1e-4, 0.03, 4);
  const RunResult r = run_impact(sc, p);
  REQUIRE(r.summary.stop_reason == StopReason::quiet);
  REQUIRE(r.fragments.size() == 1);
  const TimeSeries& ts = r.series;
  std::size_t last = 0;  // the last sample with a wall force
  for (std::size_t k = 0; k < ts.size(); ++k)
    if (ts.wall_force[k] > 0.0) last = k;
  REQUIRE(last + 1 < ts.size());
  const double dt = r.summary.time_step, contact_end = ts.time[last];
  // sampled every step: the first step off the wall is the first that counts
  REQUIRE(ts.time[last + 1] - ts.time[last] == Approx(dt));
  CHECK(r.summary.simulated_time >= contact_end + r.summary.quiet_window_time - 1e-3 * dt);
  CHECK(r.summary.simulated_time <= contact_end + r.summary.quiet_window_time + 1e-3 * dt);
  CHECK(ts.wall_force.back() == 0.0);
  CHECK(r.fragments.velocity[0][2] > 0.5);  // moving away
}

TEST_CASE("Stop rule: a pair flickering broken/healed stops under openings and fragments only",
          "[sim][stop]") {
  // A bonded, slightly overlapping pair bounces off the wall. Every 300 steps the script spins
  // both particles about the wall normal, so the beam bends until it breaks (Theta_th = 1
  // degree) and, still pressed, heals at the next step (t_h = 0); then the script stops the
  // spin and the relative motion, ready for the next kick. Window 2 us (552 steps at 3.6 ns).
  std::int64_t window = 0;
  auto run = [&window](QuietCounts counts, std::int64_t* broken) {
    const Scene sc = pair_scene(counts, 2e-6);
    Engine e(sc, bonded_pair());
    drop(e);
    StopRule stop(e);
    window = stop.window().window();
    std::int64_t contact_end = -1;
    for (std::int64_t s = 1; s <= 20000; ++s) {
      ParticleState& st = e.mutable_state();
      if (s % 300 == 0) st.w[0] = st.w[1] = {0, 0, 1e6};
      const bool on_wall = e.touching_wall();
      e.step();  // (w, v changes need no refresh: the forces depend on positions only)
      if (on_wall && !e.touching_wall()) contact_end = s;
      if (!e.last_heals().empty()) {
        st.w[0] = st.w[1] = {0, 0, 0};
        st.v[0] = st.v[1] = 0.5 * (st.v[0] + st.v[1]);
      }
      *broken = e.broken();
      if (stop.after_step(e)) {
        CHECK(e.healed() == e.broken());
        return s - contact_end;
      }
    }
    CHECK(e.healed() == e.broken());  // every break healed at the next step
    return std::int64_t{-1};
  };
  std::int64_t broken = 0;
  // the window counts from the first step off the wall
  const std::int64_t after_contact = run(QuietCounts::openings, &broken);
  CHECK(after_contact == window - 1);
  CHECK(window > 300);  // longer than the script's flicker period
  CHECK(broken >= 1);
  CHECK(run(QuietCounts::breaks, &broken) == -1);
  CHECK(broken > 50);
  CHECK(run(QuietCounts::breaks_and_heals, &broken) == -1);
  CHECK(run(QuietCounts::fragments, &broken) == window - 1);  // the partition never changes
}

TEST_CASE("Stop rule: under fragments a split restarts the window once it lasted D steps",
          "[sim][stop]") {
  // A bonded pair bounces off the wall; 100 steps after the contact the script spins both
  // particles until the beam breaks (Theta_th = 1 degree), then pulls them apart so that it
  // never heals. Under openings the window restarts at the break; under fragments at the
  // first partition check at least D steps after it (within kMembershipRefreshSteps).
  struct Out {
    std::int64_t stop = -1, broke = -1, window = 0, persist = 0;
    double dt = 0;
  };
  auto run = [](QuietCounts counts) {
    Scene sc = pair_scene(counts, 1e-6);
    sc.integration.split_time = 0.5e-6;
    Engine e(sc, bonded_pair());
    drop(e);
    StopRule stop(e);
    Out o;
    o.window = stop.window().window();
    o.persist = split_persist_steps(sc, e.time_step());
    o.dt = e.time_step();
    std::int64_t contact_end = -1;
    for (std::int64_t s = 1; s <= 20000; ++s) {
      ParticleState& st = e.mutable_state();
      if (contact_end > 0 && s == contact_end + 100) st.w[0] = st.w[1] = {0, 0, 1e6};
      const bool on_wall = e.touching_wall();
      e.step();
      if (on_wall && !e.touching_wall()) contact_end = s;
      const bool broke = !e.last_breaks().empty();
      if (broke) o.broke = s;
      if (stop.after_step(e)) {
        o.stop = s;
        break;
      }
      if (broke) {  // apart by a tenth of a radius, moving apart, no spin
        st.x[1].x += 0.1 * kR;
        st.v[0].x -= 1.0, st.v[1].x += 1.0;
        st.w[0] = st.w[1] = {0, 0, 0};
        e.refresh();
      }
    }
    CHECK(e.broken() == 1);
    CHECK(e.healed() == 0);
    return o;
  };
  const Out op = run(QuietCounts::openings);
  REQUIRE(op.broke > 0);
  CHECK(op.stop == op.broke + op.window);
  const Out fr = run(QuietCounts::fragments);
  REQUIRE(fr.broke == op.broke);
  CHECK(fr.persist == static_cast<std::int64_t>(std::ceil(0.5e-6 / fr.dt * (1 - 1e-9))));
  CHECK(fr.persist > kMembershipRefreshSteps);
  CHECK(fr.stop >= fr.broke + fr.persist + fr.window);
  CHECK(fr.stop < fr.broke + fr.persist + kMembershipRefreshSteps + fr.window);
}

TEST_CASE("Stop rule: debris lying on the wall does not hold the run", "[sim][stop]") {
  // a ball bounces off; a lone particle far from it creeps onto the wall so slowly that it
  // stays in contact for much longer than the run (Hertz: t_c ~ v^(-1/5))
  Scene sc = bounce_scene(0.0, 1e-6);
  sc.integration.time_step.reset();
  sc.impact.velocity = 1.0;
  sc.integration.max_time = 1e-4;
  sc.output.final_state = true;
  Packing p = test::lattice_ball(6 * 2.2e-4, 2.2e-4, 1.1e-4, 0.03, 4);
  double bottom = 1e300;  // of the ball
  for (std::size_t i = 0; i < p.size(); ++i)
    bottom = std::min(bottom, p.position[i][2] - p.radius[i]);
  const std::size_t debris = p.size();
  p.position.push_back({3e-3, 0.0, bottom + 1.1e-4});  // just touching, like the ball
  p.radius.push_back(1.1e-4);
  Engine e(sc, place_on_wall(p));
  for (auto& v : e.mutable_state().v) v = {0, 0, -1.0};
  e.mutable_state().v[debris] = {0, 0, -1e-9};  // on the wall for ~100 us
  e.refresh();
  const RunResult r = run_engine(e);
  REQUIRE(r.summary.stop_reason == StopReason::quiet);
  REQUIRE(r.fragments.size() == 2);
  CHECK(r.summary.simulated_time < 0.5 * sc.integration.max_time);
  const FinalState& f = r.final_state;
  CHECK(f.z[debris] < f.radius[debris]);  // the debris still touches the wall at the end
  CHECK(r.series.wall_force.back() > 0.0);
  for (std::size_t i = 0; i < debris; ++i) CHECK(f.z[i] > f.radius[i]);  // the ball is off it
  CHECK(r.fragments.velocity[0][2] > 0.5);
}

TEST_CASE("Stop rule: a touching pair that was never bonded is no join under fragments",
          "[sim][stop]") {
  // any_touching_pair: the pair gets a candidate beam, broken, that never held it together
  Scene sc = pair_scene(QuietCounts::fragments, 1e-6);
  sc.healing.healing_time = 1.0;  // never heals here
  sc.healing.any_touching_pair = true;
  Packing p;
  p.position = {{0, 0, 10 * kR}, {2 * kR - 1e-3 * kR, 0, 10 * kR}};
  p.radius = {kR, kR};
  Engine e(sc, p);
  for (int s = 0; s < 5; ++s) e.step();
  REQUIRE(e.beams().size() == 1);
  CHECK(e.beams().intact[0] == 0);
  CHECK(e.beams().broken_step[0] == -1);
  FragmentPartition part;
  part.update(2, e.beams(), e.step_count(), split_persist_steps(sc, e.time_step()));
  CHECK(part.roots() == std::vector<std::int32_t>{0, 1});
}
