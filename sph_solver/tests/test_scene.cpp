// Scene validation: each kind of bad input is one clear error naming the key; overrides apply.
#include <gtest/gtest.h>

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
