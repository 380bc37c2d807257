// Checkpoint and restart: a run stopped and restarted matches the uninterrupted run bit for bit
// (same binary; the per-particle sums do not depend on the thread count).
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <thread>

#include "sph/scene/scene.hpp"
#include "sph/sim/simulation.hpp"

using namespace sph;
namespace fs = std::filesystem;

namespace {

Scene tiny_dam_break(const std::string& integrator) {
  return load_scene(std::string(SPH_SCENES_DIR) + "/dam_break.toml",
                    {"resolution.dp=0.04", "time.end=0.05", "time.integrator=" + integrator,
                     "output.snapshot_interval=0", "output.final_snapshot=false"});
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sph_restart_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

}  // namespace

class Restart : public ::testing::TestWithParam<std::string> {};

TEST_P(Restart, MatchesUninterruptedRunBitForBit) {
  const std::string integ = GetParam();
  const fs::path a = scratch("straight_" + integ), b = scratch("split_" + integ);

  Simulation straight(tiny_dam_break(integ), RunOptions{a, 2});
  ASSERT_EQ(straight.run(), 0);

  RunOptions first{b, 1};
  first.max_steps = 37;  // an odd count, so a Verlet restart lands between its Euler steps
  Simulation part1(tiny_dam_break(integ), first);
  ASSERT_EQ(part1.run(), 4);
  RunOptions second{b, 2};
  second.restart = true;
  Simulation part2(tiny_dam_break(integ), second);
  ASSERT_EQ(part2.run(), 0);

  const ParticleStore& p = straight.state().p;
  const ParticleStore& q = part2.state().p;
  ASSERT_EQ(straight.state().step, part2.state().step);
  ASSERT_EQ(p.size(), q.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p.id[i], q.id[i]);
    ASSERT_EQ(p.x[i], q.x[i]) << "particle " << i;
    ASSERT_EQ(p.z[i], q.z[i]);
    ASSERT_EQ(p.vx[i], q.vx[i]);
    ASSERT_EQ(p.rho[i], q.rho[i]);
  }
  const auto& g1 = straight.gauges().series().front();
  const auto& g2 = part2.gauges().series().front();
  EXPECT_EQ(g1.t, g2.t);
  EXPECT_EQ(g1.value, g2.value);
  fs::remove_all(a);
  fs::remove_all(b);
}

// A piston scene restarts (its checkpoint once failed its own gauge-count check: the paddle's log is a series
// the scene does not list) and continues the same run, though not yet bit for bit: from the first force
// evaluation after the restart its derivatives differ in the last bits (eta 3e-7 m apart after 0.4 s, dp = 0.5 m),
// with DBC walls and no absorption too, while the same scene with a sinusoidal paddle matches bit for bit.
TEST(Restart, PistonSceneContinuesTheRun) {
  const auto piston_scene = [] {
    return load_scene(std::string(SPH_SCENES_DIR) + "/wave_reflection.toml",
                      {"resolution.dp=0.5", "time.end=0.4", "output.gauge_interval=0.02", "output.snapshot_interval=0",
                       "output.final_snapshot=false"});
  };
  const fs::path a = scratch("piston_straight"), b = scratch("piston_split");
  Simulation straight(piston_scene(), RunOptions{a, 2});
  ASSERT_EQ(straight.run(), 0);
  RunOptions first{b, 2};
  first.max_steps = 101;
  Simulation part1(piston_scene(), first);
  ASSERT_EQ(part1.run(), 4);
  RunOptions second{b, 2};
  second.restart = true;
  Simulation part2(piston_scene(), second);
  ASSERT_EQ(part2.run(), 0);

  const auto& s1 = straight.gauges().series();
  const auto& s2 = part2.gauges().series();
  ASSERT_EQ(s1.size(), s2.size());
  ASSERT_EQ(s1.back().spec.kind, GaugeSpec::Kind::Paddle);
  for (std::size_t k = 0; k < s1.size(); ++k) {
    ASSERT_EQ(s1[k].t.size(), s2[k].t.size()) << s1[k].spec.name;
    for (std::size_t i = 0; i < s1[k].t.size(); ++i) {
      EXPECT_NEAR(s1[k].t[i], s2[k].t[i], 1e-6) << s1[k].spec.name;
      EXPECT_NEAR(s1[k].value[i], s2[k].value[i], 1e-5) << s1[k].spec.name << " at " << s1[k].t[i];
    }
    if (s1[k].spec.kind != GaugeSpec::Kind::Paddle) continue;
    for (std::size_t i = 0; i < s1[k].t.size(); ++i) {
      EXPECT_NEAR(s1[k].velocity[i], s2[k].velocity[i], 1e-6);
      EXPECT_NEAR(s1[k].correction[i], s2[k].correction[i], 1e-6);
      EXPECT_NEAR(s1[k].drift[i], s2[k].drift[i], 1e-6);
    }
  }
  EXPECT_NEAR(straight.state().bodies.back().disp, part2.state().bodies.back().disp, 1e-7);
  EXPECT_EQ(straight.state().t, part2.state().t);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Restart, RefusesAChangedScene) {
  const fs::path d = scratch("changed");
  RunOptions o{d, 1};
  o.max_steps = 5;
  Simulation s1(tiny_dam_break("verlet"), o);
  ASSERT_EQ(s1.run(), 4);
  Scene changed = load_scene(std::string(SPH_SCENES_DIR) + "/dam_break.toml",
                             {"resolution.dp=0.04", "time.end=0.05", "time.integrator=verlet", "physics.alpha=0.2",
                              "output.snapshot_interval=0", "output.final_snapshot=false"});
  RunOptions r{d, 1};
  r.restart = true;
  Simulation s2(std::move(changed), r);
  EXPECT_THROW(s2.run(), SceneError);
  fs::remove_all(d);
}

namespace {
volatile std::sig_atomic_t g_outer_handler_calls = 0;
void outer_handler(int) { g_outer_handler_calls = g_outer_handler_calls + 1; }
}  // namespace

// Ctrl-C ends the run at the end of a step with a checkpoint that restarts, and gives the signal back to the
// handler the program had before.
TEST(Restart, SigintStopsWithACheckpoint) {
  const fs::path d = scratch("sigint");
  const auto previous = std::signal(SIGINT, outer_handler);
  const auto long_dam_break = [] {
    return load_scene(std::string(SPH_SCENES_DIR) + "/dam_break.toml",
                      {"resolution.dp=0.04", "time.end=20", "output.snapshot_interval=0", "output.final_snapshot=false"});
  };
  Simulation s(long_dam_break(), RunOptions{d, 1});
  std::thread user([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::raise(SIGINT);
  });
  const int code = s.run();
  user.join();
  EXPECT_EQ(code, 4);
  EXPECT_EQ(s.stats().status.rfind("interrupted: SIGINT at t = ", 0), 0u) << s.stats().status;
  const double t_stop = s.state().t;
  EXPECT_GT(t_stop, 0.0);
  EXPECT_LT(t_stop, 20.0);
  ASSERT_TRUE(fs::exists(d / "checkpoint.h5"));
  EXPECT_EQ(g_outer_handler_calls, 0);
  std::raise(SIGINT);  // the program's own handler again
  EXPECT_EQ(g_outer_handler_calls, 1);

  RunOptions more{d, 1};
  more.restart = true;
  more.max_steps = 3;
  Simulation resumed(long_dam_break(), more);
  ASSERT_EQ(resumed.run(), 4);
  EXPECT_EQ(resumed.state().step, s.state().step + 3);
  EXPECT_GT(resumed.state().t, t_stop);
  std::signal(SIGINT, previous);
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Integrators, Restart, ::testing::Values("verlet", "symplectic", "predictor_corrector"));
