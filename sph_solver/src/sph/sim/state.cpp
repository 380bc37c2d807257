#include "sph/sim/state.hpp"

#include <algorithm>

namespace sph {

namespace {
constexpr double kTwoPi = 6.283185307179586;

double ramp_factor(const MotionSpec& m, double t) {
  if (m.ramp <= 0 || t >= m.ramp) return 1;
  return t <= 0 ? 0 : 0.5 * (1 - std::cos(3.141592653589793 * t / m.ramp));
}
}  // namespace

double Body::displacement(double t) const {
  if (motion.type != MotionSpec::Type::Sinusoidal) return 0;
  const double w = kTwoPi / motion.period;
  return ramp_factor(motion, t) * motion.amplitude * (std::sin(w * t + motion.phase) - std::sin(motion.phase));
}

double Body::velocity(double t) const {
  if (motion.type != MotionSpec::Type::Sinusoidal) return 0;
  // Central difference of the displacement keeps position and velocity consistent through the ramp.
  const double e = 1e-6 * motion.period;
  return (displacement(t + e) - displacement(t - e)) / (2 * e);
}

void State::evaluate() {
  grid.sort(p, lost);
  d.resize(p.size(), physics.xsph_eps > 0, physics.viscosity == ViscosityKind::LaminarSps);
  force(physics, grid, p, scratch, d);
  if (physics.viscosity == ViscosityKind::LaminarSps) {
    p.tau_xx.swap(d.tau_xx);
    p.tau_xz.swap(d.tau_xz);
    p.tau_zz.swap(d.tau_zz);
  }
  ++evaluations;
}

void State::place_bodies(double time) {
  if (bodies.size() <= 1) return;
  std::vector<double> shift(bodies.size(), 0), vel(bodies.size(), 0);
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    const double target = bodies[b].displacement(time);
    shift[b] = target - bodies[b].disp;
    bodies[b].disp = target;
    vel[b] = bodies[b].velocity(time);
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] != Kind::Moving) continue;
    const Body& b = bodies[p.body[i]];
    p.x[i] += shift[p.body[i]] * b.motion.direction.x;
    p.z[i] += shift[p.body[i]] * b.motion.direction.z;
    p.vx[i] = static_cast<real>(vel[p.body[i]] * b.motion.direction.x);
    p.vz[i] = static_cast<real>(vel[p.body[i]] * b.motion.direction.z);
  }
}

void State::clamp_boundary_density() {
  const real rho0 = physics.eos.rho0;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.kind[i] != Kind::Fluid && p.rho[i] < rho0) p.rho[i] = rho0;
}

}  // namespace sph
