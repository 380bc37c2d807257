#include "sph/boundaries/piston_wavemaker.hpp"

#include "sph/boundaries/piston_second_order_schaffer1996.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>

namespace sph {

namespace {
constexpr double kPiD = 3.141592653589793;
// Quality factor of the notches at n w and w/n: each pair's phases at w are -+atan(n/(Q(n^2 - 1))), its gain
// there 1/(1 + (n/(Q(n^2 - 1)))^2), divided out. Q = 2: group delay 0.16 T at w for the 2w pair; gain 1.11
// far from the notches, which the loop's gain margin takes (Q = 1, 1.44 there, made the unit test's loop,
// whose plant does not fall with frequency, unstable).
constexpr double kNotchQ = 2;
}

double wavenumber(double omega, double depth, double g) {
  const double k0h = omega * omega * depth / g;
  double kh = k0h / std::pow(1 - std::exp(-std::pow(k0h, 1.2475)), 1 / 2.4950);  // Guo (2002)
  for (int i = 0; i < 50; ++i) {
    const double f = kh * std::tanh(kh) - k0h;
    const double df = std::tanh(kh) + kh / (std::cosh(kh) * std::cosh(kh));
    const double step = f / df;
    kh -= step;
    if (std::abs(step) < 1e-14 * kh) break;
  }
  return kh / depth;
}

double evanescent_root(int n, double omega, double depth, double g) {
  const double a = omega * omega * depth / g;
  // -q tan q falls from +inf to 0 over ((n - 1/2) pi, n pi): one root, by bisection.
  double lo = (n - 0.5) * kPiD, hi = n * kPiD;
  for (int i = 0; i < 60; ++i) {
    const double q = 0.5 * (lo + hi);
    if (-q * std::tan(q) > a)
      lo = q;
    else
      hi = q;
  }
  return 0.5 * (lo + hi);
}

double piston_evanescent_gain(double omega, double depth, double x, double g) {
  double sum = 0;
  // m_n falls like 2 (w^2 h/g)^2/(n pi)^3 and exp(-k_n x) like exp(-n pi x/h): 400 modes leave about 1e-6 of
  // the sum at x = 0 (T = 4 s, h = 10 m), far less at a gauge d > 0.
  for (int n = 1; n <= 400; ++n) {
    const double q = evanescent_root(n, omega, depth, g), term = 4 * std::sin(q) * std::sin(q) / (2 * q + std::sin(2 * q));
    const double mode = term * std::exp(-q * x / depth);
    sum += mode;
    if (mode < 1e-12 * sum) break;
  }
  return sum;
}

PistonWavemaker::PistonWavemaker(PistonSpec spec) : spec_(std::move(spec)) {
  if (spec_.period > 0 && spec_.depth > 0) {
    omega_ = 2 * kPiD / spec_.period;
    k_ = sph::wavenumber(omega_, spec_.depth, spec_.gravity);
    const double kh = k_ * spec_.depth;
    m1_ = 2 * (std::cosh(2 * kh) - 1) / (std::sinh(2 * kh) + 2 * kh);
    stroke_ = spec_.height / m1_;
    if (spec_.theory == PistonSpec::Theory::Coupled && spec_.coupling_mode == PistonSpec::CouplingMode::FluxPiston &&
        spec_.transfer_correction)
      transfer_ = kh / m1_;
    if (spec_.theory == PistonSpec::Theory::Madsen) {
      const double s = std::sinh(kh);
      second_ = spec_.height * spec_.height / (32 * spec_.depth) * (3 * std::cosh(kh) / (s * s * s) - 2 / m1_);
    }
    if (spec_.theory == PistonSpec::Theory::Schaffer1996) {
      const SuperharmonicStroke x2 = schaffer1996_piston_superharmonic(omega_, spec_.depth, spec_.gravity);
      second_ = x2.per_a2 * 0.25 * spec_.height * spec_.height;
      second_phase_ = x2.phase;
    }
    if (spec_.theory == PistonSpec::Theory::Coupled && spec_.coupling && spec_.coupling->t_end() > 0)
      tabulate_coupled_means();
    // A layered paddle follows the far field's own profile: it makes no evanescent near field.
    if (spec_.absorption != PistonSpec::Absorption::None && !spec_.layered()) {
      evanescent_ = piston_evanescent_gain(omega_, spec_.depth, spec_.gauge_distance, spec_.gravity);
      if (second_ != 0)
        evanescent2_ = piston_evanescent_gain(2 * omega_, spec_.depth, spec_.gauge_distance, spec_.gravity);
    }
    set_absorption_gain();
  }
}

// The band-pass of begin_step (a T/40 low-pass, then minus the trend, 2 m1 - m2 of two running means over
// 2T) at w is H = (1 - E)^2 / (1 + i w T/40), E = 1/(1 + i w 2T). The linear absorber wants C = (w/m1) /
// (e^{ikd} + i E(d)/m1) overall; a first-order low-pass 1/(1 + i w tau) = cos(lag) e^{-i lag} makes the rest.
void PistonWavemaker::set_absorption_gain() {
  if (spec_.absorption == PistonSpec::Absorption::LongWave) absorption_gain_ = std::sqrt(spec_.gravity / spec_.depth);
  if (spec_.absorption != PistonSpec::Absorption::Linear || m1_ <= 0) return;
  using C = std::complex<double>;
  const C i(0, 1);
  const double T = spec_.period, kd = k_ * spec_.gauge_distance;
  const C e = 1.0 / (1.0 + i * omega_ * 2.0 * T), band = (1.0 - e) * (1.0 - e) / (1.0 + i * omega_ * T / 40.0);
  const C wanted = omega_ / m1_ / (std::exp(i * kd) + i * evanescent_ / m1_), rest = wanted / band;
  const double lag = -std::arg(rest);  // >= 0: the gauge reads the reflected wave before the paddle meets it
  absorption_lag_ = std::tan(lag) / omega_;
  absorption_gain_ = std::abs(rest) / std::cos(lag);
}

double PistonWavemaker::ramp(double t) const {
  const double tr = spec_.ramp_periods * spec_.period;
  if (tr <= 0 || t >= tr) return 1;
  return t <= 0 ? 0 : 0.5 * (1 - std::cos(kPiD * t / tr));
}

double PistonWavemaker::ramp_rate(double t) const {
  const double tr = spec_.ramp_periods * spec_.period;
  if (tr <= 0 || t >= tr || t <= 0) return 0;
  return 0.5 * kPiD / tr * std::sin(kPiD * t / tr);
}

double PistonWavemaker::series_value(double t) const {
  const auto& ts = spec_.series_t;
  const auto& vs = spec_.series_v;
  if (ts.empty()) return 0;
  if (t <= ts.front()) return vs.front();
  if (t >= ts.back()) return vs.back();
  const auto it = std::upper_bound(ts.begin(), ts.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - ts.begin());
  const double w = (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
  return vs[i - 1] + w * (vs[i] - vs[i - 1]);
}

double PistonWavemaker::coupled_signal(double t) const {
  const CouplingInflow& c = *spec_.coupling;
  if (spec_.coupling_mode == PistonSpec::CouplingMode::Profile) return spec_.signal_gain * c.u(t, spec_.layer_z);
  return spec_.signal_gain * transfer_ * c.flux(t) / (c.meta().depth + c.eta(t));
}

double PistonWavemaker::coupled_velocity(double t) const { return coupled_signal(t) - table_value(velocity_mean_, t); }

void PistonWavemaker::tabulate_coupled_means() {
  // Fine steps of the far field's interpolant (a quarter of its sample interval) and the trapezoidal
  // integral from t = 0; before t = 0 the far field is at rest, so the window's part there adds nothing.
  const CouplingInflow& c = *spec_.coupling;
  const double period = spec_.period, end = c.t_end();
  const std::size_t n = static_cast<std::size_t>(std::ceil(end / (0.25 * c.meta().sample_interval))) + 1;
  table_step_ = end / static_cast<double>(n - 1);
  auto centred_mean = [&](auto&& signal) {
    std::vector<double> integral(n, 0.0), mean(n, 0.0);
    double prev = signal(0.0);
    for (std::size_t i = 1; i < n; ++i) {
      const double v = signal(table_step_ * static_cast<double>(i));
      integral[i] = integral[i - 1] + 0.5 * (prev + v) * table_step_;
      prev = v;
    }
    for (std::size_t i = 0; i < n; ++i) {
      // table_value clamps: the integral is 0 before t = 0. Near the file's end the window is cut there
      // (the last half period's mean is one-sided).
      const double t = table_step_ * static_cast<double>(i), lo = t - 0.5 * period, hi = std::min(t + 0.5 * period, end);
      mean[i] = (table_value(integral, hi) - table_value(integral, lo)) / (hi - lo);
    }
    return mean;
  };
  velocity_mean_ = centred_mean([&](double t) { return coupled_signal(t); });
  eta_mean_ = centred_mean([&](double t) { return c.eta(t); });
}

double PistonWavemaker::table_value(const std::vector<double>& table, double t) const {
  if (table.empty()) return 0;
  const double f = std::clamp(t / table_step_, 0.0, static_cast<double>(table.size() - 1));
  const std::size_t i = std::min(static_cast<std::size_t>(f), table.size() - 2);
  return table[i] + (f - static_cast<double>(i)) * (table[i + 1] - table[i]);
}

double PistonWavemaker::target_position(double t) const {
  if (spec_.theory == PistonSpec::Theory::Coupled) {
    // Trapezoidal integral of the velocity at the far field's sample interval.
    const double step = spec_.coupling->meta().sample_interval;
    double x = 0, prev = 0;
    for (double a = 0; a < t; a += step) {
      const double b = std::min(a + step, t), v = target_velocity(b);
      x += 0.5 * (prev + v) * (b - a);
      prev = v;
    }
    return x;
  }
  if (spec_.theory == PistonSpec::Theory::Series) {
    if (!spec_.series_is_velocity) return series_value(t);
    // Trapezoidal integral of the velocity series up to t.
    const auto& ts = spec_.series_t;
    double x = 0;
    for (std::size_t i = 1; i < ts.size() && ts[i - 1] < t; ++i) {
      const double t1 = std::min(ts[i], t);
      x += 0.5 * (spec_.series_v[i - 1] + series_value(t1)) * (t1 - ts[i - 1]);
    }
    return x;
  }
  return ramp(t) * (0.5 * stroke_ * std::sin(omega_ * t + spec_.phase) + second_harmonic(t));
}

double PistonWavemaker::second_harmonic(double t) const {
  return second_ * std::sin(2 * (omega_ * t + spec_.phase) + second_phase_);
}

double PistonWavemaker::target_velocity(double t) const {
  if (spec_.theory == PistonSpec::Theory::Coupled) return ramp(t) * coupled_velocity(t);
  if (spec_.theory == PistonSpec::Theory::Series) {
    if (spec_.series_is_velocity) return series_value(t);
    const double e = 1e-4;
    return (series_value(t + e) - series_value(t - e)) / (2 * e);
  }
  const double a = omega_ * t + spec_.phase;
  const double x = 0.5 * stroke_ * std::sin(a) + second_harmonic(t);
  const double v = omega_ * (0.5 * stroke_ * std::cos(a) + 2 * second_ * std::cos(2 * a + second_phase_));
  return ramp(t) * v + ramp_rate(t) * x;
}

double PistonWavemaker::target_elevation(double t, double x) const {
  if (spec_.theory == PistonSpec::Theory::Coupled) {
    // The far-field wave at x in front of the section: eta(x_c) delayed by the travel time x/c. Exact for
    // a regular wave and its bound harmonics, which travel at the primary wave's phase speed.
    const double c = omega_ / k_, at = t - x / c;
    return ramp(t) * (spec_.coupling->eta(at) - table_value(eta_mean_, at));
  }
  if (spec_.theory == PistonSpec::Theory::Series || omega_ == 0) return 0;  // no theory for a user signal
  // The generated wave is in phase with the paddle velocity at the paddle: eta = H/2 cos(wt + phase - kx),
  // with its Stokes bound harmonic whatever the paddle's theory: the water makes it, not the paddle, and an
  // absorption that read it as a wave to cancel would send out a free one (Biesel, long-wave absorption,
  // dp = 0.4 m: free 0.72 of the bound harmonic when only Madsen's target had it, 0.25 now, 0.52 unabsorbed).
  const double a = omega_ * t + spec_.phase - k_ * x, kh = k_ * spec_.depth, s = std::sinh(kh);
  const double eta = 0.5 * spec_.height * std::cos(a) +
                     spec_.height * spec_.height * k_ / 16 * std::cosh(kh) * (2 + std::cosh(2 * kh)) / (s * s * s) *
                         std::cos(2 * a);
  return ramp(t) * eta;
}

void PistonWavemaker::begin_step(double t, double dt, double eta_measured, double extra) {
  x_ = position_at(t);
  t_ = t;
  double u = 0.5 * (target_velocity(t) + target_velocity(t + dt));
  const double target_x = target_x_;
  target_x_ += u * dt;
  const double tau = spec_.drift_periods * std::max(spec_.period, 1e-9);
  correction_ = 0;
  if (spec_.absorption != PistonSpec::Absorption::None && std::isfinite(eta_measured)) {
    // The gauge moves with the paddle: its distance from the paddle's mean position changes with x_. It
    // also reads the paddle's own evanescent near field, which is no wave to absorb: that of its 2w stroke
    // is far larger than the stroke's share of the progressive wave (Schaffer's 33 mm at T = 7 s, h = 10 m
    // make 0.022 m at the gauge 1.36 m out, and the free wave it cancels is 0.05 m).
    const double x2 = ramp(t) * second_harmonic(t);
    const double error = target_elevation(t, spec_.gauge_distance + x_) + evanescent_ * (target_x - x2) +
                         evanescent2_ * x2 - eta_measured;
    const double period = std::max(spec_.period, 1e-9), a = std::min(1.0, dt / (2 * period));
    error_lp_ += (error - error_lp_) * std::min(1.0, dt * 40 / period);
    error_mean_ += (error_lp_ - error_mean_) * a;
    error_mean2_ += (error_mean_ - error_mean2_) * a;
    const double band = error_lp_ - (2 * error_mean_ - error_mean2_);
    const double passed = spec_.absorb_harmonics ? band : first_harmonic_only(band, dt);
    error_lag_ = absorption_lag_ > 0 ? error_lag_ + (passed - error_lag_) * std::min(1.0, dt / absorption_lag_) : passed;
    correction_ = absorption_gain_ * error_lag_;
    u += correction_;
  }
  // Drift correction: a running mean over drift_periods; beyond drift_fraction of the stroke it is pulled
  // back on the same time scale, switched on smoothly between one and two times that fraction.
  mean_ += (x_ - mean_) * std::min(1.0, dt / tau);
  const double limit = spec_.drift_fraction * std::max(stroke_, 1e-12);
  const double over = std::clamp((std::abs(mean_) - limit) / limit, 0.0, 1.0);
  drift_ = -over * over * (3 - 2 * over) * mean_ / tau;
  u += drift_ + extra;
  if (spec_.max_acceleration > 0) u = std::clamp(u, u_ - spec_.max_acceleration * dt, u_ + spec_.max_acceleration * dt);
  u_ = u;
}

// Each notch is 1 - b s/(s^2 + b s + w0^2), b = w0/Q: the input less a resonator's output b p', p'' + b p' +
// w0^2 p = input, stepped semi-implicitly (its zeros stay on the unit circle, the notch's frequency shifted by
// (w0 dt)^2/24: 1e-7 at 2w, T = 7 s, dt = 1e-3 s).
double PistonWavemaker::first_harmonic_only(double band, double dt) {
  double y = band, gain = 1;
  double* state = notch_;  // each notch's resonator position and rate, in the order they are applied
  for (int n = 2; n < 2 + kNotchedHarmonics; ++n) {
    const double a = n / (kNotchQ * (n * n - 1));
    gain *= 1 + a * a;
    for (const double w0 : {n * omega_, omega_ / n}) {
      double& p = *state++;
      double& v = *state++;
      const double b = w0 / kNotchQ;
      v = (v + dt * (y - w0 * w0 * p)) / (1 + b * dt);
      p += dt * v;
      y -= b * v;
    }
  }
  return gain * y;
}

void PistonWavemaker::restore(const State& s) {
  t_ = s.t; x_ = s.x; u_ = s.u; mean_ = s.mean; correction_ = s.correction; drift_ = s.drift;
  error_mean_ = s.error_mean;
  error_lp_ = s.error_lp;
  error_mean2_ = s.error_mean2;
  target_x_ = s.target_x;
  error_lag_ = s.error_lag;
  std::copy(std::begin(s.notch), std::end(s.notch), notch_);
}

double PistonWavemaker::ursell() const {
  if (k_ <= 0) return 0;
  const double L = 2 * kPiD / k_;
  return spec_.height * L * L / std::pow(spec_.depth, 3);
}

double PistonWavemaker::breaking_steepness() const {
  if (spec_.theory == PistonSpec::Theory::Series || spec_.theory == PistonSpec::Theory::Coupled || k_ <= 0) return 0;
  return 0.142 * std::tanh(k_ * spec_.depth);
}

std::vector<std::string> PistonWavemaker::warnings() const {
  std::vector<std::string> w;
  // No theory for a user signal; a coupled paddle follows the far field, whose wave its own stage checks.
  if (spec_.theory == PistonSpec::Theory::Series || spec_.theory == PistonSpec::Theory::Coupled || k_ <= 0) return w;
  std::ostringstream s;
  if ((spec_.theory == PistonSpec::Theory::Madsen || spec_.theory == PistonSpec::Theory::Schaffer1996) && ursell() > 26.3) {
    s << "Ursell number H L^2/h^3 = " << ursell() << " exceeds 26.3 (8 pi^2/3): second-order Stokes theory is outside its range";
    w.push_back(s.str());
    s.str("");
  }
  const double L = 2 * kPiD / k_;
  const double miche = breaking_steepness();
  if (spec_.height / L > 0.8 * miche) {
    s << "steepness H/L = " << spec_.height / L << " is above 80 % of the breaking limit " << miche << " (Miche 1944)";
    w.push_back(s.str());
  }
  return w;
}

}  // namespace sph
