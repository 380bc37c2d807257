// Pair terms: momentum conservation (antisymmetric pair forces) for every physics combination,
// volume-weighted conservation of the delta-SPH terms, the hydrostatic neutrality of Fourtakas et al. and
// the neutrality of Antuono et al.'s term on any linear density field, with the kernel cut or not; a
// two-sided wall's halves acting only on their own side's fluid (dbc), and its particles acting on each side
// with that side's pressure (adami2012).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <random>

#include "sph/boundaries/geometry.hpp"
#include "sph/boundaries/wall_pressure_adami2012.hpp"
#include "sph/physics/interaction.hpp"
#include "sph/physics/kernel_gradient_correction_bonet_lok1999.hpp"
#include "sph/scene/scene.hpp"

using namespace sph;

namespace {

struct Cloud {
  ParticleStore p;
  CellGrid grid;
  PhysicsOptions opt;
};

Cloud random_cloud(KernelKind k, ViscosityKind v, DiffusionKind d, real xsph, unsigned seed) {
  Cloud c;
  c.opt.kernel = k; c.opt.viscosity = v; c.opt.diffusion = d; c.opt.xsph_eps = xsph;
  c.opt.dp = 0.02f; c.opt.h = 1.3f * c.opt.dp;
  c.opt.eos = TaitEOS(1000, 30, 7);
  c.opt.gx = 0; c.opt.gz = 0;  // momentum is conserved only without the external force
  c.opt.nu = 1e-3f;            // large, so the viscous terms matter in the balance
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::normal_distribution<double> vel(0, 0.5), rho(1000, 5);
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 20; ++j)
      c.p.push((i + 0.5 + jitter(rng)) * c.opt.dp, (j + 0.5 + jitter(rng)) * c.opt.dp, 0.4f, static_cast<real>(rho(rng)), Kind::Fluid);
  for (std::size_t i = 0; i < c.p.size(); ++i) {
    c.p.vx[i] = static_cast<real>(vel(rng));
    c.p.vz[i] = static_cast<real>(vel(rng));
    c.p.tau_xx[i] = static_cast<real>(vel(rng));
    c.p.tau_xz[i] = static_cast<real>(vel(rng));
    c.p.tau_zz[i] = static_cast<real>(vel(rng));
  }
  c.grid = CellGrid(-0.05, -0.05, 0.65, 0.45, 2 * c.opt.h);
  std::vector<LostParticle> lost;
  c.grid.sort(c.p, lost);
  return c;
}

Derivatives evaluate(Cloud& c) {
  Derivatives d;
  PairScratch s;
  d.resize(c.p.size(), c.opt.advects(), c.opt.viscosity == ViscosityKind::LaminarSps);
  select_force_function(c.opt)(c.opt, c.grid, c.p, s, d);
  return d;
}

// Sum of m a over the cloud (no external force): zero to round-off when every pair force is antisymmetric.
void expect_momentum_conserved(const Cloud& c, const Derivatives& der) {
  double px = 0, pz = 0, scale = 0;
  for (std::size_t i = 0; i < c.p.size(); ++i) {
    px += c.p.mass[i] * der.ax[i];
    pz += c.p.mass[i] * der.az[i];
    scale += c.p.mass[i] * std::hypot(der.ax[i], der.az[i]);
  }
  ASSERT_GT(scale, 0);
  EXPECT_LT(std::abs(px) / scale, 2e-5);
  EXPECT_LT(std::abs(pz) / scale, 2e-5);
}

}  // namespace

class PairForces : public ::testing::TestWithParam<std::tuple<KernelKind, ViscosityKind, DiffusionKind>> {};

TEST_P(PairForces, ConserveLinearMomentum) {
  const auto [k, v, d] = GetParam();
  Cloud c = random_cloud(k, v, d, 0.5f, 7);
  const Derivatives der = evaluate(c);
  expect_momentum_conserved(c, der);
}

INSTANTIATE_TEST_SUITE_P(
    AllPhysics, PairForces,
    ::testing::Combine(::testing::Values(KernelKind::Quadratic, KernelKind::WendlandC2, KernelKind::CubicSpline),
                       ::testing::Values(ViscosityKind::Artificial, ViscosityKind::Laminar, ViscosityKind::LaminarSps),
                       ::testing::Values(DiffusionKind::None, DiffusionKind::Molteni2009, DiffusionKind::Fourtakas2019,
                                         DiffusionKind::Antuono2010)));

class DeltaTerms : public ::testing::TestWithParam<DiffusionKind> {};

TEST_P(DeltaTerms, ConserveVolumeWeightedDensityAndSmoothNoise) {
  Cloud c = random_cloud(KernelKind::Quadratic, ViscosityKind::Artificial, GetParam(), 0, 3);
  for (std::size_t i = 0; i < c.p.size(); ++i) c.p.vx[i] = c.p.vz[i] = 0;  // leaves only the diffusion term
  const Derivatives d = evaluate(c);
  double sum = 0, scale = 0, variance_rate = 0;
  for (std::size_t i = 0; i < c.p.size(); ++i) {
    const double v = c.p.mass[i] / c.p.rho[i];
    sum += v * d.drho[i];
    scale += v * std::abs(d.drho[i]);
    variance_rate += v * (c.p.rho[i] - 1000) * d.drho[i];
  }
  ASSERT_GT(scale, 0);
  EXPECT_LT(std::abs(sum) / scale, 1e-5);
  EXPECT_LT(variance_rate, 0);  // a random density field is diffused: its spread shrinks
}

INSTANTIATE_TEST_SUITE_P(Diffusion, DeltaTerms, ::testing::Values(DiffusionKind::Molteni2009, DiffusionKind::Antuono2010));

TEST(DensityDiffusion, AntuonoIsNeutralOnLinearDensityFields) {
  // A jittered block with a density linear in x and z: every particle near the block's edges has a cut
  // kernel. The renormalised gradient is exact there, so Antuono's term vanishes to round-off everywhere;
  // Molteni's diffuses the gradient at the edges.
  auto worst_rate = [](DiffusionKind kind) {
    Cloud c = random_cloud(KernelKind::Quadratic, ViscosityKind::Artificial, kind, 0, 11);
    for (std::size_t i = 0; i < c.p.size(); ++i) {
      c.p.vx[i] = c.p.vz[i] = 0;
      c.p.rho[i] = static_cast<real>(1000 + 40 * c.p.x[i] - 60 * c.p.z[i]);  // kg/m^3, x and z in m
    }
    const Derivatives d = evaluate(c);
    double worst = 0;
    for (std::size_t i = 0; i < c.p.size(); ++i) worst = std::max(worst, double(std::abs(d.drho[i])));
    return worst;
  };
  const double molteni = worst_rate(DiffusionKind::Molteni2009), antuono = worst_rate(DiffusionKind::Antuono2010);
  EXPECT_GT(molteni, 1.0);  // kg/m^3/s
  EXPECT_LT(antuono, 1e-3 * molteni);
}

TEST(DensityDiffusion, FourtakasIsNeutralInHydrostaticWater) {
  // A lattice with hydrostatic density: where the kernel is truncated (the bottom and free surface of
  // the block) the Molteni term diffuses the vertical density gradient; the Fourtakas term must not.
  auto interior_rate = [](DiffusionKind kind) {
    Cloud c;
    c.opt.kernel = KernelKind::Quadratic; c.opt.diffusion = kind;
    c.opt.dp = 0.02f; c.opt.h = 1.3f * c.opt.dp;
    const double depth = 0.6;
    c.opt.eos = TaitEOS(1000, static_cast<real>(20 * std::sqrt(9.81 * depth)), 7);
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 30; ++j) {
        const double z = (j + 0.5) * c.opt.dp;
        const real rho = c.opt.eos.density(static_cast<real>(1000 * 9.81 * (depth - z)));
        c.p.push((i + 0.5) * c.opt.dp, z, static_cast<real>(rho * c.opt.dp * c.opt.dp), rho, Kind::Fluid);
      }
    c.grid = CellGrid(-0.05, -0.05, 0.45, 0.65, 2 * c.opt.h);
    std::vector<LostParticle> lost;
    c.grid.sort(c.p, lost);
    const Derivatives d = evaluate(c);
    double worst = 0;
    for (std::size_t i = 0; i < c.p.size(); ++i)
      worst = std::max(worst, double(std::abs(d.drho[i])));
    return worst;
  };
  const double molteni = interior_rate(DiffusionKind::Molteni2009);
  const double fourtakas = interior_rate(DiffusionKind::Fourtakas2019);
  EXPECT_GT(molteni, 1.0);  // kg/m^3/s: the hydrostatic gradient is diffused at the block's edges
  // What remains is the method's own linearisation about rho0, of order gamma g depth / c0^2 (1.75 % here).
  EXPECT_LT(fourtakas, 0.03 * molteni);
}

TEST(Viscosity, ArtificialOnlyActsOnApproachingPairs) {
  Cloud c = random_cloud(KernelKind::WendlandC2, ViscosityKind::Artificial, DiffusionKind::None, 0, 5);
  c.opt.alpha = 0;
  const Derivatives inviscid = evaluate(c);
  c.opt.alpha = 0.1f;
  const Derivatives viscous = evaluate(c);
  // Viscosity removes kinetic energy: sum m v.a is lower with it.
  double p0 = 0, p1 = 0;
  for (std::size_t i = 0; i < c.p.size(); ++i) {
    p0 += c.p.mass[i] * (c.p.vx[i] * inviscid.ax[i] + c.p.vz[i] * inviscid.az[i]);
    p1 += c.p.mass[i] * (c.p.vx[i] * viscous.ax[i] + c.p.vz[i] * viscous.az[i]);
  }
  EXPECT_LT(p1, p0);
}

// A wall three particles thick with water on both sides, at h = 1.7 dp (the kernel reaches 3.4 dp, past the
// wall's far face): the water on the right runs at the wall. Without two_sided the left half of the wall feels
// it (its density changes), and would push it on to the water on the left; with two_sided it does not.
namespace {

const char* kThinWall = R"(
[domain]
min = [-0.3, -0.3]
max = [1.5, 1.5]
[resolution]
dp = 0.05
h_factor = 1.7
[physics]
kernel = "wendland_c2"
[time]
end = 0.1
[[fluid]]
min = [0.0, 0.0]
max = [0.5, 1.0]
[[fluid]]
min = [0.65, 0.0]
max = [1.15, 1.0]
[[wall]]
name = "thin"
min = [0.5, -0.15]
max = [0.65, 1.2]
)";

struct WallEvaluation {
  ParticleStore p;
  Derivatives d;
};

// The pair pass (after adami2012's wall pressure) on the thin-wall scene; fluid_density, if given, sets each
// fluid particle's density from its position in place of the scene's hydrostatic start.
WallEvaluation evaluate_thin_wall(const std::vector<std::string>& overrides,
                                  const std::function<real(double x, double z)>& fluid_density = {}) {
  const Scene s = parse_scene(kThinWall, "thin.toml", overrides);
  WallEvaluation e{build_particles(s).particles, {}};
  for (std::size_t i = 0; i < e.p.size(); ++i) {
    if (e.p.kind[i] != Kind::Fluid) continue;
    if (e.p.x[i] > 0.6) e.p.vx[i] = -1;  // the right water runs at the wall
    if (fluid_density) e.p.rho[i] = fluid_density(e.p.x[i], e.p.z[i]);
  }
  CellGrid grid(-0.3, -0.3, 1.5, 1.5, 2 * s.physics.h);
  std::vector<LostParticle> lost;
  grid.sort(e.p, lost);
  PairScratch scratch;
  if (s.physics.boundary == BoundaryKind::Adami2012) wall_pressure_adami2012(s.physics, grid, e.p, {Vec2{}}, scratch);
  e.d.resize(e.p.size(), false, s.physics.viscosity == ViscosityKind::LaminarSps);
  select_force_function(s.physics)(s.physics, grid, e.p, scratch, e.d);
  return e;
}

// Largest |drho| over the wall particles of the left half (the middle column, on the mid-plane, is the left
// half's) and of the right half, away from the wall's ends (within 2h = 0.17 m of them the end halves act on
// the water on both sides).
std::pair<double, double> wall_half_drho(const WallEvaluation& e) {
  double left = 0, right = 0;
  for (std::size_t i = 0; i < e.p.size(); ++i) {
    if (e.p.kind[i] == Kind::Fluid || e.p.z[i] < -0.15 + 0.17 || e.p.z[i] > 1.2 - 0.17) continue;
    double& half = e.p.x[i] < 0.58 ? left : right;
    half = std::max(half, std::abs(double(e.d.drho[i])));
  }
  return {left, right};
}

}  // namespace

TEST(TwoSidedWall, EachHalfActsOnlyOnItsOwnSide) {
  const auto [left_plain, right_plain] = wall_half_drho(evaluate_thin_wall({}));
  ASSERT_GT(right_plain, 0);
  EXPECT_GT(left_plain, 0.2 * right_plain);  // the kernel reaches through (measured 0.28): the test can tell
  const WallEvaluation two = evaluate_thin_wall({"wall[0].two_sided=true"});
  const auto [left, right] = wall_half_drho(two);
  EXPECT_EQ(left, 0);
  EXPECT_GT(right, 0.5 * right_plain);
  // the left water: what it gets without any water on the right (to float rounding: the SIMD lanes sum the
  // masked neighbours in another order)
  const WallEvaluation alone =
      evaluate_thin_wall({"wall[0].two_sided=true", "fluid[1].min=[1.3, 0.0]", "fluid[1].max=[1.45, 1.0]"});
  std::map<std::uint32_t, std::size_t> at;
  for (std::size_t i = 0; i < alone.p.size(); ++i) at[alone.p.id[i]] = i;
  int compared = 0;
  for (std::size_t i = 0; i < two.p.size(); ++i) {
    if (two.p.kind[i] != Kind::Fluid || two.p.x[i] > 0.5) continue;
    const std::size_t j = at.at(two.p.id[i]);
    ASSERT_EQ(alone.p.x[j], two.p.x[i]);
    EXPECT_NEAR(alone.d.ax[j], two.d.ax[i], 1e-5 * (1 + std::abs(two.d.ax[i])));
    EXPECT_NEAR(alone.d.az[j], two.d.az[i], 1e-5 * (10 + std::abs(two.d.az[i])));
    EXPECT_NEAR(alone.d.drho[j], two.d.drho[i], 1e-5 * (1 + std::abs(two.d.drho[i])));
    ++compared;
  }
  EXPECT_EQ(compared, 200);
}

TEST(TwoSidedWall, EndHalvesActOnTheWaterOnBothSides) {
  // A curtain wall's lip: the particles within 2h of the bottom face belong to its half (normal -z) and see
  // the water under the lip whichever side of the mid-plane it is on; the rest split at the mid-plane in x.
  const Scene s = parse_scene(kThinWall, "thin.toml", {"wall[0].two_sided=true", "wall[0].min=[0.5, 0.4]"});
  const ParticleStore p = build_particles(s).particles;
  const double reach = 2 * s.physics.h;
  int ends = 0, sides = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] == Kind::Fluid) continue;
    if (p.z[i] - 0.4 < reach) {
      EXPECT_EQ(p.side[i], kSideMinusZ) << p.x[i] << ", " << p.z[i];
      real nx, nz, off;
      side_plane(p.side[i], p.side_offset[i], nx, nz, off);
      for (double x : {0.52, 0.63})  // under the lip, left and right of the mid-plane
        EXPECT_TRUE(side_sees(nx, nz, off, static_cast<real>(x - p.x[i]), static_cast<real>(0.35 - p.z[i])));
      ++ends;
    } else if (p.z[i] < 1.2 - reach) {
      // the middle column, on the mid-plane, is the left half's
      EXPECT_EQ(p.side[i], p.x[i] < 0.58 ? kSideMinusX : kSidePlusX) << p.x[i] << ", " << p.z[i];
      ++sides;
    }
  }
  EXPECT_EQ(ends, 3 * 3);  // three rows within 0.17 m of the lip, three particles across
  EXPECT_EQ(sides, 3 * 10);
}

// adami2012: every particle of the two-sided wall acts on the water on each side with the pressure of that
// side's water, so each side's water gets what a plain wall gives it with the other side's water taken away.
// The right water stands lower (0.6 m against 1 m) and runs at the wall.
TEST(TwoSidedWall, Adami2012ActsOnEachSideAsAPlainWallWithThatSideAlone) {
  const std::vector<std::string> base = {"physics.boundary=\"adami2012\"", "fluid[1].max=[1.15, 0.6]"};
  const auto with = [&](std::vector<std::string> more) {
    more.insert(more.begin(), base.begin(), base.end());
    return more;
  };
  const TaitEOS eos = parse_scene(kThinWall, "thin.toml", base).physics.eos;
  // hydrostatic below each water's own top (the scene's start takes the higher top near the wall)
  const auto density = [&](double x, double z) {
    const double top = x < 0.5 ? 1.0 : 0.6;
    return eos.density(static_cast<real>(eos.rho0 * 9.81 * std::max(0.0, top - z)));
  };
  const WallEvaluation two = evaluate_thin_wall(with({"wall[0].two_sided=true"}), density);
  const WallEvaluation plain = evaluate_thin_wall(base, density);
  const WallEvaluation left_alone = evaluate_thin_wall(with({"fluid[1].min=[1.3, 0.0]", "fluid[1].max=[1.45, 0.6]"}), density);
  const WallEvaluation right_alone = evaluate_thin_wall(with({"fluid[0].min=[-0.3, 0.0]", "fluid[0].max=[-0.2, 1.0]"}), density);
  // fluid particles by position (the blocks moved away change the ids)
  const auto by_position = [](const WallEvaluation& e) {
    std::map<std::pair<long, long>, std::size_t> at;
    for (std::size_t i = 0; i < e.p.size(); ++i)
      if (e.p.kind[i] == Kind::Fluid) at[{std::lround(e.p.x[i] * 1e4), std::lround(e.p.z[i] * 1e4)}] = i;
    return at;
  };
  const auto at_left = by_position(left_alone), at_right = by_position(right_alone), at_plain = by_position(plain);
  int compared = 0;
  double plain_error = 0;  // the plain wall with both waters: how far the left water's ax is from alone
  for (std::size_t i = 0; i < two.p.size(); ++i) {
    if (two.p.kind[i] != Kind::Fluid || (two.p.x[i] > 0.5 && two.p.x[i] < 0.65)) continue;
    const std::pair<long, long> key{std::lround(two.p.x[i] * 1e4), std::lround(two.p.z[i] * 1e4)};
    const bool left = two.p.x[i] < 0.5;
    const WallEvaluation& alone = left ? left_alone : right_alone;
    const std::size_t j = (left ? at_left : at_right).at(key);
    EXPECT_NEAR(alone.d.ax[j], two.d.ax[i], 1e-5 * (1 + std::abs(two.d.ax[i]))) << two.p.x[i] << ", " << two.p.z[i];
    EXPECT_NEAR(alone.d.az[j], two.d.az[i], 1e-5 * (10 + std::abs(two.d.az[i]))) << two.p.x[i] << ", " << two.p.z[i];
    EXPECT_NEAR(alone.d.drho[j], two.d.drho[i], 1e-5 * (1 + std::abs(two.d.drho[i])));
    if (left) plain_error = std::max(plain_error, double(std::abs(plain.d.ax[at_plain.at(key)] - alone.d.ax[j])));
    ++compared;
  }
  EXPECT_EQ(compared, 200 + 120);
  EXPECT_GT(plain_error, 1.0);  // m/s^2: without two_sided the right water's lower pressure reaches the left
}

TEST(TwoSidedWall, Adami2012HasNoEndHalves) {
  // each particle acts on both sides already: the lip's particles split at the mid-plane in x like the rest
  const Scene s = parse_scene(kThinWall, "thin.toml",
                              {"wall[0].two_sided=true", "wall[0].min=[0.5, 0.4]", "physics.boundary=\"adami2012\""});
  const ParticleStore p = build_particles(s).particles;
  int walls = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] == Kind::Fluid) continue;
    EXPECT_EQ(p.side[i], p.x[i] < 0.58 ? kSideMinusX : kSidePlusX) << p.x[i] << ", " << p.z[i];
    ++walls;
  }
  EXPECT_EQ(walls, 3 * 16);
}

TEST(TwoSidedWall, NeedsABox) {
  EXPECT_THROW(parse_scene(kThinWall, "thin.toml", {"wall[0].two_sided=true", "wall[0].shape=\"tank\""}), SceneError);
}

// Kernel gradient correction (Bonet & Lok 1999, blended to the identity by det M where the support is cut).

TEST(KernelGradientCorrection, BlendsFromTheInverseToTheIdentityByTheDeterminant) {
  using KGC = KernelGradientCorrectionBonetLok1999;
  const auto b_of_identity = KGC::correction(1, 0, 1);
  EXPECT_FLOAT_EQ(b_of_identity.xx, 1);
  EXPECT_FLOAT_EQ(b_of_identity.xz, 0);
  EXPECT_FLOAT_EQ(b_of_identity.zz, 1);
  // B M = w I + (1 - w) M with w = d^2 / (d^2 + 0.3)
  const real mxx = 1.1f, mxz = 0.2f, mzz = 0.9f, d = mxx * mzz - mxz * mxz, w = d * d / (d * d + 0.3f);
  const auto b = KGC::correction(mxx, mxz, mzz);
  EXPECT_NEAR(b.xx * mxx + b.xz * mxz, w + (1 - w) * mxx, 1e-6);
  EXPECT_NEAR(b.xx * mxz + b.xz * mzz, (1 - w) * mxz, 1e-6);
  EXPECT_NEAR(b.xz * mxz + b.zz * mzz, w + (1 - w) * mzz, 1e-6);
  // a particle alone or on a line of neighbours: the identity
  const auto alone = KGC::correction(0, 0, 0), line = KGC::correction(0.5f, 0, 0);
  EXPECT_FLOAT_EQ(alone.xx, 1); EXPECT_FLOAT_EQ(alone.zz, 1);
  EXPECT_FLOAT_EQ(line.xx, 1); EXPECT_FLOAT_EQ(line.zz, 1);
}

TEST(KernelGradientCorrection, ConservesLinearMomentum) {
  for (auto v : {ViscosityKind::Artificial, ViscosityKind::LaminarSps}) {
    Cloud c = random_cloud(KernelKind::WendlandC2, v, DiffusionKind::Antuono2010, 0, 7);
    c.opt.gradient_correction = GradientCorrection::BonetLok1999;
    const Derivatives der = evaluate(c);
    expect_momentum_conserved(c, der);
  }
}

TEST(KernelGradientCorrection, MakesTheGradientOfALinearFieldExactInADisorderedCloud) {
  // The particles jittered by up to 30 % of dp: the plain kernel gradient of a linear field,
  // sum_j V_j (f_j - f_i) grad_i W_ij, misses grad f by the disorder's error; with B_i it is exact where the
  // support is full, up to the blend's share of the identity, 1 - w = 0.3 / 1.3 at det M = 1.
  Cloud c = random_cloud(KernelKind::WendlandC2, ViscosityKind::Laminar, DiffusionKind::None, 0, 3);
  c.opt.h = 1.7f * c.opt.dp;
  c.grid = CellGrid(-0.05, -0.05, 0.65, 0.45, 2 * c.opt.h);
  std::vector<LostParticle> lost;
  c.grid.sort(c.p, lost);
  const WendlandC2 kernel(c.opt.h);
  const std::size_t n = c.p.size();
  std::vector<real> xs(n), zs(n), fluid(n, 1), bxx, bxz, bzz;
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = static_cast<real>(c.p.x[i] - c.grid.x_min());
    zs[i] = static_cast<real>(c.p.z[i] - c.grid.z_min());
  }
  KernelGradientCorrectionBonetLok1999::matrices(kernel, c.grid, c.p, xs.data(), zs.data(), fluid.data(),
                                                 [](std::size_t, real, real) { return true; }, bxx, bxz, bzz);
  const double gfx = 3, gfz = -2;  // grad f
  const double edge = 2 * c.opt.h;
  double plain = 0, corrected = 0;
  int count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (c.p.x[i] < edge || c.p.x[i] > 30 * c.opt.dp - edge || c.p.z[i] < edge || c.p.z[i] > 20 * c.opt.dp - edge) continue;
    double gx = 0, gz = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const double rx = c.p.x[i] - c.p.x[j], rz = c.p.z[i] - c.p.z[j], r = std::hypot(rx, rz);
      if (j == i || r >= 2 * c.opt.h) continue;
      const double fac = kernel.fac_in(static_cast<real>(r) * kernel.inv_h), vol = c.p.mass[j] / c.p.rho[j];
      const double df = gfx * (c.p.x[j] - c.p.x[i]) + gfz * (c.p.z[j] - c.p.z[i]);
      gx += vol * df * fac * rx;
      gz += vol * df * fac * rz;
    }
    plain += std::hypot(gx - gfx, gz - gfz);
    corrected += std::hypot(bxx[i] * gx + bxz[i] * gz - gfx, bxz[i] * gx + bzz[i] * gz - gfz);
    ++count;
  }
  ASSERT_GT(count, 50);
  plain /= count;
  corrected /= count;
  std::printf("linear field gradient error: plain %.3g, corrected %.3g (grad f = %.3g)\n", plain, corrected, std::hypot(gfx, gfz));
  EXPECT_GT(plain, 0.05 * std::hypot(gfx, gfz));   // the disorder's error is there to correct
  EXPECT_LT(corrected, 0.3 * plain);
}

namespace {

// A block of nx x nz fluid particles on the lattice, moving at (1, 0) m/s, Wendland C2 at h = 1.7 dp.
Cloud lattice_block(int nx, int nz, real shifting) {
  Cloud c;
  c.opt.kernel = KernelKind::WendlandC2; c.opt.viscosity = ViscosityKind::Laminar; c.opt.shifting = shifting;
  c.opt.dp = 0.02f; c.opt.h = 1.7f * c.opt.dp;
  c.opt.eos = TaitEOS(1000, 30, 7);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < nz; ++j) c.p.push((i + 0.5) * c.opt.dp, (j + 0.5) * c.opt.dp, 0.4f, 1000, Kind::Fluid);
  for (std::size_t i = 0; i < c.p.size(); ++i) c.p.vx[i] = 1;
  c.grid = CellGrid(-0.1, -0.1, nx * c.opt.dp + 0.1, nz * c.opt.dp + 0.1, 2 * c.opt.h);
  std::vector<LostParticle> lost;
  c.grid.sort(c.p, lost);
  return c;
}

std::size_t nearest(const ParticleStore& p, double x, double z) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < p.size(); ++i)
    if (std::hypot(p.x[i] - x, p.z[i] - z) < std::hypot(p.x[best] - x, p.z[best] - z)) best = i;
  return best;
}

}  // namespace

TEST(ParticleShifting, LeavesALatticeAloneAndPushesADisplacedParticleBack) {
  Cloud c = lattice_block(30, 20, 2);
  const real dp = c.opt.dp, h = c.opt.h;
  const std::size_t centre = nearest(c.p, 15 * dp, 10 * dp), top = nearest(c.p, 15 * dp, 19.5 * dp);
  Derivatives d = evaluate(c);
  ASSERT_EQ(d.advect_x.size(), c.p.size());
  EXPECT_LT(std::hypot(d.advect_x[centre], d.advect_z[centre]), 1e-4);  // regular: nothing to shift
  // The free surface's own concentration jump is not disorder: the top row stays where the flow takes it.
  EXPECT_EQ(d.advect_x[top], 0);
  EXPECT_EQ(d.advect_z[top], 0);

  // Moved 0.2 dp towards its right-hand neighbour, it is shifted back at a speed of order A h |u| 0.2 dp / h^2.
  const double x0 = c.p.x[centre];
  c = lattice_block(30, 20, 2);
  const std::size_t moved = nearest(c.p, x0, 10 * dp);
  c.p.x[moved] += 0.2 * dp;
  d = evaluate(c);
  EXPECT_LT(d.advect_x[moved], -0.05 * 2 * h * 0.2 * dp / (h * h));
  EXPECT_LT(std::abs(d.advect_z[moved]), 1e-3 * std::abs(d.advect_x[moved]));
}

TEST(ParticleShifting, MovesTheRowUnderTheSurfaceOnlyAlongIt) {
  // One row under the surface the concentration falls off upwards (grad C h = 0.19 here): shifted along it,
  // that row would be pushed up into the surface at 0.37 |u| with A = 2. It is shifted only along the surface.
  Cloud c = lattice_block(30, 20, 2);
  const real dp = c.opt.dp;
  const std::size_t under = nearest(c.p, 15 * dp, 18.5 * dp);
  Derivatives d = evaluate(c);
  EXPECT_LT(std::hypot(d.advect_x[under], d.advect_z[under]), 1e-4);
  c.p.x[under] += 0.2 * dp;
  d = evaluate(c);
  EXPECT_LT(d.advect_x[under], -0.01);
  EXPECT_LT(std::abs(d.advect_z[under]), 0.05 * std::abs(d.advect_x[under]));
}

TEST(ParticleShifting, AllocatesNothingWhenOff) {
  Cloud c = lattice_block(10, 10, 0);
  EXPECT_FALSE(c.opt.advects());
  EXPECT_TRUE(evaluate(c).advect_x.empty());
}
