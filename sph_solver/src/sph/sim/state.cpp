#include "sph/sim/state.hpp"

#include <algorithm>
#include <chrono>

#include "sph/boundaries/wall_pressure_adami2012.hpp"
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
  d.resize(p.size(), physics.advects(), physics.viscosity == ViscosityKind::LaminarSps);
  if (physics.boundary == BoundaryKind::Adami2012) {
    body_accel.assign(bodies.size(), Vec2{});
    for (std::size_t b = 1; b < bodies.size(); ++b) {
      const Point& dir = bodies[b].motion.direction;
      body_accel[b] = {static_cast<real>(bodies[b].accel * dir.x), static_cast<real>(bodies[b].accel * dir.z)};
    }
    wall_pressure_adami2012(physics, grid, p, body_accel, scratch);
  }
  if (slabs) {
    d.acc_begin = owned_begin();
    d.acc_end = owned_end();
  }
  const auto t0 = std::chrono::steady_clock::now();
  force(physics, grid, p, scratch, d);
  pair_pass_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (slabs) slabs->reduce_step_limits(d);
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
    Body& body = bodies[b];
    if (!(time <= body.velocity_time)) {  // also the first placement (NaN)
      body.accel = std::isfinite(body.velocity_time) ? (vel[b] - body.velocity_last) / (time - body.velocity_time) : 0;
      body.velocity_last = vel[b];
      body.velocity_time = time;
    }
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
  // Gauges first, once per gauge body: the layers of a layered paddle share their surface layer's.
  std::vector<double> eta(bodies.size(), NAN);
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    const Body& body = bodies[b];
    if (!body.piston || body.gauge_body != b) continue;
    const PistonSpec& ps = body.piston->spec();
    if (ps.absorption != PistonSpec::Absorption::None)
      eta[b] = Gauges::surface_level_global(*this, body.face_x + body.disp + ps.gauge_distance) - body.gauge_zero;
  }
  // The layers of a layered paddle follow their own signals and drift corrections; nothing of that holds the
  // water volume their wet part displaces, which the upper layers (wet only under the crests) bias forwards.
  // A uniform velocity pulls that volume back to zero on the drift time scale, as a piston's own drift
  // correction does for its one body.
  std::vector<double> displaced(bodies.size(), 0.0);
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    const Body& body = bodies[b];
    if (!body.piston) continue;
    const PistonSpec& ps = body.piston->spec();
    if (!ps.layered()) continue;
    const double surface = ps.depth + (std::isfinite(eta[body.gauge_body]) ? eta[body.gauge_body] : 0.0);
    const double dz = scene->dp;
    const double wet = std::clamp((surface - (ps.layer_z - 0.5 * dz)) / dz, 0.0, 1.0);
    displaced[body.gauge_body] += wet * body.disp * dz;
  }
  std::vector<double> extra(bodies.size(), 0.0);
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    Body& body = bodies[b];
    if (!body.piston || body.gauge_body != b) continue;
    body.displaced = displaced[b];
    if (displaced[b] == 0.0) continue;
    const PistonSpec& ps = body.piston->spec();
    const double tau = ps.drift_periods * std::max(ps.period, 1e-9);
    body.displaced_mean += (displaced[b] - body.displaced_mean) * std::min(1.0, dt / tau);
    extra[b] = -body.displaced_mean / (ps.depth * tau);
  }
  for (std::size_t b = 1; b < bodies.size(); ++b)
    if (bodies[b].piston) bodies[b].piston->begin_step(t, dt, eta[bodies[b].gauge_body], extra[bodies[b].gauge_body]);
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
