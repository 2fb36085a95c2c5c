// Generator "insert": one pack of particles per Generate() call, at random
// positions in the region and random orientations, with no overlap with each
// other or with the particles already in the simulation (bounding spheres
// apart). Called repeatedly it fills a container from the top, pack by pack,
// as the column collapse does. Each particle's template is drawn by weight
// from the shape library (ShapeLibrary::Draw) with the generator's seeded
// random numbers; the sequence continues from one pack to the next.
#include <reef/generator.hpp>
#include <reef/sim.hpp>

#include <cmath>
#include <random>
#include <sstream>
#include <unordered_map>

namespace reef {

void RandomQuaternion(std::mt19937_64 &rng, double q[4]);

namespace {

class GeneratorInsert : public Generator {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Pack insertion options");
    PetscCall(CommonOptions(PetscOptionsObject));
    PetscCall(PetscOptionsInt("-generator_max_tries", "Attempts per particle before it is left out of the pack", "GeneratorInsert", tries_, &tries_, NULL));
    PetscOptionsHeadEnd();
    PetscCheck(tries_ > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sgenerator_max_tries must be positive, got %" PetscInt_FMT, prefix_.c_str(), tries_);
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Generator insert: packs of up to %" PetscInt_FMT " particles in [%g, %g] x [%g, %g] x [%g, %g], %" PetscInt_FMT " packs so far\n", n_, lo_[0],
                                     hi_[0], lo_[1], hi_[1], lo_[2], hi_[2], packs_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Generate(Sim &sim) override
  {
    PetscMPIInt                 rank;
    std::vector<ParticleRecord> parts, old;
    PetscFunctionBegin;
    const ShapeLibrary &lib = sim.Shapes();
    PetscCheck(lib.Size() > 0, comm_, PETSC_ERR_ORDER, "The generator needs at least one shape in the library");
    const double rmax = lib.MaxBoundingRadius(), h = 2 * rmax;
    for (int a = 0; a < 3; ++a)
      PetscCheck(hi_[a] - lo_[a] > 2 * rmax, comm_, PETSC_ERR_ARG_OUTOFRANGE,
                 "The insertion region -%sgenerator_lo/hi is %g m on axis %d, thinner than one particle (bounding diameter %g m)", prefix_.c_str(), hi_[a] - lo_[a], a, 2 * rmax);
    PetscCall(sim.Gather(old)); // collective: the particles already there
    PetscCallMPI(MPI_Comm_rank(comm_, &rank));
    if (rank == 0) {
      if (!packs_) rng_.seed((uint64_t)seed_);
      std::uniform_real_distribution<double>            U(0, 1);
      std::unordered_map<int64_t, std::vector<PetscInt>> grid; // cells of size 2 rmax: every overlap is in the 27 around
      std::vector<std::array<double, 4>>                 balls; // x, y, z, bounding radius
      auto cell = [&](const double x[3], int a) { return (int64_t)std::floor((x[a] - lo_[a]) / h) + 4; };
      auto key  = [&](int64_t i, int64_t j, int64_t k) { return (k * 1048576 + j) * 1048576 + i; };
      auto put  = [&](const double x[3], double r) {
        grid[key(cell(x, 0), cell(x, 1), cell(x, 2))].push_back((PetscInt)balls.size());
        balls.push_back({x[0], x[1], x[2], r});
      };
      for (const ParticleRecord &p : old) {
        bool near = true;
        for (int a = 0; a < 3; ++a) near = near && p.x[a] > lo_[a] - 2 * rmax && p.x[a] < hi_[a] + 2 * rmax;
        if (near) put(p.x, lib[p.shape].bounding_radius);
      }
      for (PetscInt i = 0; i < n_; ++i) {
        ParticleRecord p;
        p.shape        = lib.Size() > 1 ? lib.Draw(U(rng_)) : 0; // by draw weight
        const double r = lib[p.shape].bounding_radius;
        bool         ok = false;
        for (PetscInt t = 0; t < tries_ && !ok; ++t) {
          for (int a = 0; a < 3; ++a) p.x[a] = lo_[a] + r + (hi_[a] - lo_[a] - 2 * r) * U(rng_);
          ok = true;
          const int64_t c0 = cell(p.x, 0), c1 = cell(p.x, 1), c2 = cell(p.x, 2);
          for (int dz = -1; dz <= 1 && ok; ++dz)
            for (int dy = -1; dy <= 1 && ok; ++dy)
              for (int dx = -1; dx <= 1 && ok; ++dx) {
                auto it = grid.find(key(c0 + dx, c1 + dy, c2 + dz));
                if (it == grid.end()) continue;
                for (PetscInt j : it->second) {
                  const auto &b = balls[j];
                  if (std::hypot(b[0] - p.x[0], b[1] - p.x[1], b[2] - p.x[2]) < b[3] + r) { ok = false; break; }
                }
              }
        }
        if (!ok) continue; // the region is crowded: this one is left out of the pack
        for (int k = 0; k < 3; ++k) p.v[k] = v0_[k];
        if (random_orientation_) RandomQuaternion(rng_, p.q);
        put(p.x, r);
        parts.push_back(p);
      }
    }
    placed_ = (PetscInt)parts.size();
    PetscCallMPI(MPI_Bcast(&placed_, 1, MPIU_INT, 0, comm_));
    PetscCheck(placed_ > 0 || n_ == 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "Pack insertion placed none of %" PetscInt_FMT " particles in [%g, %g] x [%g, %g] x [%g, %g] (%" PetscInt_FMT " tries each): the region is full", n_, lo_[0], hi_[0], lo_[1],
               hi_[1], lo_[2], hi_[2], tries_);
    ++packs_;
    PetscCall(sim.AddParticles(parts));
    PetscFunctionReturn(0);
  }

  std::string State() const override
  {
    std::ostringstream o;
    o << packs_ << ' ' << rng_;
    return o.str();
  }
  PetscErrorCode SetState(const std::string &state) override
  {
    std::istringstream in(state);
    PetscFunctionBegin;
    in >> packs_ >> rng_;
    PetscCheck(!in.fail() && packs_ >= 0, comm_, PETSC_ERR_ARG_WRONG, "Generator insert: not a saved state (\"%.40s...\")", state.c_str());
    PetscFunctionReturn(0);
  }

private:
  PetscInt        tries_ = 200, packs_ = 0;
  std::mt19937_64 rng_;
};

} // namespace

PetscErrorCode GeneratorCreate_Insert(std::unique_ptr<Generator> *g)
{
  PetscFunctionBegin;
  PetscCallCXX(*g = std::make_unique<GeneratorInsert>());
  PetscFunctionReturn(0);
}

} // namespace reef
