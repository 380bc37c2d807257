// Wall pressure of Adami et al. (2012): exact on the hydrostatic field at every depth (clamped at zero above
// the surface), an accelerating wall equivalent to gravity reversed, and the pair pass leaving the walls'
// density alone.
#include <gtest/gtest.h>

#include <cmath>

#include "sph/boundaries/geometry.hpp"
#include "sph/boundaries/wall_pressure_adami2012.hpp"
#include "sph/physics/interaction.hpp"
#include "sph/scene/scene.hpp"

using namespace sph;

namespace {

const char* kTank = R"(
[domain]
min = [-0.3, -0.3]
max = [1.3, 1.0]
[resolution]
dp = 0.02
h_factor = 1.7
[physics]
kernel = "wendland_c2"
boundary = "adami2012"
[time]
end = 0.1
[[fluid]]
min = [0.0, 0.0]
max = [1.0, 0.5]
[[wall]]
name = "tank"
shape = "tank"
min = [0.0, 0.0]
max = [1.0, 0.8]
)";

struct Tank {
  Scene scene;
  ParticleStore p;
  CellGrid grid;
};

Tank tank(const std::vector<std::string>& overrides = {}) {
  Tank t{parse_scene(kTank, "tank.toml", overrides), {}, {}};
  t.p = build_particles(t.scene).particles;
  t.grid = CellGrid(-0.3, -0.3, 1.3, 1.0, 2 * t.scene.physics.h);
  std::vector<LostParticle> lost;
  t.grid.sort(t.p, lost);
  return t;
}

}  // namespace

TEST(WallPressureAdami2012, HydrostaticAtEveryDepth) {
  Tank t = tank();
  for (std::size_t i = 0; i < t.p.size(); ++i)
    if (t.p.kind[i] != Kind::Fluid) t.p.rho[i] = 1100;  // a drifted wall: the pass must not read it
  PairScratch s;
  wall_pressure_adami2012(t.scene.physics, t.grid, t.p, {Vec2{}}, s);
  const TaitEOS& eos = t.scene.physics.eos;
  const double rho_g_depth = 1000 * 9.81 * 0.5;
  int checked = 0, above = 0;
  const double reach2 = 4.0 * t.scene.physics.h * t.scene.physics.h;
  const auto out_of_reach = [&](std::size_t w) {
    for (std::size_t f = 0; f < t.p.size(); ++f)
      if (t.p.kind[f] == Kind::Fluid && std::pow(t.p.x[f] - t.p.x[w], 2) + std::pow(t.p.z[f] - t.p.z[w], 2) < reach2)
        return false;
    return true;
  };
  for (std::size_t i = 0; i < t.p.size(); ++i) {
    if (t.p.kind[i] == Kind::Fluid) continue;
    EXPECT_EQ(s.wall_rho_other[i], t.p.rho[i]);  // a one-sided wall: the other side is its own
    if (out_of_reach(i)) {
      EXPECT_EQ(t.p.rho[i], eos.rho0);
      continue;
    }
    const double expected = std::max(0.0, 1000 * 9.81 * (0.5 - t.p.z[i]));
    EXPECT_NEAR(eos.pressure(t.p.rho[i]), expected, 0.005 * rho_g_depth) << "at (" << t.p.x[i] << ", " << t.p.z[i] << ")";
    ++checked;
    above += t.p.z[i] > 0.5;
  }
  EXPECT_GT(checked, 200);
  EXPECT_GT(above, 0);  // the side walls' particles just above the surface: clamped at zero
}

TEST(WallPressureAdami2012, AnAcceleratingWallIsGravityReversed) {
  // No gravity, the tank's particles one body accelerating at a: the wall pressure is that of a fixed tank
  // under gravity -a.
  const Vec2 a{3.0f, 5.0f};
  Tank moving = tank({"physics.gravity=[0.0, 0.0]", "physics.c0=30.0"});
  for (std::size_t i = 0; i < moving.p.size(); ++i)
    if (moving.p.kind[i] != Kind::Fluid) { moving.p.kind[i] = Kind::Moving; moving.p.body[i] = 1; }
  Tank fixed = tank({"physics.gravity=[-3.0, -5.0]", "physics.c0=30.0"});
  for (Tank* t : {&moving, &fixed})  // the same fluid field in both
    for (std::size_t i = 0; i < t->p.size(); ++i) t->p.rho[i] = t->p.kind[i] == Kind::Fluid ? 1000 + 0.1f * (i % 7) : 1000;
  PairScratch s1, s2;
  wall_pressure_adami2012(moving.scene.physics, moving.grid, moving.p, {Vec2{}, a}, s1);
  wall_pressure_adami2012(fixed.scene.physics, fixed.grid, fixed.p, {Vec2{}}, s2);
  int positive = 0;
  for (std::size_t i = 0; i < moving.p.size(); ++i) {
    if (moving.p.kind[i] == Kind::Fluid) continue;
    EXPECT_FLOAT_EQ(moving.p.rho[i], fixed.p.rho[i]);
    positive += moving.p.rho[i] > 1000.5f;
  }
  EXPECT_GT(positive, 100);  // the bed and the left wall, pushed into the fluid
}

TEST(WallPressureAdami2012, PairPassLeavesTheWallsDensity) {
  Tank t = tank();
  for (std::size_t i = 0; i < t.p.size(); ++i)
    if (t.p.kind[i] == Kind::Fluid) t.p.vx[i] = 0.5f * std::sin(7.0f * static_cast<float>(t.p.z[i]));
  PairScratch s;
  Derivatives d;
  d.resize(t.p.size(), false, false);
  for (BoundaryKind kind : {BoundaryKind::Dbc, BoundaryKind::Adami2012}) {
    t.scene.physics.boundary = kind;
    select_force_function(t.scene.physics)(t.scene.physics, t.grid, t.p, s, d);
    double wall_rate = 0;
    for (std::size_t i = 0; i < t.p.size(); ++i)
      if (t.p.kind[i] != Kind::Fluid) wall_rate = std::max(wall_rate, double(std::abs(d.drho[i])));
    if (kind == BoundaryKind::Dbc) EXPECT_GT(wall_rate, 1.0);  // continuity on the walls (kg/m^3/s)
    else EXPECT_EQ(wall_rate, 0.0);
  }
}

TEST(WallPressureAdami2012, SceneKeyIsChecked) {
  EXPECT_EQ(tank().scene.physics.boundary, BoundaryKind::Adami2012);
  EXPECT_EQ(tank({"physics.boundary=\"dbc\""}).scene.physics.boundary, BoundaryKind::Dbc);
  try {
    tank({"physics.boundary=\"mdbc\""});
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("physics.boundary"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("adami2012"), std::string::npos) << e.what();
  }
}
