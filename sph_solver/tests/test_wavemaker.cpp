// Piston wave-maker: transfer functions against their formulas, consistent position and velocity,
// and the sign and size of the absorption, drift and acceleration-limit corrections.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <utility>
#include <vector>

#include "sph/boundaries/piston_second_order_schaffer1996.hpp"
#include "sph/boundaries/piston_wavemaker.hpp"

using namespace sph;

namespace {
PistonSpec flume(PistonSpec::Theory theory) {
  PistonSpec s;
  s.theory = theory;
  s.height = 2; s.period = 7; s.depth = 10; s.ramp_periods = 2; s.still_water_level = 10;
  s.absorption = PistonSpec::Absorption::None;
  return s;
}
}  // namespace

TEST(Wavemaker, DispersionRelationHolds) {
  for (double T : {2.0, 4.0, 7.0, 12.0, 30.0}) {
    const double w = 2 * M_PI / T, k = wavenumber(w, 10);
    EXPECT_NEAR(w * w, 9.81 * k * std::tanh(k * 10), 1e-10 * w * w) << T;
  }
}

TEST(Wavemaker, BieselStrokeMatchesTransferFunction) {
  const PistonWavemaker p(flume(PistonSpec::Theory::Biesel));
  const double kh = p.wavenumber() * 10;
  EXPECT_NEAR(p.m1(), 2 * (std::cosh(2 * kh) - 1) / (std::sinh(2 * kh) + 2 * kh), 1e-12);
  EXPECT_NEAR(p.stroke(), 2 / p.m1(), 1e-12);
  EXPECT_NEAR(p.stroke(), 1.9464, 1e-3);  // T = 7 s, h = 10 m
  // After the ramp the paddle swings +-S/2.
  double lo = 1e9, hi = -1e9;
  for (double t = 20; t < 27; t += 0.01) { lo = std::min(lo, p.target_position(t)); hi = std::max(hi, p.target_position(t)); }
  EXPECT_NEAR(hi - lo, p.stroke(), 1e-3);
  EXPECT_EQ(p.target_position(0), 0);
}

TEST(Wavemaker, VelocityIsTheDerivativeOfPosition) {
  for (auto th : {PistonSpec::Theory::Biesel, PistonSpec::Theory::Madsen}) {
    const PistonWavemaker p(flume(th));
    for (double t : {0.5, 3.0, 7.0, 13.9, 20.0}) {
      const double e = 1e-5;
      EXPECT_NEAR(p.target_velocity(t), (p.target_position(t + e) - p.target_position(t - e)) / (2 * e), 1e-6) << t;
    }
  }
}

TEST(Wavemaker, MadsenAddsTheSecondOrderTerm) {
  const PistonWavemaker b(flume(PistonSpec::Theory::Biesel)), m(flume(PistonSpec::Theory::Madsen));
  const double kh = b.wavenumber() * 10, s = std::sinh(kh);
  const double a2 = 4.0 / (32 * 10) * (3 * std::cosh(kh) / (s * s * s) - 2 / b.m1());
  const double t = 30.0, w = 2 * M_PI / 7;
  EXPECT_NEAR(m.target_position(t) - b.target_position(t), a2 * std::sin(2 * w * t), 1e-12);
  EXPECT_LT(m.ursell(), 26.3);
  EXPECT_TRUE(m.warnings().empty());
}

// The absorption's target is the wave in the flume, Stokes bound harmonic included, whichever theory moves
// the paddle: the bound harmonic is the water's, and both theories' waves carry it.
TEST(Wavemaker, TheTargetWaveCarriesItsBoundHarmonicUnderEitherTheory) {
  for (auto theory : {PistonSpec::Theory::Biesel, PistonSpec::Theory::Madsen}) {
    const PistonWavemaker p(flume(theory));
    const double k = p.wavenumber(), kh = k * 10, s = std::sinh(kh), w = 2 * M_PI / 7, x = 12.0;
    const double bound = 4.0 * k / 16 * std::cosh(kh) * (2 + std::cosh(2 * kh)) / (s * s * s);
    // second-harmonic Fourier coefficients over one period after the ramp
    double c = 0, sn = 0;
    const int n = 7000;
    for (int i = 0; i < n; ++i) {
      const double t = 21 + 7.0 * i / n, e = p.target_elevation(t, x);
      c += 2.0 / n * e * std::cos(2 * w * t);
      sn += 2.0 / n * e * std::sin(2 * w * t);
    }
    EXPECT_NEAR(std::hypot(c, sn), bound, 1e-6) << static_cast<int>(theory);
    EXPECT_NEAR(std::remainder(std::atan2(sn, c) - 2 * k * x, 2 * M_PI), 0, 1e-6);  // crest under the first's
  }
}

// Schaffer (1996) is Madsen (1971) in shallow water, where Madsen's long-wave theory holds, and departs from it
// in intermediate depth, most near kh = 1.15 where Madsen's coefficient crosses zero.
TEST(Wavemaker, Schaffer1996IsMadsenInShallowWater) {
  for (double h : {2.0, 10.0}) {
    PistonSpec biesel = flume(PistonSpec::Theory::Biesel);
    biesel.depth = h; biesel.still_water_level = h; biesel.height = 0.01 * h; biesel.period = 100;  // kh = 0.03, 0.06
    PistonSpec madsen = biesel, schaffer = biesel;
    madsen.theory = PistonSpec::Theory::Madsen;
    schaffer.theory = PistonSpec::Theory::Schaffer1996;
    const double t = 300.3;  // after the ramp
    const double x1 = PistonWavemaker(biesel).target_position(t);
    const double x2_madsen = PistonWavemaker(madsen).target_position(t) - x1;
    EXPECT_NEAR(PistonWavemaker(schaffer).target_position(t) - x1, x2_madsen, 2e-3 * std::abs(x2_madsen)) << h;
  }
}

// The 2w stroke at h = 10 m, a = 1 m against an independent solution of the same second-order boundary-value
// problem (every first-order mode pair, 25 to 1,600 evanescent modes, extrapolated in 1/modes; a review's
// check, 2026-12-21): T = 4 s 27.72 mm at 46.0 deg, 7 s 33.44 mm at 7.2 deg (5.4 times Madsen's 6.15 mm),
// 12 s 187.17 mm at 0.08 deg.
TEST(Wavemaker, Schaffer1996StrokeMatchesAnIndependentSolution) {
  const struct { double period, stroke, phase_deg; } cases[] = {{4, 0.02772, 46.0}, {7, 0.03344, 7.2}, {12, 0.18717, 0.08}};
  for (const auto& c : cases) {
    const SuperharmonicStroke x2 = schaffer1996_piston_superharmonic(2 * M_PI / c.period, 10, 9.81);
    EXPECT_NEAR(x2.per_a2, c.stroke, 1e-3 * c.stroke) << c.period;
    EXPECT_NEAR(x2.phase * 180 / M_PI, c.phase_deg, 0.1) << c.period;
  }
}

TEST(Wavemaker, WarnsOutsideTheTheorysRange) {
  PistonSpec s = flume(PistonSpec::Theory::Madsen);
  s.period = 20;  // long wave in 10 m: Ursell number far above 26.3
  EXPECT_FALSE(PistonWavemaker(s).warnings().empty());
  s = flume(PistonSpec::Theory::Biesel);
  s.height = 6; s.period = 4;  // H/L = 0.24: beyond breaking
  EXPECT_FALSE(PistonWavemaker(s).warnings().empty());
}

// Miche's limit (the scene refuses steeper waves, scene.cpp): the near-breaking warning from 80 % of it,
// none for a user's signal or a coupled paddle (whose limit is 0: every coupled run warned before).
TEST(Wavemaker, BreakingLimitAndItsWarning) {
  PistonSpec s = flume(PistonSpec::Theory::Biesel);
  const PistonWavemaker ok(s);
  const double L = 2 * M_PI / ok.wavenumber();
  EXPECT_NEAR(ok.breaking_steepness(), 0.142 * std::tanh(ok.wavenumber() * s.depth), 1e-12);
  EXPECT_TRUE(ok.warnings().empty());
  s.height = 0.9 * ok.breaking_steepness() * L;
  EXPECT_FALSE(PistonWavemaker(s).warnings().empty());
  s.theory = PistonSpec::Theory::Series;
  EXPECT_EQ(PistonWavemaker(s).breaking_steepness(), 0);
  s.theory = PistonSpec::Theory::Coupled;
  s.height = 0.5;
  EXPECT_TRUE(PistonWavemaker(s).warnings().empty());
}

// Havelock's evanescent series against an independent evaluation (scipy brentq roots, 2,000 modes).
TEST(Wavemaker, EvanescentNearFieldOfAPiston) {
  EXPECT_NEAR(piston_evanescent_gain(2 * M_PI / 4, 10, 0.0), 0.684578, 2e-5);
  EXPECT_NEAR(piston_evanescent_gain(2 * M_PI / 4, 10, 1.36), 0.466780, 1e-6);
  EXPECT_NEAR(piston_evanescent_gain(2 * M_PI / 7, 10, 1.36), 0.042879, 1e-6);
  // Long waves: a uniform paddle is the progressive mode's own profile, nothing evanescent.
  EXPECT_LT(piston_evanescent_gain(2 * M_PI / 60, 10, 0.0), 1e-3);
}

// A paddle with no target wave (the gauge reads only the excess) and no drift correction.
PistonSpec absorbing_only(PistonSpec::Absorption kind, double period, double gauge_distance,
                          bool harmonics = true) {
  PistonSpec s = flume(PistonSpec::Theory::Biesel);
  s.absorption = kind;
  s.absorb_harmonics = harmonics;
  s.period = period;
  s.gauge_distance = gauge_distance;
  s.height = 1e-9;
  s.drift_fraction = 1e6;
  return s;
}

// The absorption's complex gain at the wave frequency as linear theory of its loop wants it: sqrt(g/h) for
// "long_wave"; for "linear" (w/m1)/(e^{ikd} + i E(d)/m1), which re-reflects nothing at w (below).
std::complex<double> wanted_gain(const PistonWavemaker& p) {
  const PistonSpec& s = p.spec();
  if (s.absorption == PistonSpec::Absorption::LongWave) return std::sqrt(9.81 / s.depth);
  const double w = 2 * M_PI / s.period;
  const std::complex<double> i(0, 1);
  return w / p.m1() / (std::exp(i * p.wavenumber() * s.gauge_distance) + i * p.evanescent_gain() / p.m1());
}

// An elevation excess at the wave frequency is met by a paddle velocity -C times it, through the
// band-pass (one-period high-pass, T/40 low-pass): for "long_wave" C = G, gain within 3 % (the band-pass
// costs 1.8 %) and phase within 1 degree; for "linear" the band-pass is divided out: within 0.5 %, 0.5 degree.
// With no target wave there is no near field of the target motion to expect at the gauge. The notches at 2w
// and 3w change neither (with their partners at w/2 and w/3 they pass w with gain 1, phase 0).
TEST(Wavemaker, AbsorptionOpposesAnExcessElevation) {
  for (const bool absorb_harmonics : {true, false})
  for (const auto kind : {PistonSpec::Absorption::LongWave, PistonSpec::Absorption::Linear}) {
    PistonWavemaker p(absorbing_only(kind, 4, 1.36, absorb_harmonics));
    EXPECT_NEAR(p.evanescent_gain(), 0.466780, 1e-6);
    const double w = 2 * M_PI / 4, dt = 1e-3;
    const std::complex<double> gain = wanted_gain(p);
    const bool exact = kind == PistonSpec::Absorption::Linear;
    double c = 0, sn = 0, t = 0;
    const int n = static_cast<int>(4 / dt);
    for (int i = 0; i < 20 * n; ++i, t += dt) {
      p.begin_step(t, dt, 0.1 * std::cos(w * t));
      if (i >= 19 * n) {  // the last period, filters settled: project the correction on cos and sin
        c += p.state().correction * std::cos(w * t) * 2.0 / n;
        sn += p.state().correction * std::sin(w * t) * 2.0 / n;
      }
    }
    EXPECT_NEAR(std::hypot(c, sn), 0.1 * std::abs(gain), (exact ? 0.005 : 0.03) * 0.1 * std::abs(gain)) << exact;
    EXPECT_LT(c, 0);                                                       // opposes the excess
    EXPECT_NEAR(std::atan2(sn, -c), std::arg(gain), (exact ? 0.5 : 1.0) * M_PI / 180) << exact;  // lags by kd and E
  }
}

// The paddle facing a reflected wave, in a linear loop: the gauge at d reads the incoming wave, the wave the
// paddle reflects and the waves its correction makes (progressive, d/c late, and evanescent). What leaves the
// paddle, R cos(wt) + (m1/w) u_corr, against the incoming R: "linear" re-reflects nothing (< 0.5 %), and
// "long_wave" what linear theory of the same loop says (0.31 at T = 4 s, d = 1.36 m; 0.20 at T = 7 s,
// d = 3.4 m, the coarse flume's gauge), with or without the notches at 2w and 3w.
TEST(Wavemaker, AbsorbingPaddleReReflectsWhatLinearTheorySays) {
  for (const bool absorb_harmonics : {true, false})
  for (const auto kind : {PistonSpec::Absorption::LongWave, PistonSpec::Absorption::Linear}) {
    for (const auto [T, d] : {std::pair{4.0, 1.36}, std::pair{7.0, 3.4}, std::pair{9.0, 1.36}}) {
      PistonWavemaker p(absorbing_only(kind, T, d, absorb_harmonics));
      const double w = 2 * M_PI / T, k = p.wavenumber(), m1 = p.m1(), E = p.evanescent_gain(), dt = 1e-3;
      const int n = static_cast<int>(std::lround(T / dt)), delay = static_cast<int>(std::lround(d / (w / k) / dt));
      // Linear theory of the loop with the band-pass's gain and phase at w.
      const std::complex<double> i(0, 1), e = 1.0 / (1.0 + i * w * 2.0 * T);
      const std::complex<double> band = (1.0 - e) * (1.0 - e) / (1.0 + i * w * T / 40.0);
      const std::complex<double> C = kind == PistonSpec::Absorption::Linear ? wanted_gain(p) : wanted_gain(p) * band;
      const std::complex<double> X = -C * 2.0 * std::cos(k * d) / (i * w + C * (i * m1 * std::exp(-i * k * d) + E));
      const double theory = std::abs(1.0 + i * m1 * X);
      std::vector<double> u;
      double c = 0, sn = 0, t = 0;
      for (int j = 0; j < 30 * n; ++j, t += dt) {
        const double R = 0.1 * std::min(1.0, t / (3 * T));  // the incoming wave, ramped on
        const double made = j >= delay ? u[j - delay] : 0.0;
        const double standing = R * (std::cos(w * t + k * d) + std::cos(w * t - k * d));
        p.begin_step(t, dt, standing + m1 / w * made + E * p.position_at(t));
        u.push_back(p.velocity());
        if (j >= 29 * n) {
          const double out = R * std::cos(w * t) + m1 / w * p.velocity();
          c += out * std::cos(w * t) * 2.0 / n;
          sn += out * std::sin(w * t) * 2.0 / n;
        }
      }
      const double rr = std::hypot(c, sn) / 0.1;
      if (kind == PistonSpec::Absorption::Linear) EXPECT_LT(rr, 0.005) << T << " " << d;
      EXPECT_NEAR(rr, theory, 0.005) << T << " " << d;
      if (kind == PistonSpec::Absorption::LongWave && T == 4.0) EXPECT_NEAR(rr, 0.31, 0.01);
    }
  }
}

// A gauge reading exactly the linear wave the paddle makes (Havelock: progressive plus the evanescent field
// of its actual motion) leaves the absorption nothing to do: the paddle follows Biesel's stroke and phase
// to 1 % of the stroke. Reading the evanescent part as an excess, it lagged by 7 degrees at T = 4 s.
TEST(Wavemaker, TheLinearWaveOfItsOwnMotionNeedsNoCorrection) {
  PistonSpec s = flume(PistonSpec::Theory::Biesel);
  s.absorption = PistonSpec::Absorption::LongWave;
  s.period = 4;
  s.gauge_distance = 1.36;
  PistonWavemaker p(s), target(s);
  const double dt = 1e-3;
  double worst = 0, t = 0;
  for (int i = 0; i < 40000; ++i, t += dt) {
    const double x = p.position_at(t);
    p.begin_step(t, dt, target.target_elevation(t, s.gauge_distance + x) + p.evanescent_gain() * x);
    if (t > 20) worst = std::max(worst, std::abs(p.position_at(t) - target.target_position(t)));
  }
  EXPECT_LT(worst, 0.01 * p.stroke());
}

// The same with Schaffer's second-order stroke: the gauge also reads the near field of the 2w stroke (at
// d = 2.72 m, T = 7 s: 0.48 of its 33 mm, 0.016 m); the paddle must not answer it. Read as an excess, it
// moved the paddle 8.0 mm off its target at 2w with "long_wave", 6.3 mm with "linear".
// A Schaffer paddle (T = 7 s) over 60 s whose gauge reads the target wave, the near field of the paddle's own
// first-order motion and of its 2w stroke, and `excess` cos(n wt + 0.7) more (ramped over 2T): the largest
// departure of the paddle from its target position after t = `from`.
double worst_departure_from_schaffer(PistonSpec s, double excess, double from, int n = 2) {
  s.drift_fraction = 1e6;
  PistonSpec first_order = s;
  first_order.theory = PistonSpec::Theory::Biesel;
  PistonWavemaker p(s), target(s), biesel(first_order);
  const double w = 2 * M_PI / s.period, dt = 1e-3;
  double worst = 0, t = 0;
  for (int i = 0; i < 60000; ++i, t += dt) {
    const double x = p.position_at(t), x2 = target.target_position(t) - biesel.target_position(t), x1 = x - x2;
    const double near = p.evanescent_gain() * x1 + p.evanescent_gain_2w() * x2;
    const double extra = excess * std::min(1.0, t / (2 * s.period)) * std::cos(n * w * t + 0.7);
    p.begin_step(t, dt, target.target_elevation(t, s.gauge_distance + x) + near + extra);
    if (t > from) worst = std::max(worst, std::abs(p.position_at(t) - target.target_position(t)));
  }
  return worst;
}

TEST(Wavemaker, TheNearFieldOfTheSecondOrderStrokeNeedsNoCorrection) {
  for (const auto kind : {PistonSpec::Absorption::LongWave, PistonSpec::Absorption::Linear}) {
    PistonSpec s = flume(PistonSpec::Theory::Schaffer1996);
    s.absorption = kind;
    s.gauge_distance = 2.72;
    EXPECT_NEAR(PistonWavemaker(s).evanescent_gain_2w(), 0.4829, 1e-3);
    EXPECT_LT(worst_departure_from_schaffer(s, 0, 28), 1e-3) << static_cast<int>(kind);
  }
}

// The gauge reads a 2w or 3w excess the target does not have (20 mm, as the SPH surface's 2w near field at
// dp = 0.2 m): absorbing the harmonics, the paddle answers it and leaves Schaffer's target; with the notches
// it follows the theory (measured: 9.0 mm and 0.059 mm off at 2w, 5.3 mm and 0.026 mm at 3w), and still
// absorbs at w (above).
TEST(Wavemaker, AbsorbingTheFirstHarmonicOnlyThePaddleFollowsTheTheory) {
  for (const int n : {2, 3}) {
    double departure[2] = {0, 0};
    for (const bool harmonics : {true, false}) {
      PistonSpec s = flume(PistonSpec::Theory::Schaffer1996);
      s.absorption = PistonSpec::Absorption::Linear;
      s.absorb_harmonics = harmonics;
      s.gauge_distance = 1.36;
      departure[harmonics ? 0 : 1] = worst_departure_from_schaffer(s, 0.02, 42, n);
    }
    EXPECT_GT(departure[0], 3e-3) << n;
    EXPECT_LT(departure[1], 2e-4) << n;
  }
}

TEST(Wavemaker, AConstantGaugeOffsetDoesNotWalkThePaddle) {
  PistonSpec s = flume(PistonSpec::Theory::Biesel);
  s.absorption = PistonSpec::Absorption::LongWave;
  s.height = 1e-6;
  s.drift_fraction = 1e6;  // drift correction off: the absorption's own high-pass must do it
  PistonWavemaker p(s);
  double t = 0;
  const double dt = 0.01;
  double worst = 0;
  for (int i = 0; i < 40000; ++i, t += dt) {
    p.begin_step(t, dt, -0.05);
    worst = std::max(worst, std::abs(p.position_at(t)));
  }
  // Without the high-pass the paddle would have walked sqrt(g/h) 0.05 t = 20 m by t = 400 s. The trend
  // filter's step response integrates to zero: the paddle moves at most G 0.05 (2T) / e and comes back.
  const double G = std::sqrt(9.81 / 10);
  EXPECT_LT(worst, G * 0.05 * 14 / std::exp(1.0) * 1.05);
  EXPECT_LT(std::abs(p.position_at(t)), 1e-3);
  EXPECT_LT(std::abs(p.velocity()), 1e-6);
}

TEST(Wavemaker, DriftCorrectionPullsThePaddleBack) {
  PistonSpec s = flume(PistonSpec::Theory::Biesel);
  s.absorption = PistonSpec::Absorption::LongWave;
  s.height = 1e-6;  // practically no wave: only the corrections move the paddle
  PistonWavemaker p(s);
  // A steady push on the paddle (here added as the caller's extra velocity: whatever the band-pass lets
  // through, or a layered paddle's volume correction); the drift correction must bound the walk.
  double t = 0;
  const double dt = 0.01, push = 0.007;
  for (int i = 0; i < 100000; ++i, t += dt) p.begin_step(t, dt, 0.0, push);
  EXPECT_NEAR(p.velocity(), 0, 0.05 * push);  // the drift term has come to balance the push
  EXPECT_LT(std::abs(p.position_at(t)), push * 3 * 7 * 1.2);
}

TEST(Wavemaker, AccelerationLimitIsRespected) {
  PistonSpec s = flume(PistonSpec::Theory::Biesel);
  s.ramp_periods = 0;
  s.max_acceleration = 0.5;
  PistonWavemaker p(s);
  const double dt = 0.01;
  double u_prev = 0;
  for (double t = 0; t < 10; t += dt) {
    p.begin_step(t, dt, NAN);
    EXPECT_LE(std::abs(p.velocity() - u_prev), 0.5 * dt + 1e-12);
    u_prev = p.velocity();
  }
}

TEST(Wavemaker, SeriesSignalIsInterpolatedAndIntegrated) {
  PistonSpec s;
  s.theory = PistonSpec::Theory::Series;
  s.depth = 1;
  s.series_t = {0, 1, 2};
  s.series_v = {0, 0.2, 0.2};
  s.series_is_velocity = true;
  const PistonWavemaker v(s);
  EXPECT_NEAR(v.target_velocity(0.5), 0.1, 1e-12);
  EXPECT_NEAR(v.target_position(2), 0.1 + 0.2, 1e-12);  // trapezoid: 0.1 over [0,1], 0.2 over [1,2]
  s.series_is_velocity = false;
  const PistonWavemaker x(s);
  EXPECT_NEAR(x.target_position(1.5), 0.2, 1e-12);
}
