#include "sph/integrators/integrator.hpp"

#include "sph/integrators/predictor_corrector.hpp"
#include "sph/integrators/symplectic.hpp"
#include "sph/integrators/verlet.hpp"

namespace sph {

std::unique_ptr<Integrator> make_integrator(IntegratorKind kind, int verlet_euler_every) {
  switch (kind) {
    case IntegratorKind::Verlet: return std::make_unique<Verlet>(verlet_euler_every);
    case IntegratorKind::PredictorCorrector: return std::make_unique<PredictorCorrector>();
    case IntegratorKind::Symplectic: break;
  }
  return std::make_unique<Symplectic>();
}

}  // namespace sph
