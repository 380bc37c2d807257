#include "sph/sim/state.hpp"

#include <algorithm>

#include "sph/gauges/gauges.hpp"

namespace sph {

namespace {
constexpr double kTwoPi = 6.283185307179586;

double ramp_factor(const MotionSpec& m, double t) {
  if (m.ramp <= 0 || t >= m.ramp) return 1;
  return t <= 0 ? 0 : 0.5 * (1 - std::cos(3.141592653589793 * t / m.ramp));
}
}  // namespace

double Body::displacement(double t) const {
  if (piston) return piston->position_at(t);
  if (motion.type != MotionSpec::Type::Sinusoidal) return 0;
  const double w = kTwoPi / motion.period;
  return ramp_factor(motion, t) * motion.amplitude * (std::sin(w * t + motion.phase) - std::sin(motion.phase));
}

double Body::velocity(double t) const {
  if (piston) return piston->velocity();
  if (motion.type != MotionSpec::Type::Sinusoidal) return 0;
  // Central difference of the displacement keeps position and velocity consistent through the ramp.
  const double e = 1e-6 * motion.period;
  return (displacement(t + e) - displacement(t - e)) / (2 * e);
}

void State::evaluate() {
  if (slabs) slabs->exchange(p, grid, lost);  // migration, cell sort and halo
  else grid.sort(p, lost);
  d.resize(p.size(), physics.xsph_eps > 0, physics.viscosity == ViscosityKind::LaminarSps);
  force(physics, grid, p, scratch, d);
  if (slabs) slabs->reduce_step_limits(p, d);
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

namespace sph {

void State::steer_wavemakers(double dt) {
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    Body& body = bodies[b];
    if (!body.piston) continue;
    const PistonSpec& ps = body.piston->spec();
    const double x_gauge = body.face_x + body.disp + ps.gauge_distance;
    const double eta = ps.absorption == PistonSpec::Absorption::None
                           ? NAN
                           : Gauges::surface_level_global(*this, x_gauge) - body.gauge_zero;
    body.piston->begin_step(t, dt, eta);
  }
}

void State::zero_wavemaker_gauges() {
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    Body& body = bodies[b];
    if (!body.piston) continue;
    const PistonSpec& ps = body.piston->spec();
    const double level = Gauges::surface_level_global(*this, body.face_x + body.disp + ps.gauge_distance);
    body.gauge_zero = std::isfinite(level) ? level : ps.still_water_level;
  }
}

void State::apply_damping(double dt) {
  for (const DampingSpec& zone : scene->damping) {
    const double lo = std::min(zone.x_start, zone.x_end), hi = std::max(zone.x_start, zone.x_end);
    const double len = zone.x_end - zone.x_start;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.kind[i] != Kind::Fluid || p.x[i] < lo || p.x[i] > hi) continue;
      const double xi = (p.x[i] - zone.x_start) / len;
      const real f = static_cast<real>(std::exp(-zone.strength * xi * xi * dt));
      p.vx[i] *= f;
      p.vz[i] *= f;
      p.vx0[i] *= f;  // the Verlet scheme's previous level, or it would undo the damping
      p.vz0[i] *= f;
    }
  }
}

}  // namespace sph
