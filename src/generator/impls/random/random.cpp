// Generator "random": random non-overlapping positions in the region
// (bounding spheres apart), by rejection with a cell grid.
#include <reef/generator.hpp>
#include <reef/sim.hpp>

#include <cmath>
#include <random>
#include <unordered_map>

namespace reef {

void RandomQuaternion(std::mt19937_64 &rng, double q[4]);

namespace {

class GeneratorRandom : public Generator {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Random insertion options");
    PetscCall(CommonOptions(PetscOptionsObject));
    PetscCall(PetscOptionsInt("-generator_max_tries", "Attempts per particle before giving up", "GeneratorRandom", tries_, &tries_, NULL));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Generator random: %" PetscInt_FMT " particles\n", n_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Generate(Sim &sim) override
  {
    PetscMPIInt                 rank;
    std::vector<ParticleRecord> parts;
    PetscFunctionBegin;
    const ShapeLibrary &lib = sim.Shapes();
    PetscCheck(lib.Size() > 0, comm_, PETSC_ERR_ORDER, "The generator needs at least one shape in the library");
    const double r = lib.MaxBoundingRadius(), h = 2 * r;
    for (int a = 0; a < 3; ++a)
      PetscCheck(hi_[a] - lo_[a] > 2 * r, comm_, PETSC_ERR_ARG_OUTOFRANGE, "The region -%sgenerator_lo/hi is thinner than one particle on axis %d", prefix_.c_str(), a);
    PetscCallMPI(MPI_Comm_rank(comm_, &rank));
    if (rank == 0) {
      std::mt19937_64                        rng((uint64_t)seed_);
      std::uniform_real_distribution<double> U(0, 1);
      std::unordered_map<int64_t, std::vector<PetscInt>> grid;
      auto key = [&](const double x[3], int dx, int dy, int dz) {
        const int64_t i = (int64_t)std::floor((x[0] - lo_[0]) / h) + dx, j = (int64_t)std::floor((x[1] - lo_[1]) / h) + dy, k = (int64_t)std::floor((x[2] - lo_[2]) / h) + dz;
        return (k * 1048576 + j) * 1048576 + i;
      };
      for (PetscInt i = 0; i < n_; ++i) {
        ParticleRecord p;
        bool           ok = false;
        for (PetscInt t = 0; t < tries_ && !ok; ++t) {
          for (int a = 0; a < 3; ++a) p.x[a] = lo_[a] + r + (hi_[a] - lo_[a] - 2 * r) * U(rng);
          ok = true;
          for (int dz = -1; dz <= 1 && ok; ++dz)
            for (int dy = -1; dy <= 1 && ok; ++dy)
              for (int dx = -1; dx <= 1 && ok; ++dx) {
                auto it = grid.find(key(p.x, dx, dy, dz));
                if (it == grid.end()) continue;
                for (PetscInt j : it->second) {
                  const double *y = parts[j].x;
                  if (std::hypot(y[0] - p.x[0], y[1] - p.x[1], y[2] - p.x[2]) < 2 * r) { ok = false; break; }
                }
              }
        }
        if (!ok) break; // reported on every rank below
        p.shape = lib.Size() > 1 ? lib.Draw(std::uniform_real_distribution<double>(0, 1)(rng)) : 0; // by draw weight
        for (int k = 0; k < 3; ++k) p.v[k] = v0_[k];
        if (random_orientation_) RandomQuaternion(rng, p.q);
        grid[key(p.x, 0, 0, 0)].push_back((PetscInt)parts.size());
        parts.push_back(p);
      }
    }
    PetscInt placed = (PetscInt)parts.size();
    PetscCallMPI(MPI_Bcast(&placed, 1, MPIU_INT, 0, comm_));
    PetscCheck(placed == n_, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "Random insertion placed only %" PetscInt_FMT " of %" PetscInt_FMT " particles in %" PetscInt_FMT " tries each: enlarge -%sgenerator_lo/-%sgenerator_hi or lower -%sgenerator_n",
               placed, n_, tries_, prefix_.c_str(), prefix_.c_str(), prefix_.c_str());
    PetscCall(sim.AddParticles(parts));
    PetscFunctionReturn(0);
  }

private:
  PetscInt tries_ = 1000;
};

} // namespace

PetscErrorCode GeneratorCreate_Random(std::unique_ptr<Generator> *g)
{
  PetscFunctionBegin;
  PetscCallCXX(*g = std::make_unique<GeneratorRandom>());
  PetscFunctionReturn(0);
}

} // namespace reef
