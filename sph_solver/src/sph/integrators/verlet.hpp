#pragma once
// Verlet scheme of SPHysics / DualSPHysics (Monaghan 1989 leap-frog in two-level form), one force
// evaluation per step:  x^{n+1} = x^n + dt v^n + dt^2/2 a^n,  v^{n+1} = v^{n-1} + 2 dt a^n,
// rho^{n+1} = rho^{n-1} + 2 dt D^n; every N-th step an Euler step (v^{n+1} = v^n + dt a^n) decouples
// the odd and even levels.
#include "sph/integrators/integrator.hpp"

namespace sph {

class Verlet final : public Integrator {
 public:
  explicit Verlet(int euler_every) : euler_every_(euler_every) {}
  const char* name() const override { return "verlet"; }

  void step(State& s, double dt) override {
    ParticleStore& p = s.p;
    const Derivatives& d = s.d;
    const bool euler = (s.step + 1) % euler_every_ == 0;
    const real two_dt = static_cast<real>(euler ? dt : 2 * dt);
    const bool advect = !d.advect_x.empty();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < p.size(); ++i) {
      const real rho_base = euler ? p.rho[i] : p.rho0[i];
      p.rho0[i] = p.rho[i];
      p.rho[i] = rho_base + two_dt * d.drho[i];
      if (p.kind[i] != Kind::Fluid) continue;
      const real ux = p.vx[i] + (advect ? d.advect_x[i] : 0), uz = p.vz[i] + (advect ? d.advect_z[i] : 0);
      p.x[i] += dt * ux + 0.5 * dt * dt * d.ax[i];
      p.z[i] += dt * uz + 0.5 * dt * dt * d.az[i];
      const real vx_base = euler ? p.vx[i] : p.vx0[i], vz_base = euler ? p.vz[i] : p.vz0[i];
      p.vx0[i] = p.vx[i];
      p.vz0[i] = p.vz[i];
      p.vx[i] = vx_base + two_dt * d.ax[i];
      p.vz[i] = vz_base + two_dt * d.az[i];
    }
    s.clamp_boundary_density();
    s.place_bodies(s.t + dt);
    s.evaluate();
  }

 private:
  int euler_every_;
};

}  // namespace sph
