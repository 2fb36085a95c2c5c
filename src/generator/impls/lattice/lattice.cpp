// Generator "lattice": particles on a cubic lattice filling the region from
// its lower corner, layer by layer, with an optional random jitter.
#include <reef/generator.hpp>
#include <reef/sim.hpp>

#include <cmath>
#include <random>

namespace reef {

// Uniform random rotation (Shoemake), x y z w.
void RandomQuaternion(std::mt19937_64 &rng, double q[4])
{
  std::uniform_real_distribution<double> U(0, 1);
  const double u1 = U(rng), u2 = U(rng), u3 = U(rng);
  q[0] = std::sqrt(1 - u1) * std::sin(2 * M_PI * u2);
  q[1] = std::sqrt(1 - u1) * std::cos(2 * M_PI * u2);
  q[2] = std::sqrt(u1) * std::sin(2 * M_PI * u3);
  q[3] = std::sqrt(u1) * std::cos(2 * M_PI * u3);
}

namespace {

class GeneratorLattice : public Generator {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Lattice generator options");
    PetscCall(CommonOptions(PetscOptionsObject));
    PetscCall(PetscOptionsReal("-generator_spacing", "Lattice spacing (m; 0: 2.1 bounding radii)", "GeneratorLattice", spacing_, &spacing_, NULL));
    PetscCall(PetscOptionsReal("-generator_jitter", "Random displacement as a fraction of the gap (0..1)", "GeneratorLattice", jitter_, &jitter_, NULL));
    PetscOptionsHeadEnd();
    PetscCheck(jitter_ >= 0 && jitter_ <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sgenerator_jitter must be in [0, 1], got %g", prefix_.c_str(), jitter_);
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Generator lattice: %" PetscInt_FMT " particles, spacing %g m, jitter %g\n", n_, spacing_, jitter_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Generate(Sim &sim) override
  {
    PetscMPIInt                 rank;
    std::vector<ParticleRecord> parts;
    PetscFunctionBegin;
    const ShapeLibrary &lib = sim.Shapes();
    PetscCheck(lib.Size() > 0, comm_, PETSC_ERR_ORDER, "The generator needs at least one shape in the library");
    const double rmax = lib.MaxBoundingRadius();
    const double h    = spacing_ > 0 ? spacing_ : 2.1 * rmax;
    PetscCheck(h >= 2 * rmax, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sgenerator_spacing %g m is below the particle diameter %g m: particles would overlap", prefix_.c_str(), h, 2 * rmax);
    // Sites keep the largest jitter inside the region: a particle never crosses its faces (walls there).
    const double gap = 0.5 * (h - 2 * rmax) * jitter_;
    PetscInt     m[3];
    for (int a = 0; a < 3; ++a) m[a] = (PetscInt)std::floor((hi_[a] - lo_[a] - 2 * rmax - 2 * gap) / h) + 1;
    PetscCheck(m[0] > 0 && m[1] > 0 && m[2] > 0 && (double)m[0] * m[1] * m[2] >= (double)n_, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "The region -%sgenerator_lo/-%sgenerator_hi holds %" PetscInt_FMT " lattice sites at spacing %g m, fewer than the %" PetscInt_FMT " particles asked for: enlarge it",
               prefix_.c_str(), prefix_.c_str(), std::max<PetscInt>(0, m[0] * m[1] * m[2]), h, n_);
    PetscCallMPI(MPI_Comm_rank(comm_, &rank));
    if (rank == 0) {
      std::mt19937_64                        rng((uint64_t)seed_);
      std::uniform_real_distribution<double> U(-1, 1);
      for (PetscInt i = 0; i < n_; ++i) {
        const PetscInt ix = i % m[0], iy = (i / m[0]) % m[1], iz = i / (m[0] * m[1]);
        ParticleRecord p;
        p.shape = lib.Size() > 1 ? lib.Draw(std::uniform_real_distribution<double>(0, 1)(rng)) : 0; // by draw weight
        p.x[0]  = lo_[0] + rmax + gap + ix * h + gap * U(rng);
        p.x[1]  = lo_[1] + rmax + gap + iy * h + gap * U(rng);
        p.x[2]  = lo_[2] + rmax + gap + iz * h + gap * U(rng);
        for (int k = 0; k < 3; ++k) p.v[k] = v0_[k];
        if (random_orientation_) RandomQuaternion(rng, p.q);
        parts.push_back(p);
      }
    }
    PetscCall(sim.AddParticles(parts));
    PetscFunctionReturn(0);
  }

  void SetJitter(double j) { jitter_ = j; }

private:
  double spacing_ = 0, jitter_ = 0;
};

} // namespace

void GeneratorLatticeSetJitter(Generator &g, double jitter)
{
  if (auto *l = dynamic_cast<GeneratorLattice *>(&g)) l->SetJitter(jitter);
}

PetscErrorCode GeneratorCreate_Lattice(std::unique_ptr<Generator> *g)
{
  PetscFunctionBegin;
  PetscCallCXX(*g = std::make_unique<GeneratorLattice>());
  PetscFunctionReturn(0);
}

} // namespace reef
