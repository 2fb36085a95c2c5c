// Integrator: advances positions, orientations and velocities of owned particles.
#pragma once

#include <reef/sys.hpp>

namespace reef {

inline constexpr const char *INTEGRATOR_VERLET = "verlet";
inline constexpr const char *INTEGRATOR_EULER  = "euler";

// Raw views of the owned particles' fields for one phase (structure of arrays).
struct ParticleArrays {
  PetscInt   n = 0;                  // owned particles
  PetscReal *x = nullptr, *v = nullptr, *w = nullptr; // 3 each: position, velocity, angular velocity (world)
  PetscReal *q = nullptr;            // 4 each: orientation body -> world, x y z w
  PetscReal *f = nullptr, *t = nullptr; // 3 each: force and torque (world), gravity included
  const double *mass = nullptr;      // kg
  const double *inertia = nullptr;   // 3 each: principal moments (kg m^2), body frame
  // 1 where the body is a sphere: isotropic inertia and an orientation that no
  // force depends on, so only the angular velocity is integrated.
  const unsigned char *round = nullptr;
  // 1 where the body is asleep (Sim -sleep_*): frozen, every step leaves it exactly as it is.
  const unsigned char *frozen = nullptr;
};

class Integrator : public Object {
public:
  // Start of a step, with the forces of the current state: for Verlet, the
  // first half kick and the drift; for Euler, the whole step.
  virtual PetscErrorCode Predict(ParticleArrays &p, double dt, bool rotate) const = 0;
  // End of a step, with the forces of the new state (Verlet: second half kick).
  virtual PetscErrorCode Correct(ParticleArrays &p, double dt, bool rotate) const = 0;
  // Cundall's non-viscous local damping coefficient (0: none).
  double LocalDamping() const { return local_damping_; }
  // Driver setter (between IntegratorCreateType and IntegratorSetFromOptions,
  // whose -integrator_local_damping overrides it).
  void SetLocalDamping(double alpha) { local_damping_ = alpha; }
  // Applies local damping to the forces in place, once per step.
  void DampForces(ParticleArrays &p) const;

protected:
  // Reads -integrator_local_damping; every type calls it from its SetFromOptions.
  PetscErrorCode LocalDampingOption(PetscOptionItems *PetscOptionsObject);
  double local_damping_ = 0;
};

using IntegratorCreateFn = PetscErrorCode (*)(std::unique_ptr<Integrator> *);
PetscErrorCode IntegratorRegister(const char name[], IntegratorCreateFn create);
PetscErrorCode IntegratorCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Integrator> *integ);
// Life cycle in pieces: the type (-integrator_type under prefix, default deftype),
// then setters, then IntegratorSetFromOptions, whose options override the setters.
PetscErrorCode IntegratorCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Integrator> *integ);
PetscErrorCode IntegratorSetFromOptions(Integrator &integ);
PetscErrorCode IntegratorCreate_Verlet(std::unique_ptr<Integrator> *);
PetscErrorCode IntegratorCreate_Euler(std::unique_ptr<Integrator> *);

// FreeRotate, the free rotation of a rigid body, is in reef/private/rigid.hpp.

} // namespace reef
