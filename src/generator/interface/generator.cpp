// Generator registry and the options every generator shares.
#include <reef/generator.hpp>

namespace reef {

static Registry GeneratorList;

PetscErrorCode GeneratorRegister(const char name[], GeneratorCreateFn create)
{
  PetscFunctionBegin;
  PetscCall(GeneratorList.Add(name, (void (*)(void))create));
  PetscFunctionReturn(0);
}

PetscErrorCode GeneratorCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Generator> *gen)
{ return ObjectCreate(comm, prefix, "-generator_type", GENERATOR_LATTICE, "Particle generator", GeneratorList, gen); }

PetscErrorCode GeneratorCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Generator> *gen)
{ return ObjectCreateType(comm, prefix, "-generator_type", deftype, "Particle generator", GeneratorList, gen); }

PetscErrorCode GeneratorSetFromOptions(Generator &gen)
{ return ObjectSetFromOptions(gen, "Particle generator"); }

PetscErrorCode Generator::CommonOptions(PetscOptionItems *PetscOptionsObject)
{
  PetscInt  n;
  PetscBool set;
  PetscFunctionBegin;
  PetscCall(PetscOptionsInt("-generator_n", "Number of particles", "Generator", n_, &n_, NULL));
  PetscCheck(n_ >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sgenerator_n must be >= 0, got %" PetscInt_FMT, prefix_.c_str(), n_);
  n = 3;
  PetscCall(PetscOptionsRealArray("-generator_lo", "Lower corner of the region x,y,z (m)", "Generator", lo_, &n, &set));
  PetscCheck(!set || n == 3, comm_, PETSC_ERR_ARG_SIZ, "-%sgenerator_lo needs 3 values, got %" PetscInt_FMT, prefix_.c_str(), n);
  n = 3;
  PetscCall(PetscOptionsRealArray("-generator_hi", "Upper corner of the region x,y,z (m)", "Generator", hi_, &n, &set));
  PetscCheck(!set || n == 3, comm_, PETSC_ERR_ARG_SIZ, "-%sgenerator_hi needs 3 values, got %" PetscInt_FMT, prefix_.c_str(), n);
  for (int a = 0; a < 3; ++a)
    PetscCheck(hi_[a] > lo_[a], comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sgenerator_hi must exceed -%sgenerator_lo on every axis (axis %d: %g <= %g)", prefix_.c_str(), prefix_.c_str(),
               a, hi_[a], lo_[a]);
  n = 3;
  PetscCall(PetscOptionsRealArray("-generator_velocity", "Initial velocity x,y,z (m/s)", "Generator", v0_, &n, &set));
  PetscCheck(!set || n == 3, comm_, PETSC_ERR_ARG_SIZ, "-%sgenerator_velocity needs 3 values, got %" PetscInt_FMT, prefix_.c_str(), n);
  PetscCall(PetscOptionsInt("-generator_seed", "Seed of the random numbers", "Generator", seed_, &seed_, NULL));
  PetscCall(PetscOptionsBool("-generator_random_orientation", "Random orientations", "Generator", random_orientation_, &random_orientation_, NULL));
  PetscFunctionReturn(0);
}

} // namespace reef
