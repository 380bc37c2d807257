// Tait equation of state: round trip, reference state, sound speed.
#include <gtest/gtest.h>

#include "sph/physics/tait_eos.hpp"

using namespace sph;

TEST(TaitEOS, RoundTripPressureDensity) {
  const TaitEOS eos(1000, 40, 7);
  EXPECT_FLOAT_EQ(eos.B, 40 * 40 * 1000 / 7.0f);
  for (real rho : {990.f, 999.f, 1000.f, 1003.f, 1020.f}) EXPECT_NEAR(eos.density(eos.pressure(rho)), rho, 1e-3) << rho;
  EXPECT_FLOAT_EQ(eos.pressure(1000), 0);
  EXPECT_FLOAT_EQ(eos.sound_speed(1000), 40);
}

TEST(TaitEOS, GeneralExponentMatchesFastPath) {
  const TaitEOS fast(1000, 30, 7), general(1000, 30, 7.0000001f);
  for (real rho : {995.f, 1000.f, 1010.f}) EXPECT_NEAR(fast.pressure(rho), general.pressure(rho), 0.05) << rho;
}

TEST(TaitEOS, HydrostaticDensityIncreasesWithDepth) {
  const TaitEOS eos(1000, 62.6f, 7);
  const real p = 1000 * 9.81f * 1.0f;  // 1 m of water
  EXPECT_GT(eos.density(p), 1000.f);
  EXPECT_NEAR(eos.density(p) - 1000, p / (62.6f * 62.6f), 0.01 * p / (62.6f * 62.6f));  // linear limit dP / c0^2
}
