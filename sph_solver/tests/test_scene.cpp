// Scene validation: each kind of bad input is one clear error naming the key; overrides apply.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "sph/boundaries/geometry.hpp"
#include "sph/scene/scene.hpp"

using namespace sph;

namespace {

const char* kBase = R"(
[domain]
min = [-0.2, -0.2]
max = [2.2, 1.5]
[resolution]
dp = 0.05
[time]
end = 0.1
[[fluid]]
min = [0.0, 0.0]
max = [0.5, 1.0]
[[wall]]
shape = "tank"
min = [0.0, 0.0]
max = [2.0, 1.4]
)";

std::string error_of(const std::string& text, std::vector<std::string> overrides = {}) {
  try {
    parse_scene(text, "test.toml", overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

::testing::AssertionResult mentions(const std::string& msg, const std::string& what) {
  if (msg.find(what) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "message \"" << msg << "\" does not mention \"" << what << "\"";
}

}  // namespace

TEST(Scene, BaseSceneIsValidAndBuilds) {
  const Scene s = parse_scene(kBase, "test.toml");
  EXPECT_DOUBLE_EQ(s.dp, 0.05);
  EXPECT_NEAR(s.physics.h, 0.065, 1e-6);
  EXPECT_NEAR(s.physics.eos.c0, 20 * std::sqrt(9.81 * 1.0), 1e-3);
  const BuiltParticles b = build_particles(s);
  EXPECT_EQ(b.n_fluid, 10u * 20u);
  EXPECT_GT(b.n_boundary, 0u);
}

TEST(Scene, UnknownKeyIsNamedWithTheValidOnes) {
  const std::string m = error_of(std::string(kBase) + "[physics]\nkernal = \"quadratic\"\n");
  EXPECT_TRUE(mentions(m, "physics.kernal"));
  EXPECT_TRUE(mentions(m, "unknown key"));
  EXPECT_TRUE(mentions(m, "kernel"));
}

TEST(Scene, WrongTypeAndUnitsAreRejected) {
  EXPECT_TRUE(mentions(error_of(kBase, {"resolution.dp=\"0.05 m\""}), "resolution.dp"));
  EXPECT_TRUE(mentions(error_of(kBase, {"resolution.dp=\"0.05 m\""}), "without units"));
  EXPECT_TRUE(mentions(error_of(kBase, {"time.integrator=7"}), "time.integrator"));
  EXPECT_TRUE(mentions(error_of(kBase, {"physics.kernel=gaussian"}), "wendland_c2"));
}

TEST(Scene, ZeroOrNegativeSizesAreRejected) {
  EXPECT_TRUE(mentions(error_of(kBase, {"resolution.dp=0"}), "resolution.dp"));
  EXPECT_TRUE(mentions(error_of(kBase, {"resolution.dp=-0.01"}), "too small"));
  EXPECT_TRUE(mentions(error_of(kBase, {"time.end=0"}), "time.end"));
  EXPECT_TRUE(mentions(error_of(kBase, {"fluid=[{min=[0.0,0.0], max=[0.0,1.0]}]"}), "fluid[0].max"));
}

TEST(Scene, FluidOutsideTheDomainIsRejected) {
  EXPECT_TRUE(mentions(error_of(kBase, {"fluid=[{min=[0.0,0.0], max=[3.0,1.0]}]"}), "outside the domain"));
}

TEST(Scene, SoundSpeedBelowTenTimesTheFlowSpeedIsRejected) {
  const std::string m = error_of(kBase, {"physics.c0=20"});
  EXPECT_TRUE(mentions(m, "physics.c0"));
  EXPECT_TRUE(mentions(m, "10 x the expected flow speed"));
}

TEST(Scene, SelfIntersectingPolygonIsRejected) {
  const std::string m = error_of(kBase, {"fluid=[{polygon=[[0.0,0.0],[2.0,1.0],[2.0,0.0],[0.0,1.5]]}]"});
  EXPECT_TRUE(mentions(m, "cross"));
}

TEST(Scene, MissingRequiredValueIsNamed) {
  std::string text = kBase;
  text.replace(text.find("dp = 0.05"), 9, "h_factor = 1.3");
  EXPECT_TRUE(mentions(error_of(text), "resolution.dp"));
}

TEST(Scene, InvalidTomlReportsTheLine) {
  EXPECT_TRUE(mentions(error_of("[domain\nmin = 1"), "test.toml:1"));
}

TEST(Scene, OverridesChangeValues) {
  const Scene s = parse_scene(kBase, "test.toml", {"resolution.dp=0.025", "physics.kernel=wendland_c2", "time.end=0.3"});
  EXPECT_DOUBLE_EQ(s.dp, 0.025);
  EXPECT_EQ(s.physics.kernel, KernelKind::WendlandC2);
  EXPECT_DOUBLE_EQ(s.t_end, 0.3);
}

TEST(Scene, ShippedScenesAreValid) {
  for (const char* name : {"still_tank.toml", "dam_break.toml", "dam_break_dualsphysics.toml"}) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(load_scene(std::string(SPH_SCENES_DIR) + "/" + name));
  }
}

// A fluid region under a structure names its free surface: the initial pressure is hydrostatic from it,
// not from the region's own top (which would start the water under a chamber wall 5 m of head too low).
TEST(Scene, FluidSurfaceSetsTheHydrostaticStart) {
  const Scene column = parse_scene(kBase, "test.toml");
  const Scene roofed = parse_scene(kBase, "test.toml", {"fluid[0].surface=1.4"});
  const BuiltParticles a = build_particles(column), b = build_particles(roofed);
  const TaitEOS& eos = roofed.physics.eos;
  for (std::size_t i = 0; i < b.particles.size(); ++i) {
    if (b.particles.kind[i] != Kind::Fluid) continue;
    const double z = b.particles.z[i];
    EXPECT_NEAR(b.particles.rho[i], eos.density(static_cast<real>(eos.rho0 * 9.81 * (1.4 - z))), 1e-3);
    EXPECT_NEAR(a.particles.rho[i], eos.density(static_cast<real>(eos.rho0 * 9.81 * (1.0 - z))), 1e-3);
  }
  EXPECT_TRUE(mentions(error_of(kBase, {"fluid[0].surface=\"high\""}), "fluid[0].surface: expected a number"));
}

// A jittered start moves every lattice point by at most jitter * dp per axis, the same way on every call,
// and keeps the particle count; out-of-range jitter is refused.
TEST(Scene, JitterDisplacesTheLatticeReproducibly) {
  const Scene plain = parse_scene(kBase, "test.toml");
  const Scene shaken = parse_scene(kBase, "test.toml", {"fluid[0].jitter=0.1"});
  const BuiltParticles a = build_particles(plain), b = build_particles(shaken), c = build_particles(shaken);
  ASSERT_EQ(a.n_fluid, b.n_fluid);
  double largest = 0, moved = 0;
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    if (a.particles.kind[i] != Kind::Fluid) continue;
    const double dx = std::abs(b.particles.x[i] - a.particles.x[i]), dz = std::abs(b.particles.z[i] - a.particles.z[i]);
    largest = std::max({largest, dx, dz});
    moved += dx > 1e-9 || dz > 1e-9;
    EXPECT_EQ(b.particles.x[i], c.particles.x[i]);
    EXPECT_EQ(b.particles.z[i], c.particles.z[i]);
  }
  EXPECT_LE(largest, 0.1 * 0.05 + 1e-9);
  EXPECT_GT(largest, 0.08 * 0.05);  // the range is used, not a token shift
  EXPECT_EQ(moved, static_cast<double>(a.n_fluid));
  EXPECT_TRUE(mentions(error_of(kBase, {"fluid[0].jitter=0.8"}), "fluid[0].jitter"));
}

// ---- found by tests/test_scene_fuzz.py --------------------------------------------------------------

// An outline of 10^5 vertices (a digitised coastline) was checked for self-crossing pair by pair (10^10
// tests) and filled point by point against every edge: minutes. Both are now near-linear, and the fill
// is the even-odd rule of Region::contains, point for point.
TEST(SceneFuzz, LargePolygonIsCheckedAndFilledQuicklyAndExactly) {
  const int n = 100000;
  std::string poly = "fluid=[{polygon=[";
  for (int i = 0; i < n; ++i) {
    const double a = 2 * 3.141592653589793 * i / n;
    poly += "[" + std::to_string(1.0 + 0.45 * std::cos(a)) + "," + std::to_string(0.5 + 0.45 * std::sin(a)) + "],";
  }
  poly.back() = ']';
  poly += "}]";
  const auto t0 = std::chrono::steady_clock::now();
  const Scene s = parse_scene(kBase, "test.toml", {poly});
  const BuiltParticles b = build_particles(s);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  std::size_t inside = 0;  // the same lattice filled by the plain even-odd test
  const Region& r = s.fluid[0];
  for (long i = 0; i < 18; ++i)
    for (long k = 0; k < 18; ++k) inside += r.contains(0.55 + (i + 0.5) * 0.05, 0.05 + (k + 0.5) * 0.05);
  EXPECT_EQ(b.n_fluid, inside);
  EXPECT_GT(inside, 200u);
}

TEST(SceneFuzz, PolygonWithBoxCornersOrBoxWithPolygonIsRejected) {
  // the corners used to be read and silently ignored beside a polygon (and a polygon beside shape = "box")
  EXPECT_TRUE(mentions(error_of(kBase, {"fluid=[{polygon=[[0.0,0.0],[0.5,0.0],[0.5,1.0]], max=[9.0,9.0]}]"}),
                       "fluid[0].max: not used by a polygon region"));
  EXPECT_TRUE(mentions(error_of(kBase, {"fluid=[{shape=\"box\", min=[0.0,0.0], max=[0.5,1.0], polygon=[[0.0,0.0],[0.5,0.0],[0.5,1.0]]}]"}),
                       "fluid[0].polygon: not used by a box region"));
}

// Valid-looking scenes that would allocate without end: refused before any particle is made.
TEST(SceneFuzz, AbsurdSizesAreRefusedBeforeTheWork) {
  // a tank wall 10^9 m long (walls may lie outside the domain, so no domain check caught it)
  const std::string wall = error_of(kBase, {"wall[0].max=[1e9, 1.4]"});
  EXPECT_TRUE(mentions(wall, "resolution.dp: 0.05 m makes up to"));
  EXPECT_TRUE(mentions(wall, "most of them in wall[0] (wall[0].min = [0, 0], wall[0].max = [1000000000, 1.4])"));
  EXPECT_TRUE(mentions(wall, "the limit is 100000000 (resolution.max_particles)"));
  // a dp a thousand times too small over the 1 m x 0.5 m column: 5e8 particles
  EXPECT_TRUE(mentions(error_of(kBase, {"resolution.dp=0.00005"}), "(resolution.max_particles)"));
  // raising the guard is possible, up to what the ids hold
  EXPECT_TRUE(mentions(error_of(kBase, {"resolution.max_particles=1e10"}), "is too large; valid: <= 4000000000 particles"));
  // a domain of 10^300 m: the neighbour grid, not the particles
  EXPECT_TRUE(mentions(error_of(kBase, {"domain.max=[1e300, 1.5]"}), "domain: the neighbour grid over the domain (domain.min = [-0.2, -0.2], domain.max = [1e+300, 1.5])"));
  // a wall shaking 10^12 m far
  EXPECT_TRUE(mentions(error_of(kBase, {"wall[0].motion={type=\"sinusoidal\", amplitude=1e12, period=1.0}"}),
                       "the reach of wall[0] (wall[0].min = [0, 0], wall[0].max = [2, 1.4]) with its motion"));
  // 10^300 s of simulated time
  EXPECT_TRUE(mentions(error_of(kBase, {"time.end=1e300"}), "steps; the limit is 1e12"));
  // a gauge sample every 10^-300 s (the scheduler looped forever on such an interval)
  EXPECT_TRUE(mentions(error_of(kBase, {"output.gauge_interval=1e-300"}),
                       "output.gauge_interval: 1e-300 s makes 1e+299 gauge samples over time.end = 0.1 s; valid: 0 (every step)"));
  // a piston wave shorter than a few particles
  EXPECT_TRUE(mentions(error_of(kBase, {"wall[0].motion={type=\"piston\", height=0.1, period=1e-9, depth=1.0}",
                                        "wall[0].shape=\"box\""}),
                       "wall[0].motion.period: 1e-09 s gives a wavelength of"));
}

// A key misspelt in a table whose default then changes the meaning of the rest was reported through the
// rest: a gauge with `knd = "elevation"` was said to need a position.
TEST(SceneFuzz, MisspeltKeyIsReportedBeforeWhatItsDefaultImplies) {
  const std::string m = error_of(std::string(kBase) + "[[gauge]]\nname = \"eta\"\nknd = \"elevation\"\nx = 1.0\n");
  EXPECT_TRUE(mentions(m, "gauge[0].knd: unknown key; did you mean kind?"));
  const std::string k = error_of(std::string(kBase) + "[[gauge]]\nname = \"eta\"\nx = 1.0\n");
  EXPECT_TRUE(mentions(k, "gauge[0].position: missing; a gauge without kind is a pressure gauge"));
  EXPECT_TRUE(mentions(k, "its key x is an elevation gauge's: set kind = \"elevation\""));
  const std::string t = error_of(std::string(kBase) + "[wall.motion]\ntheory = \"biesel\"\nheight = 0.1\n");
  EXPECT_TRUE(mentions(t, "wall[0].motion.type: missing; the motion table sets height, theory but no type"));
}

TEST(SceneFuzz, PositionsOutsideTheDomainNameTheirKey) {
  const std::string g = std::string(kBase) + "[[gauge]]\nname = \"p\"\nposition = [1.0, 0.5]\n";
  EXPECT_TRUE(mentions(error_of(g, {"gauge[0].position=[2.2000001, 0.5]"}),
                       "gauge[0].position: [2.2000001, 0.5] (gauge \"p\") is outside the domain, domain.min = [-0.2, -0.2] to domain.max = [2.2, 1.5]"));
  EXPECT_TRUE(mentions(error_of(kBase, {"domain.max=[0.3, 1.5]"}), "fluid[0].max: [0.5, 1] is outside the domain"));
  const std::string s = std::string(kBase) + "[[gauge]]\nname = \"front\"\nkind = \"surge_front\"\norigin = 9.0\n";
  EXPECT_TRUE(mentions(error_of(s), "gauge[0].origin: 9 m (gauge \"front\") is outside the domain in x"));
  const std::string f = std::string(kBase) + "[[gauge]]\nname = \"F\"\nkind = \"force\"\nwall = \"wall0\"\nmin = [5.0, 0.0]\nmax = [6.0, 1.0]\n";
  EXPECT_TRUE(mentions(error_of(f), "gauge[0].min: the segment from gauge[0].min = [5, 0] to gauge[0].max = [6, 1] (gauge \"F\") misses wall \"wall0\""));
}

TEST(SceneFuzz, EmptyArraysAndNonTablesInArrays) {
  EXPECT_TRUE(mentions(error_of(kBase, {"fluid=[]"}), "fluid: no [[fluid]] region"));
  EXPECT_NO_THROW(parse_scene(kBase, "test.toml", {"gauge=[]", "damping=[]"}));
  EXPECT_TRUE(mentions(error_of(kBase, {"wall=[{shape=\"tank\", min=[0.0,0.0], max=[2.0,1.4]}, 1.0]"}),
                       "wall[1]: expected a table (a [[wall]] section or { ... }), got a number (1.0)"));
}

TEST(SceneFuzz, BadOverridePathsAreNamed) {
  EXPECT_TRUE(mentions(error_of(kBase, {"wall[-1].layers=2"}), "'wall' has no entry [-1]; valid: wall[0] to wall[0]"));
  EXPECT_TRUE(mentions(error_of(kBase, {"wall[1x].layers=2"}), "the index must be a whole number"));
  EXPECT_TRUE(mentions(error_of(kBase, {"resolution..dp=1"}), "empty key in 'resolution..dp'"));
  EXPECT_TRUE(mentions(error_of(kBase, {"domain.min.x=1"}), "'domain.min' is a value, not a section"));
}
