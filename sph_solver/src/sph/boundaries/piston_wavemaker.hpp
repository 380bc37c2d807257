#pragma once
// Piston wave-maker of the numerical flume:
//  - Biesel (1951) first-order transfer function: stroke S = H/m1, m1 = 2(cosh 2kh - 1)/(sinh 2kh + 2kh),
//    X(t) = S/2 sin(wt + phase);
//  - Madsen (1971) second-order correction that suppresses the free second harmonic:
//    X2(t) = H^2/(32 h) (3 cosh kh / sinh^3 kh - 2/m1) sin(2wt + 2 phase), a long-wave result;
//  - Schaffer (1996) second-order correction, the full theory (piston_second_order_schaffer1996.hpp);
//  - a paddle signal read from a time series (position or velocity);
//  - the far field through the one-way coupling (DESIGN.md section 5): mode flux_piston moves the paddle with
//    U_p = Q(t)/(h + eta(t)) times the linear transfer correction kh/m1(kh) (a depth-uniform paddle driven by
//    the depth-mean velocity under-generates by 1 - m1/kh: 27 % at T = 4 s, h = 10 m); mode profile makes
//    each paddle layer a wave-maker of its own, moving with the far field's u(z_layer, t). In both modes the
//    signal's slow part, its mean over one period centred on t, is removed: the far field's mean current
//    (Stokes drift, return flow, the set-up the ramped front carries; the mean of Q/(h + eta) at a fixed
//    section is -0.015 m/s at T = 7 s, H = 2 m) is not a wave, and a periodic paddle in the closed SPH flume
//    has zero mean velocity, so a paddle following it walks away. The far field is known for the whole run,
//    so the mean is taken over the whole period around t, which passes the wave and its harmonics with gain 1
//    and no phase shift and leaves no net displacement after a step in the mean (a one-sided running mean
//    over tau leaves u_step tau). The absorption target has its level's centred mean removed likewise;
//  - active absorption (Schaffer & Klopman 2000 in its long-wave form, as in SPHyCE/Didier et al. 2016):
//    u_corr = G (eta_target - eta_measured) at a gauge moving with the paddle, G = sqrt(g/h); or the exact
//    linear absorber at the wave frequency for a gauge at a distance d (absorption = "linear"): the gauge
//    reads the reflected wave kd ahead of its arrival at the paddle, the wave the paddle sends back kd behind
//    it, and the correction's own evanescent field E(d) X_c; at d = 4h = 3.4 m (dp = 0.5 m, T = 7 s) the gain
//    w/m1 alone re-reflects 0.19 of the wave (linear theory), sqrt(g/h) 0.20. Solving the loop for zero
//    re-reflection at w gives u_corr = C eta_error with C = (w/m1)/(e^{ikd} + i E/m1): the gain w/m1/cos kd
//    and a lag of atan((sin kd + E/m1)/cos kd), made by one more first-order low-pass (its time constant
//    tan(lag)/w), the band-pass's own gain and phase at w divided out. A piston's own near field is part
//    of what the gauge reads: the evanescent modes of Havelock's (1929) solution,
//    eta_ev = X(t) sum_n m_n exp(-k_n d) at a distance d from the face, in phase with the paddle displacement X (0.25 of the progressive wave at
//    d = 1.36 m, T = 4 s, h = 10 m; 0.04 at T = 7 s). It is added to the target, so that the absorption
//    answers the progressive wave alone: read as an excess, it fed back a quadrature velocity that made the
//    paddle lag its target by 7.5 degrees at T = 4 s (linear theory; 6.9 measured in SPH). A second-order
//    stroke X2 has its own, E(2w, d) X2 (0.67 X2 at d = 1.36 m, T = 7 s), added likewise. X is the target
//    displacement, not the paddle's own: the gain holds at the wave frequency only (it vanishes for slow
//    motion), and on the paddle's slow motion it would feed back positively;
//    The gain acts on the error band-passed around the wave frequency. High-pass: minus its trend, tracked by
//    double exponential smoothing over 2T (2 m1 - m2 of two cascaded running means), which follows an offset
//    and a ramp without lag: a mean set-up or a slowly rising mean level at the gauge (measured in SPH wave
//    runs, and not water the paddle can absorb) would otherwise walk the paddle away, G T times its rate of
//    rise with a one-pole filter. Low-pass over T/40: the gauge at the paddle reads splashes step to step;
//    fed back at gain G they jerk the paddle, which splashes more. At the wave frequency the phase shifts
//    cancel (+9.1 and -9.0 degrees) and the gains cost 1.8 %. With absorb_harmonics = false the error
//    then passes notches at 2w and w/2, and at 3w and w/3 (Q = 2 each), whose phases at w cancel in pairs
//    (-+18.4 and -+10.6 degrees; gain 0.87 there, divided out) and whose group delay at w is 0.23 T: the
//    absorber answers the first harmonic only and leaves the paddle's 2w stroke to its second-order theory.
//    The gauge reads a 2w near field the target models only in part (the SPH surface there, the bound wave not
//    yet grown): fed back, it moved Schaffer's 33 mm 2w stroke 10.3 mm off at dp = 0.2 m (gauge 1.36 m out,
//    T = 7 s) and sent out a free 2w wave 0.24 of the bound one. The gauge's 3w (the target has none) moved
//    the paddle 7.9 mm at 3w, which with its first-order motion sends out a free 2w wave too: at dp = 0.4 m
//    free/bound 0.131 with the 2w notches alone, 0.105 with the 3w ones (paddle 3w 0.2 mm), 0.081 without
//    absorption. Two resonators at w (Q = 3) would pass w with zero phase too, but answer a reflected front two
//    periods late (re-reflection 0.13 in the coarse wall test; 0.022 with the notches, 0.034 absorbing all);
//  - drift correction pulling the paddle's running mean back to zero, and an acceleration limit.
// The paddle velocity is decided once per time step from the gauge reading at the start of the step.
#include <algorithm>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "sph/coupling/coupling_inflow.hpp"

namespace sph {

// Linear dispersion: k from w and h (Newton from the Guo 2002 explicit start).
double wavenumber(double omega, double depth, double g = 9.81);

// Havelock (1929): the elevation of a piston's evanescent modes at a distance x from its face per metre of
// paddle displacement, sum_n m_n exp(-k_n x) with w^2 = -g k_n tan(k_n h), m_n = 4 sin^2(k_n h)/(2 k_n h +
// sin 2 k_n h) (the progressive mode's m1 with cosh, sinh for cos, sin).
double piston_evanescent_gain(double omega, double depth, double x, double g = 9.81);

// The n-th evanescent root q_n in ((n - 1/2) pi, n pi) of w^2 h/g = -q tan q: the mode k_n = q_n/h decays as
// exp(-q_n x/h) away from the paddle.
double evanescent_root(int n, double omega, double depth, double g = 9.81);

struct PistonSpec {
  enum class Theory { Biesel, Madsen, Schaffer1996, Series, Coupled };
  enum class CouplingMode { FluxPiston, Profile };
  enum class Absorption { None, LongWave, Linear };
  Theory theory = Theory::Biesel;
  double height = 0, period = 0, depth = 0, phase = 0, ramp_periods = 2;
  double still_water_level = 0;       // z of the still-water surface
  Absorption absorption = Absorption::LongWave;
  bool absorb_harmonics = true;  // false: the absorption's feedback has notches at 2w and 3w
  double gauge_distance = 0;          // absorption gauge, in front of the paddle face (m)
  double drift_fraction = 0.05;       // of the stroke, before the drift correction acts
  double drift_periods = 3;           // time scale of the drift correction and its running mean, periods
  double max_acceleration = 0;        // m/s^2; 0 = no limit
  std::vector<double> series_t, series_v;  // Series: time and position or velocity
  bool series_is_velocity = false;
  std::shared_ptr<const CouplingInflow> coupling;  // Coupled: the far field at the paddle's rest position
  CouplingMode coupling_mode = CouplingMode::FluxPiston;
  bool transfer_correction = true;    // flux_piston: kh/m1 at the far field's wave period
  // Coupled: the far field's paddle signal (both modes) times this; the workflow's energy calibration sets it so
  // that the paddle puts the far field's energy flux into the water (1 = the signal as read)
  double signal_gain = 1;
  double layer_z = 0;                 // profile: this layer's height above the bed (m)
  double gravity = 9.81;
  // A profile paddle is one body per particle row, each layer a wave-maker of its own.
  bool layered() const { return theory == Theory::Coupled && coupling_mode == CouplingMode::Profile; }
};

class PistonWavemaker {
 public:
  // absorb_harmonics = false: notch pairs at n w and w/n for n = 2 .. 1 + kNotchedHarmonics, each notch a
  // resonator with its state and rate.
  static constexpr int kNotchedHarmonics = 2;
  static constexpr int kNotchValues = 4 * kNotchedHarmonics;

  explicit PistonWavemaker(PistonSpec spec);

  // Target (generation) signal, ramped: paddle position and velocity, and the free surface it makes at a
  // distance x in front of the paddle (linear + its second-order bound harmonic).
  double target_position(double t) const;
  double target_velocity(double t) const;
  double target_elevation(double t, double x) const;

  // Decides the paddle velocity over [t, t + dt] from the elevation measured at the absorption gauge
  // (relative to still water; NaN if the gauge is dry), then advances the position. The target part is the
  // mean of the target velocity at t and t + dt, so the position follows the trapezoidal rule of the target.
  // `extra` is a velocity added by the caller (the volume correction of a layered paddle).
  void begin_step(double t, double dt, double eta_measured, double extra = 0);
  double position_at(double t) const { return x_ + u_ * (t - t_); }
  double velocity() const { return u_; }

  double wavenumber() const { return k_; }
  double stroke() const { return stroke_; }
  double transfer() const { return transfer_; }
  double m1() const { return m1_; }
  // Elevation of the paddle's evanescent near field at the absorption gauge per metre of displacement, at
  // the wave frequency and (second-order theories) at twice it.
  double evanescent_gain() const { return evanescent_; }
  double evanescent_gain_2w() const { return evanescent2_; }
  double ursell() const;
  // Miche (1944) breaking limit H/L = 0.142 tanh(kh) of a regular wave; 0 for series or coupled paddles.
  double breaking_steepness() const;
  std::vector<std::string> warnings() const;
  const PistonSpec& spec() const { return spec_; }

  // State for checkpoints and logs.
  struct State {
    double t, x, u, mean, correction, drift, error_mean, error_lp, error_mean2, target_x, error_lag;
    double notch[kNotchValues];  // absorb_harmonics = false: each notch's resonator state and its rate
  };
  State state() const {
    State s{t_, x_, u_, mean_, correction_, drift_, error_mean_, error_lp_, error_mean2_, target_x_, error_lag_, {}};
    std::copy(std::begin(notch_), std::end(notch_), s.notch);
    return s;
  }
  void restore(const State& s);

 private:
  double ramp(double t) const;
  double ramp_rate(double t) const;
  double second_harmonic(double t) const;  // the 2w part of the target position, unramped
  double series_value(double t) const;
  PistonSpec spec_;
  double coupled_signal(double t) const;    // the far field's paddle velocity as read
  double coupled_velocity(double t) const;  // ... less its centred one-period mean
  void tabulate_coupled_means();
  double table_value(const std::vector<double>& table, double t) const;
  double omega_ = 0, k_ = 0, m1_ = 1, stroke_ = 0, second_ = 0, second_phase_ = 0, transfer_ = 1, evanescent_ = 0;
  double evanescent2_ = 0;  // the near field of the 2w stroke, at the gauge, per metre of it
  // Coupled: the centred one-period means of the raw velocity signal and of the far field's eta, sampled
  // every table_step_ from t = 0.
  std::vector<double> velocity_mean_, eta_mean_;
  double table_step_ = 0;
  void set_absorption_gain();
  // The absorption's gain on the band-passed error (m/s per m) and, for "linear", its lag's time constant (s).
  double absorption_gain_ = 0, absorption_lag_ = 0;
  double t_ = 0, x_ = 0, u_ = 0, mean_ = 0, correction_ = 0, drift_ = 0, error_mean_ = 0, error_lp_ = 0, error_mean2_ = 0;
  double error_lag_ = 0;
  double notch_[kNotchValues] = {};
  double first_harmonic_only(double band, double dt);  // the notches at n w and w/n (n = 2, 3), one step
  double target_x_ = 0;  // the target displacement, integrated step by step as the paddle's is
};

}  // namespace sph
