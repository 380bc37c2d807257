// Coupling inflow: the monotone interpolant, reading coupling.h5, and the coupled paddle's velocity against
// linear theory in both modes, with and without the transfer correction; scene checks of the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "sph/boundaries/piston_wavemaker.hpp"
#include "sph/coupling/coupling_inflow.hpp"
#include "sph/io/hdf5_file.hpp"
#include "sph/scene/scene.hpp"
#include "sph/sim/simulation.hpp"

using namespace sph;

namespace {

constexpr double kG = 9.81;

struct LinearWave {
  double h = 10, a = 0.01, T = 4, current = 0;  // current: a uniform mean flow added to u ...
  double current_from = 0;                       // ... from this time on (a step)
  double w() const { return 2 * M_PI / T; }
  double k() const { return wavenumber(w(), h); }
  double eta(double t) const { return a * std::cos(w() * t); }
  double mean_flow(double t) const { return t >= current_from ? current : 0.0; }
  double u(double t, double z) const {
    return mean_flow(t) + a * w() * std::cosh(k() * z) / std::sinh(k() * h) * std::cos(w() * t);
  }
  double q(double t) const { return mean_flow(t) * h + a * w() / k() * std::cos(w() * t); }  // integral of u, bed to SWL
};

// A coupling file as the far field writes it, from a linear wave: 50 samples per period, a column of
// cells of 0.25 m up to 15 m (air above the surface: alpha = 0, u = 0 there). interface_u: a cell the surface
// cuts, less than 0.9 water, gets its wet fraction as alpha and this velocity, as interFoam's interface cells.
// hole_from: the water cells above this height carry hole_factor times the wave's u, as interFoam's under the trough.
std::string write_file(const LinearWave& wave, double t_end, const std::string& name, double interface_u = NAN,
                       double hole_from = INFINITY, double hole_factor = 1) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  const double si = wave.T / 50;
  std::vector<double> t, z, dz, u, w, alpha, eta, q;
  for (double zc = 0.125; zc < 15; zc += 0.25) { z.push_back(zc); dz.push_back(0.25); }
  for (int i = 1; i * si <= t_end + 1e-9; ++i) {
    const double ti = i * si;
    t.push_back(ti);
    eta.push_back(wave.eta(ti));
    q.push_back(wave.q(ti));
    for (double zc : z) {
      const bool wet = zc < wave.h + wave.eta(ti);
      const double fraction = std::clamp((wave.h + wave.eta(ti) - (zc - 0.125)) / 0.25, 0.0, 1.0);
      const bool mixed = !std::isnan(interface_u) && fraction > 0 && fraction < 0.9;
      u.push_back(mixed ? interface_u : wet ? wave.u(ti, zc) * (zc > hole_from ? hole_factor : 1.0) : 0.0);
      w.push_back(0.0);
      alpha.push_back(mixed ? fraction : wet ? 1.0 : 0.0);
    }
  }
  H5File f = H5File::create(path);
  f.attr("schema", "owc-coupling/1");
  f.attr("depth", wave.h);
  f.attr("x_c", 40.0);
  f.attr("x_c_requested", 40.0);
  f.attr("wave_height", 2 * wave.a);
  f.attr("wave_period", wave.T);
  f.attr("wavelength", 2 * M_PI / wave.k());
  f.attr("sample_interval", si);
  f.attr("cells_per_wavelength", 100.0);
  f.attr("source_case_hash", "test");
  f.write("t", t); f.write("z", z); f.write("dz", dz); f.write("u", u); f.write("w", w);
  f.write("alpha", alpha); f.write("eta", eta); f.write("Q", q);
  return path;
}

PistonSpec coupled(const std::string& file, PistonSpec::CouplingMode mode, bool transfer) {
  PistonSpec s;
  s.theory = PistonSpec::Theory::Coupled;
  s.coupling = CouplingInflow::load(file);
  s.coupling_mode = mode;
  s.transfer_correction = transfer;
  s.depth = s.coupling->meta().depth;
  s.still_water_level = s.depth;
  s.height = s.coupling->meta().wave_height;
  s.period = s.coupling->meta().wave_period;
  s.ramp_periods = 0;
  s.absorption = PistonSpec::Absorption::None;
  return s;
}

// Amplitude of the first harmonic of f over one period starting at t0.
double amplitude(const std::function<double(double)>& f, double T, double t0) {
  double c = 0, s = 0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + T * i / n;
    c += f(t) * std::cos(2 * M_PI * t / T) * 2 / n;
    s += f(t) * std::sin(2 * M_PI * t / T) * 2 / n;
  }
  return std::hypot(c, s);
}

}  // namespace

TEST(MonotoneCubic, ReproducesASineAndDoesNotOvershootAStep) {
  std::vector<double> t, y, ys;
  for (int i = 0; i <= 100; ++i) { t.push_back(i * 0.02); y.push_back(std::sin(2 * M_PI * t.back())); ys.push_back(i < 50 ? 0.0 : 1.0); }
  const MonotoneCubic sine(t, y), step(t, ys);
  double worst = 0, lo = 0, hi = 0;
  for (double x = 0; x <= 2; x += 0.0013) {
    worst = std::max(worst, std::abs(sine(x) - std::sin(2 * M_PI * x)));
    lo = std::min(lo, step(x));
    hi = std::max(hi, step(x));
  }
  EXPECT_LT(worst, 2e-3);  // 50 samples per period
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
}

TEST(CouplingInflow, ReadsAndInterpolatesTheFile) {
  const LinearWave wave;
  const auto c = CouplingInflow::load(write_file(wave, 40, "owc_coupling_read.h5"));
  EXPECT_NEAR(c->t_end(), 40, 1e-9);
  EXPECT_DOUBLE_EQ(c->eta(0), 0);  // still water at t = 0 is implied
  for (double t : {10.03, 17.5, 33.3}) {
    EXPECT_NEAR(c->eta(t), wave.eta(t), 1e-3 * wave.a * 2);
    EXPECT_NEAR(c->flux(t), wave.q(t), 2e-3 * wave.q(0));
    EXPECT_NEAR(c->u(t, 5.1), wave.u(t, 5.1), 2e-3 * wave.u(0, 10) + 1e-3 * std::abs(wave.u(t, 5.1)));
    // Above the far-field surface the top water cell's velocity is carried, not the air's zero.
    EXPECT_NEAR(c->u(t, 14.0), c->u(t, wave.h + wave.eta(t) - 0.3), 0.2 * wave.u(0, 10));
  }
}

TEST(CouplingInflow, FluxPistonNeedsTheTransferCorrectionAtT4) {
  const LinearWave wave;  // T = 4 s, h = 10 m: kh = 2.57
  const std::string file = write_file(wave, 40, "owc_coupling_flux.h5");
  const PistonWavemaker with(coupled(file, PistonSpec::CouplingMode::FluxPiston, true));
  const PistonWavemaker without(coupled(file, PistonSpec::CouplingMode::FluxPiston, false));
  PistonSpec biesel_spec;
  biesel_spec.height = 2 * wave.a; biesel_spec.period = wave.T; biesel_spec.depth = wave.h; biesel_spec.ramp_periods = 0;
  const PistonWavemaker biesel(biesel_spec);
  const double target = amplitude([&](double t) { return biesel.target_velocity(t); }, wave.T, 20);
  const double got = amplitude([&](double t) { return with.target_velocity(t); }, wave.T, 20);
  const double bare = amplitude([&](double t) { return without.target_velocity(t); }, wave.T, 20);
  EXPECT_NEAR(got / target, 1, 0.01);
  const double kh = wave.k() * wave.h;
  EXPECT_NEAR(bare / target, with.m1() / kh, 0.01);  // the depth-mean flux alone under-generates by 1 - m1/kh
  EXPECT_NEAR(1 - with.m1() / kh, 0.27, 0.01);
}

TEST(CouplingInflow, ProfileLayersFollowTheLocalVelocity) {
  const LinearWave wave;
  const std::string file = write_file(wave, 40, "owc_coupling_profile.h5");
  for (double z : {1.0, 5.0, 9.5}) {
    PistonSpec s = coupled(file, PistonSpec::CouplingMode::Profile, true);
    s.layer_z = z;
    const PistonWavemaker layer(s);
    EXPECT_DOUBLE_EQ(layer.transfer(), 1.0);
    const double got = amplitude([&](double t) { return layer.target_velocity(t); }, wave.T, 20);
    EXPECT_NEAR(got, wave.a * wave.w() * std::cosh(wave.k() * z) / std::sinh(wave.k() * wave.h), 0.01 * wave.a * wave.w()) << z;
  }
}

// The cell the surface cuts is a mixture of water and air in interFoam, its velocity the air's as much as the
// water's: the profile takes the top water cell's velocity there (a cell at alpha 0.5-0.9 read -3.8 m/s at
// T = 4 s, H = 2 m, where the water cells stayed within -1.9 ... +2.3 m/s).
TEST(CouplingInflow, ProfileIgnoresTheInterfaceCellsVelocity) {
  LinearWave wave;
  wave.a = 0.3;  // the surface sweeps over cells, so that they are cut at every wet fraction
  const auto clean = CouplingInflow::load(write_file(wave, 40, "owc_coupling_clean.h5"));
  const auto mixed = CouplingInflow::load(write_file(wave, 40, "owc_coupling_mixed.h5", -5.0));
  double worst = 0, t = 20;
  for (; t < 24; t += 0.05)
    for (double z = 9.0; z < 10.5; z += 0.05) worst = std::max(worst, std::abs(mixed->u(t, z) - clean->u(t, z)));
  // The top water cell is at most one cell (0.25 m) below the one the clean file calls wet: u changes by about
  // k dz u there (0.02 m/s here).
  EXPECT_LT(worst, 0.1 * wave.a * wave.w()) << "the interface cell's -5 m/s leaked into the profile";
}

// The energy calibration's gain scales what the paddle follows in both modes, and nothing else: the absorption's
// target stays the far field's wave.
TEST(CouplingInflow, SignalGainScalesThePaddleSignalNotTheTarget) {
  const LinearWave wave;
  const std::string file = write_file(wave, 40, "owc_coupling_gain.h5");
  for (const auto mode : {PistonSpec::CouplingMode::FluxPiston, PistonSpec::CouplingMode::Profile}) {
    PistonSpec s = coupled(file, mode, true);
    s.layer_z = 5;
    const PistonWavemaker plain(s);
    s.signal_gain = 1.15;
    const PistonWavemaker gained(s);
    const double a = amplitude([&](double t) { return plain.target_velocity(t); }, wave.T, 20);
    const double b = amplitude([&](double t) { return gained.target_velocity(t); }, wave.T, 20);
    EXPECT_NEAR(b / a, 1.15, 1e-9);
    EXPECT_DOUBLE_EQ(gained.target_elevation(21.7, 1.3), plain.target_elevation(21.7, 1.3));
  }
}

TEST(CouplingInflow, TargetElevationIsTheSectionsWaveDelayed) {
  const LinearWave wave;
  const PistonWavemaker p(coupled(write_file(wave, 40, "owc_coupling_eta.h5"), PistonSpec::CouplingMode::FluxPiston, true));
  const double c = wave.w() / wave.k(), x = 1.3;
  for (double t : {12.0, 21.7}) EXPECT_NEAR(p.target_elevation(t, x), wave.eta(t - x / c), 2e-3 * wave.a);
}

namespace {
std::string coupled_scene(const std::string& file, double depth, double end, const std::string& extra = "") {
  return "[domain]\nmin = [-3.0, -1.0]\nmax = [40.0, 15.0]\n[resolution]\ndp = 0.5\n[time]\nend = " + std::to_string(end) +
         "\n[physics]\nreference_depth = 10.0\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [39.0, 10.0]\n"
         "[[wall]]\nname = \"tank\"\nshape = \"tank\"\nmin = [-2.0, 0.0]\nmax = [39.0, 14.0]\n"
         "[[wall]]\nname = \"paddle\"\nmin = [-1.5, 0.0]\nmax = [0.0, 14.0]\n[wall.motion]\ntype = \"piston\"\n"
         "theory = \"coupled\"\ncoupling_file = \"" + file + "\"\ndepth = " + std::to_string(depth) + "\n" + extra;
}
}  // namespace

TEST(CouplingInflow, SceneChecksTheFileAgainstTheScene) {
  const std::string file = write_file(LinearWave{}, 40, "owc_coupling_scene.h5");
  EXPECT_NO_THROW(parse_scene(coupled_scene(file, 10, 30), "ok.toml"));
  auto message = [](const std::string& text) {
    try { parse_scene(text, "bad.toml"); } catch (const SceneError& e) { return std::string(e.what()); }
    return std::string("no error");
  };
  EXPECT_NE(message(coupled_scene(file, 10, 60)).find("time.end: 60 s is beyond the coupling file"), std::string::npos)
      << message(coupled_scene(file, 10, 60));
  EXPECT_NE(message(coupled_scene(file, 12, 30)).find("wall[1].motion.depth: 12 m differs from the coupling file's depth 10 m"),
            std::string::npos) << message(coupled_scene(file, 12, 30));
  EXPECT_NE(message(coupled_scene(file, 10, 30, "coupling_x = 45.0\n")).find("coupling_x: 45 m is not the coupling file's section"),
            std::string::npos) << message(coupled_scene(file, 10, 30, "coupling_x = 45.0\n"));
  EXPECT_NE(message(coupled_scene("/nonexistent/coupling.h5", 10, 30)).find("coupling_file: cannot open /nonexistent/coupling.h5"),
            std::string::npos);
  EXPECT_NE(message(coupled_scene(file, 10, 30, "coupling_mode = \"inlet\"\n")).find("\"inlet\" is not valid; valid: flux_piston, profile"),
            std::string::npos);
  EXPECT_NE(message(coupled_scene(file, 10, 30, "signal_gain = 3.0\n")).find("wall[1].motion.signal_gain"), std::string::npos)
      << message(coupled_scene(file, 10, 30, "signal_gain = 3.0\n"));
}

// interFoam's u is 30-40 % below the wave's in the band under the trough (H = 2 m, T = 4 and 7 s): a profile paddle
// takes the linear shape from max(H, 1.5 m) below the nominal trough up (the scene's default), which restores the
// wave's u there from the cell below the band, and leaves the cells below the band as the far field has them.
TEST(CouplingInflow, ProfileTakesTheLinearShapeInTheBandUnderTheTrough) {
  LinearWave wave;
  wave.a = 0.5;  // H = 1 m: the default band, max(H, 1.5 m), starts at z = 10 - 0.5 - 1.5 = 8 m, between two cells
  const std::string file = write_file(wave, 40, "owc_coupling_hole.h5", NAN, 8.7, 0.7);
  const Scene sc = parse_scene(coupled_scene(file, 10, 30, "coupling_mode = \"profile\"\n"), "hole.toml");
  const CouplingInflow& shaped = *sc.walls[1].motion.piston.coupling;
  EXPECT_DOUBLE_EQ(shaped.linear_shape_above(), 8.0);
  const auto raw = CouplingInflow::load(file);
  double worst = 0, worst_raw = 0, below = 0;
  for (double t = 20; t < 24; t += 0.05) {
    for (double z = 8.7; z < 9.375; z += 0.05) {  // below the lowest top water cell's centre: always shaped
      worst = std::max(worst, std::abs(shaped.u(t, z) - wave.u(t, z)));
      worst_raw = std::max(worst_raw, std::abs(raw->u(t, z) - wave.u(t, z)));
    }
    for (double z = 0.5; z < 7.8; z += 0.3) below = std::max(below, std::abs(shaped.u(t, z) - raw->u(t, z)));
  }
  const double scale = wave.a * wave.w() / std::tanh(wave.k() * wave.h);  // the surface's u
  EXPECT_GT(worst_raw, 0.2 * scale) << "the file has no hole to fill";
  EXPECT_LT(worst, 0.005 * scale) << "the band does not follow the linear shape";
  EXPECT_EQ(below, 0.0) << "the cells below the band changed";

  // 0 follows the far field's u; the widest band starts at the bed and leaves the bottom cell as it is, a wider
  // one is refused; a flux piston has no rows to shape, and naming the band there is refused.
  auto with_band = [&](const std::string& band) {
    return parse_scene(coupled_scene(file, 10, 30, "coupling_mode = \"profile\"\nprofile_linear_band = " + band + "\n"), "band.toml");
  };
  EXPECT_DOUBLE_EQ(with_band("0").walls[1].motion.piston.coupling->u(21.3, 9.2), raw->u(21.3, 9.2));
  EXPECT_DOUBLE_EQ(with_band("9.5").walls[1].motion.piston.coupling->u(21.3, 0.125), raw->u(21.3, 0.125));
  try {
    with_band("10.0");
    ADD_FAILURE() << "a band below the bed was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("profile_linear_band: 10.0 is too large; valid: <= 9.5 m"), std::string::npos) << e.what();
  }
  try {
    parse_scene(coupled_scene(file, 10, 30, "profile_linear_band = 1.0\n"), "piston.toml");
    ADD_FAILURE() << "profile_linear_band was accepted for a flux piston";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("wall[1].motion.profile_linear_band: applies to coupling_mode = \"profile\" only"),
              std::string::npos) << e.what();
  }
}

// A layered paddle thinner than the kernel's reach let fluid through its rows to behind it (T = 4 s): its default
// thickness is 2h/dp rounded up, plus 1 column, and a thinner one is refused; a flux piston keeps 3.
TEST(CouplingInflow, ProfilePaddleIsThickerThanTheKernelsReach) {
  const std::string file = write_file(LinearWave{}, 40, "owc_coupling_thickness.h5");
  const std::string profile = "coupling_mode = \"profile\"\n";
  EXPECT_EQ(parse_scene(coupled_scene(file, 10, 30), "piston.toml").walls[1].layers, 3);
  EXPECT_EQ(parse_scene(coupled_scene(file, 10, 30, profile), "profile.toml").walls[1].layers, 4);  // 2h = 2.6 dp
  std::string text = coupled_scene(file, 10, 30, profile);
  text.insert(text.find("dp = 0.5\n") + 9, "h_factor = 1.7\n");
  EXPECT_EQ(parse_scene(text, "profile.toml").walls[1].layers, 5);  // 2h = 3.4 dp
  std::string thin = coupled_scene(file, 10, 30, profile);
  thin.insert(thin.find("max = [0.0, 14.0]\n") + 18, "layers = 3\n");
  try {
    parse_scene(thin, "thin.toml");
    ADD_FAILURE() << "a 3-column profile paddle was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("wall[1].layers: 3 columns (1.5 m) for the \"profile\" paddle \"paddle\" are thinner than "
                                         "the kernel's reach 2h = 1.3 m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("valid: layers >= 4"), std::string::npos) << e.what();
  }
}

// The paddle log's per-body force and velocity, from which the workflow takes the power a paddle puts in: one
// column for a flux piston, one per particle row for a layered paddle, each row's force summing to the force
// gauge's on the whole paddle, each velocity its row's own (a layered paddle's rows follow u(z)).
TEST(CouplingInflow, PaddleLogsTheForceAndVelocityOfEachLayer) {
  LinearWave wave;
  wave.a = 0.3;
  const std::string file = write_file(wave, 40, "owc_coupling_layers.h5");
  const std::string gauge = "[[gauge]]\nname = \"paddle_force\"\nkind = \"force\"\nwall = \"paddle\"\n";
  for (const std::string mode : {"flux_piston", "profile"}) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("owc_layers_" + mode);
    std::filesystem::remove_all(dir);
    RunOptions opt{dir, 2};
    opt.max_steps = 1500;
    const std::string scene = coupled_scene(file, 10, 30, "coupling_mode = \"" + mode + "\"\nramp_periods = 0.25\n" +
                                            "[output]\ngauge_interval = 0.02\n" + gauge);
    Simulation sim(parse_scene(scene, mode + ".toml"), opt);
    sim.run();
    const auto& series = sim.gauges().series();
    const auto force = std::find_if(series.begin(), series.end(), [](auto& g) { return g.spec.name == "paddle_force"; });
    const auto paddle = std::find_if(series.begin(), series.end(), [](auto& g) { return g.spec.kind == GaugeSpec::Kind::Paddle; });
    ASSERT_NE(force, series.end());
    ASSERT_NE(paddle, series.end());
    const std::size_t rows = mode == "profile" ? 28 : 1;  // the paddle's 14 m at dp = 0.5 m
    ASSERT_EQ(paddle->layer_bodies.size(), rows) << mode;
    ASSERT_GT(paddle->t.size(), 10u);
    ASSERT_EQ(paddle->layer_force.size(), rows * paddle->t.size()) << mode;
    ASSERT_EQ(paddle->layer_velocity.size(), rows * paddle->t.size()) << mode;
    ASSERT_EQ(force->t, paddle->t);
    double dry = 0, spread = 0;
    for (std::size_t k = 0; k < paddle->t.size(); ++k) {
      double sum = 0;
      for (std::size_t l = 0; l < rows; ++l) sum += paddle->layer_force[k * rows + l];
      EXPECT_NEAR(sum, force->value[k], 1e-4 * std::abs(force->value[k]) + 1.0) << mode << " t = " << paddle->t[k];
      if (rows > 1) {
        dry = std::max(dry, std::abs(paddle->layer_force[k * rows + rows - 1]));  // the top row, 4 m above the water
        spread = std::max(spread, std::abs(paddle->layer_velocity[k * rows + 19] - paddle->layer_velocity[k * rows + 1]));
      }
    }
    EXPECT_LT(std::abs(force->value.back()), 1e6);
    EXPECT_GT(std::abs(force->value.back()), 1e5) << "the hydrostatic thrust on the paddle is 0.5 rho g h^2 = 490 kN/m";
    if (rows > 1) {
      EXPECT_EQ(dry, 0.0);
      EXPECT_GT(spread, 0.05) << "the rows below the surface and at the bed should follow different u(z)";
    }
    std::filesystem::remove_all(dir);
  }
}

// A mean current in the far field (Stokes drift, return flow, the set-up a ramped front carries) is not a
// wave: a paddle that followed it would walk away. In both modes the paddle keeps the wave (amplitude within
// 1 %, phase within 0.5 degrees: the centred one-period mean shifts nothing) and drops a current that starts
// as a step at t = 10 s, without the net displacement a one-sided running mean would leave (current x tau,
// 0.6 m here).
TEST(CouplingInflow, CoupledPaddlesDropTheMeanCurrentWithoutShiftOrDisplacement) {
  LinearWave wave;
  wave.current = 0.05;
  wave.current_from = 10;
  const std::string file = write_file(wave, 200, "owc_coupling_current.h5");
  for (const auto mode : {PistonSpec::CouplingMode::FluxPiston, PistonSpec::CouplingMode::Profile}) {
    PistonSpec s = coupled(file, mode, true);
    s.layer_z = 5;
    s.drift_fraction = 1e6;  // drift correction off: the signal's own mean removal must do it
    PistonWavemaker p(s);
    const double dt = 2e-3, T = wave.T;
    double t = 0, mean = 0, c = 0, sn = 0, x_mean = 0;
    const int n = static_cast<int>(T / dt);
    for (int i = 0; i < 40 * n; ++i, t += dt) {
      p.begin_step(t, dt, NAN);
      if (i >= 39 * n) {
        mean += p.velocity() / n;
        x_mean += p.position_at(t) / n;
        c += p.velocity() * std::cos(wave.w() * t) * 2.0 / n;
        sn += p.velocity() * std::sin(wave.w() * t) * 2.0 / n;
      }
    }
    const bool flux = mode == PistonSpec::CouplingMode::FluxPiston;
    // Flux piston: the depth-mean velocity times kh/m1 is the Biesel piston's velocity amplitude.
    const double amp = flux ? wave.a * wave.w() / wave.k() / wave.h * p.transfer()
                            : wave.u(0, 5) - wave.mean_flow(0);
    EXPECT_LT(std::abs(mean), 0.02 * wave.current) << flux;
    EXPECT_NEAR(std::hypot(c, sn), amp, 0.01 * amp) << flux;
    EXPECT_NEAR(std::atan2(sn, c) * 180 / M_PI, 0.0, 0.5) << flux;  // the wave's u is cos(wt)
    EXPECT_LT(std::abs(x_mean), 0.01 * wave.current * T) << flux;
  }
}

// Found by tests/test_scene_fuzz.py: a coupling file with a wave period of 0 or a NaN depth passed the
// reader and showed up as a sound-speed error; a string where a number goes printed HDF5's error stack.
TEST(CouplingInflow, DamagedFilesAreOneClearError) {
  const std::string file = write_file(LinearWave{}, 40, "owc_coupling_fuzz.h5");
  auto message = [](const std::string& path) {
    try { CouplingInflow::load(path); } catch (const IoError& e) { return std::string(e.what()); }
    return std::string("no error");
  };
  const std::string bad = (std::filesystem::temp_directory_path() / "owc_coupling_fuzz_bad.h5").string();
  auto with = [&](auto&& change) {
    std::filesystem::copy_file(file, bad, std::filesystem::copy_options::overwrite_existing);
    {
      const hid_t id = H5Fopen(bad.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      change(id);
      H5Fclose(id);
    }
    return message(bad);
  };
  const std::string period = with([](hid_t id) {
    const double zero = 0;
    const hid_t a = H5Aopen(id, "wave_period", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &zero);
    H5Aclose(a);
  });
  EXPECT_NE(period.find("attribute wave_period = 0; valid: a finite number > 0"), std::string::npos) << period;
  const std::string text = with([](hid_t id) {
    H5Adelete(id, "depth");
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 3);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(id, "depth", type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, "ten");
    H5Aclose(a); H5Sclose(space); H5Tclose(type);
  });
  EXPECT_NE(text.find("attribute depth is a string (or several values), expected one number"), std::string::npos) << text;
}
