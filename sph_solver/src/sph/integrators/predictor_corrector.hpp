#pragma once
// Predictor-corrector scheme of Monaghan (1989) as in SPHysics: half-step predictor, forces there,
// half-step corrector from the start of the step, then phi^{n+1} = 2 phi^{n+1/2} - phi^n.
#include "sph/integrators/integrator.hpp"

namespace sph {

class PredictorCorrector final : public Integrator {
 public:
  const char* name() const override { return "predictor_corrector"; }

  void step(State& s, double dt) override {
    ParticleStore& p = s.p;
    const real half = static_cast<real>(0.5 * dt);
    auto half_step = [&](bool first) {
      const Derivatives& d = s.d;
      const bool advect = !d.advect_x.empty();
#pragma omp parallel for schedule(static)
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (first) {
          p.rho0[i] = p.rho[i];
          p.x0[i] = p.x[i]; p.z0[i] = p.z[i];
          p.vx0[i] = p.vx[i]; p.vz0[i] = p.vz[i];
        }
        p.rho[i] = p.rho0[i] + half * d.drho[i];
        if (p.kind[i] != Kind::Fluid) continue;
        p.vx[i] = p.vx0[i] + half * d.ax[i];
        p.vz[i] = p.vz0[i] + half * d.az[i];
        const real ux = (first ? p.vx0[i] : p.vx[i]) + (advect ? d.advect_x[i] : 0);
        const real uz = (first ? p.vz0[i] : p.vz[i]) + (advect ? d.advect_z[i] : 0);
        p.x[i] = p.x0[i] + half * ux;
        p.z[i] = p.z0[i] + half * uz;
      }
    };
    half_step(true);
    s.clamp_boundary_density();
    s.place_bodies(s.t + 0.5 * dt);
    s.evaluate();
    half_step(false);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.rho[i] = 2 * p.rho[i] - p.rho0[i];
      if (p.kind[i] != Kind::Fluid) continue;
      p.vx[i] = 2 * p.vx[i] - p.vx0[i];
      p.vz[i] = 2 * p.vz[i] - p.vz0[i];
      p.x[i] = 2 * p.x[i] - p.x0[i];
      p.z[i] = 2 * p.z[i] - p.z0[i];
    }
    s.clamp_boundary_density();
    s.place_bodies(s.t + dt);
    s.evaluate();
  }
};

}  // namespace sph
