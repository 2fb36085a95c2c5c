// Generator "rfsh": makes -generator_rfsh_templates virtual grains from an RF-SH
// source (an SH library or a folder of meshes), adds them to the simulation's
// shape library (each built once, shared) and places -generator_n particles on a
// cubic lattice of the region, each drawing its template by weight.
#include <reef/generator.hpp>
#include <reef/rfsh.hpp>
#include <reef/sim.hpp>

#include <cmath>
#include <random>

namespace reef {

void RandomQuaternion(std::mt19937_64 &rng, double q[4]);

namespace {

class GeneratorRFSH : public Generator {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    char buf[PETSC_MAX_PATH_LEN] = "";
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "RF-SH generator options");
    PetscCall(CommonOptions(PetscOptionsObject));
    PetscCall(PetscOptionsString("-generator_rfsh_source", "SH shape library (.h5) or folder of closed meshes the virtual grains imitate", "GeneratorRFSH", buf, buf, sizeof buf, NULL));
    source_ = buf;
    PetscCall(PetscOptionsInt("-generator_rfsh_templates", "Virtual grains to make (particles share them; 0: one per particle)", "GeneratorRFSH", templates_, &templates_, NULL));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Generator rfsh: %" PetscInt_FMT " particles over %" PetscInt_FMT " virtual grains from %s (%" PetscInt_FMT " draws rejected)\n", n_, made_,
                                     source_.c_str(), rejected_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Generate(Sim &sim) override
  {
    const char *pf = prefix_.c_str();
    PetscFunctionBegin;
    PetscCheck(!source_.empty(), comm_, PETSC_ERR_ARG_WRONG, "-%sgenerator_type rfsh needs -%sgenerator_rfsh_source LIB.h5 or a folder of meshes", pf, pf);
    PetscCheck(templates_ >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sgenerator_rfsh_templates %" PetscInt_FMT " must be >= 0", pf, templates_);
    RFSHOptions opt, used;
    PetscCall(RFSHOptionsFromOptions(comm_, prefix_.empty() ? NULL : pf, &opt));
    opt.morph = false; // descriptors are for reef-rfsh's report, not needed in a run
    std::vector<RFSHGrain> src, gen;
    RFSHModel              model;
    // Every rank builds the same templates from the same seed.
    PetscCall(RFSHReadSource(source_, opt, &src, &used));
    PetscCall(RFSHBuildModel(src, used, &model));
    const PetscInt m = templates_ > 0 ? templates_ : std::max<PetscInt>(1, n_);
    PetscCall(RFSHSample(model, used, m, (std::uint64_t)seed_, "rfsh", &gen, &rejected_));
    made_ = m;
    const ShapeLibrary &lib   = sim.Shapes();
    const PetscInt      first = lib.Size();
    double              rmax  = 0;
    for (auto &g : gen) {
      PetscInt idx;
      PetscCall(sim.AddShape(g.t, &idx));
      rmax = std::max(rmax, g.t->bounding_radius);
    }
    PetscMPIInt rank;
    PetscCallMPI(MPI_Comm_rank(comm_, &rank));
    std::vector<ParticleRecord> parts;
    const double h = 2.05 * rmax;
    int          nl[3];
    for (int a = 0; a < 3; ++a) nl[a] = (int)std::floor((hi_[a] - lo_[a] - 2 * rmax) / h) + 1;
    const double sites = (double)std::max(0, nl[0]) * std::max(0, nl[1]) * std::max(0, nl[2]);
    PetscCheck(sites >= n_, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "The region -%sgenerator_lo/-%sgenerator_hi holds %.0f lattice sites of %g m (virtual grains up to %g m across), fewer than -%sgenerator_n %" PetscInt_FMT, pf, pf,
               sites, h, 2 * rmax, pf, n_);
    if (rank == 0) {
      std::mt19937_64                        rng((std::uint64_t)seed_ + 1);
      std::uniform_real_distribution<double> U(0, 1);
      for (PetscInt i = 0; i < n_; ++i) {
        ParticleRecord p;
        const PetscInt ix = i % nl[0], iy = (i / nl[0]) % nl[1], iz = i / ((PetscInt)nl[0] * nl[1]);
        p.x[0] = lo_[0] + rmax + ix * h, p.x[1] = lo_[1] + rmax + iy * h, p.x[2] = lo_[2] + rmax + iz * h;
        p.shape = first + std::min<PetscInt>(m - 1, (PetscInt)(U(rng) * m)); // equal weights
        for (int k = 0; k < 3; ++k) p.v[k] = v0_[k];
        if (random_orientation_) RandomQuaternion(rng, p.q);
        parts.push_back(p);
      }
    }
    PetscCall(sim.AddParticles(parts));
    PetscFunctionReturn(0);
  }

private:
  std::string source_;
  PetscInt    templates_ = 0, made_ = 0, rejected_ = 0;
};

} // namespace

PetscErrorCode GeneratorCreate_RFSH(std::unique_ptr<Generator> *g)
{
  PetscFunctionBegin;
  PetscCallCXX(*g = std::make_unique<GeneratorRFSH>());
  PetscFunctionReturn(0);
}

} // namespace reef
