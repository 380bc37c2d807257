#pragma once
// Symplectic position-Verlet scheme (Leimkuhler et al. 1996) as used in DualSPHysics, second order,
// two force evaluations per step. Predictor to the half step, forces there, then
//   v^{n+1} = v^n + dt a^{n+1/2},  x^{n+1} = x^n + dt (v^{n+1} + v^n)/2,
//   rho^{n+1} = rho^n (2 - eps)/(2 + eps),  eps = -(D^{n+1/2}/rho^{n+1/2}) dt.
#include "sph/integrators/integrator.hpp"

namespace sph {

class Symplectic final : public Integrator {
 public:
  const char* name() const override { return "symplectic"; }

  void step(State& s, double dt) override {
    ParticleStore& p = s.p;
    const real half = static_cast<real>(0.5 * dt);
    {
      const Derivatives& d = s.d;
      const bool advect = !d.advect_x.empty();
#pragma omp parallel for schedule(static)
      for (std::size_t i = 0; i < p.size(); ++i) {
        p.rho0[i] = p.rho[i];
        p.rho[i] += half * d.drho[i];
        p.x0[i] = p.x[i];
        p.z0[i] = p.z[i];
        p.vx0[i] = p.vx[i];
        p.vz0[i] = p.vz[i];
        if (p.kind[i] != Kind::Fluid) continue;
        p.x[i] += half * (p.vx[i] + (advect ? d.advect_x[i] : 0));
        p.z[i] += half * (p.vz[i] + (advect ? d.advect_z[i] : 0));
        p.vx[i] += half * d.ax[i];
        p.vz[i] += half * d.az[i];
      }
    }
    s.clamp_boundary_density();
    s.place_bodies(s.t + 0.5 * dt);
    s.evaluate();
    {
      const Derivatives& d = s.d;
      const bool advect = !d.advect_x.empty();
      const real rdt = static_cast<real>(dt);
#pragma omp parallel for schedule(static)
      for (std::size_t i = 0; i < p.size(); ++i) {
        const real eps = -(d.drho[i] / p.rho[i]) * rdt;
        p.rho[i] = p.rho0[i] * (2 - eps) / (2 + eps);
        if (p.kind[i] != Kind::Fluid) continue;
        p.vx[i] = p.vx0[i] + rdt * d.ax[i];
        p.vz[i] = p.vz0[i] + rdt * d.az[i];
        p.x[i] = p.x0[i] + dt * 0.5 * (p.vx[i] + p.vx0[i] + (advect ? 2 * d.advect_x[i] : 0));
        p.z[i] = p.z0[i] + dt * 0.5 * (p.vz[i] + p.vz0[i] + (advect ? 2 * d.advect_z[i] : 0));
      }
    }
    s.clamp_boundary_density();
    s.place_bodies(s.t + dt);
    s.evaluate();
  }
};

}  // namespace sph
