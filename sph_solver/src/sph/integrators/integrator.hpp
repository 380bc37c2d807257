#pragma once
// The time-integrator interface: advance the state by dt. On entry the derivatives in the state are
// those of the current particle positions; on exit they are those of the new positions.
#include <memory>

#include "sph/sim/state.hpp"

namespace sph {

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual void step(State& s, double dt) = 0;
  virtual const char* name() const = 0;
};

std::unique_ptr<Integrator> make_integrator(IntegratorKind kind, int verlet_euler_every);

}  // namespace sph
