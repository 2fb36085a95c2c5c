// Generator: makes particles (or shapes) for a simulation.
#pragma once

#include <reef/sys.hpp>

#include <string>
#include <utility>
#include <vector>

namespace reef {

class Sim;

inline constexpr const char *GENERATOR_LATTICE = "lattice";
inline constexpr const char *GENERATOR_RANDOM  = "random";
inline constexpr const char *GENERATOR_INSERT  = "insert";

class Generator : public Object {
public:
  // Adds particles to sim (collective; rank 0 creates them, Sim distributes).
  virtual PetscErrorCode Generate(Sim &sim) = 0;
  // Number of particles to make (-generator_n); drivers may set it in code.
  void     SetCount(PetscInt n) { n_ = n; }
  PetscInt Count() const { return n_; }
  // Region, initial velocity and seed set in code (before the options are read; -generator_* override).
  void SetRegion(const double lo[3], const double hi[3])
  {
    for (int a = 0; a < 3; ++a) lo_[a] = lo[a], hi_[a] = hi[a];
  }
  void SetVelocity(const double v[3])
  {
    for (int a = 0; a < 3; ++a) v0_[a] = v[a];
  }
  void     Velocity(double v[3]) const { for (int a = 0; a < 3; ++a) v[a] = v0_[a]; } // -generator_velocity
  void     Region(double lo[3], double hi[3]) const { for (int a = 0; a < 3; ++a) lo[a] = lo_[a], hi[a] = hi_[a]; }
  void     SetSeed(PetscInt seed) { seed_ = seed; }
  PetscInt Seed() const { return seed_; } // -generator_seed
  // Particles the last Generate() of the insert generator made (it may make fewer than Count()).
  PetscInt Placed() const { return placed_; }
  // The generator's state between Generate() calls (random numbers, calls made) as text,
  // so that a run stopped between two calls continues with the very same draws.
  virtual std::string State() const { return ""; }
  virtual PetscErrorCode SetState(const std::string &state) { (void)state; return 0; }
  // The type's own options that change what Generate() makes, by option name (insert:
  // -generator_overlap sphere or box), so that a stored fill can refuse other values.
  virtual std::vector<std::pair<std::string, std::string>> Settings() const { return {}; }

protected:
  // Options every generator reads: count, region, initial velocity, seed, orientation.
  PetscErrorCode CommonOptions(PetscOptionItems *PetscOptionsObject);
  PetscInt  n_ = 100;
  double    lo_[3] = {0, 0, 0}, hi_[3] = {0.1, 0.1, 0.1};
  double    v0_[3] = {0, 0, 0};
  PetscInt  seed_ = 1;
  PetscBool random_orientation_ = PETSC_TRUE;
  PetscInt  placed_ = 0;
};

using GeneratorCreateFn = PetscErrorCode (*)(std::unique_ptr<Generator> *);
PetscErrorCode GeneratorRegister(const char name[], GeneratorCreateFn create);
PetscErrorCode GeneratorCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Generator> *gen);
// Life cycle in pieces: the type (option -generator_type, default deftype), then setters,
// then GeneratorSetFromOptions.
PetscErrorCode GeneratorCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Generator> *gen);
PetscErrorCode GeneratorSetFromOptions(Generator &gen);
// Type setter (no-op on other types): random displacement of each site, a fraction of the gap.
void GeneratorLatticeSetJitter(Generator &gen, double jitter);
PetscErrorCode GeneratorCreate_Insert(std::unique_ptr<Generator> *);
PetscErrorCode GeneratorCreate_Lattice(std::unique_ptr<Generator> *);
PetscErrorCode GeneratorCreate_Random(std::unique_ptr<Generator> *);

} // namespace reef
