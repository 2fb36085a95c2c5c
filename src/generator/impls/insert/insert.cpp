// Generator "insert": one pack of particles per Generate() call, at random
// positions in the region and random orientations, with no overlap with each
// other or with the particles already in the simulation. Called repeatedly it
// fills a container from the top, pack by pack, as the column collapse does.
// Each particle's template is drawn by weight from the shape library
// (ShapeLibrary::Draw) with the generator's seeded random numbers; the sequence
// continues from one pack to the next. "No overlap" is bounding spheres apart
// (-generator_overlap sphere, the default), or with -generator_overlap box the
// grains' oriented bounding boxes apart: an elongated grain fills only a third
// of its bounding sphere, so spheres apart leave most of a pack's layer empty.
#include <reef/generator.hpp>
#include <reef/private/rigid.hpp>
#include <reef/sim.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <sstream>
#include <unordered_map>

namespace reef {

void RandomQuaternion(std::mt19937_64 &rng, double q[4]);

namespace {

// A grain's oriented bounding box: centre, axes (the columns of R, body -> world), half extents.
struct Box {
  double c[3], R[9], e[3];
};

// The body-frame half extents of a template's box: its surface nodes' extent plus one node
// spacing (a face between nodes bulges out by less), never more than the bounding sphere's.
std::array<double, 3> HalfExtents(const ShapeTemplate &t)
{
  const double r = t.bounding_radius;
  std::array<double, 3> e = {0, 0, 0};
  const PetscInt n = t.nodes.size();
  if (n < 8) return {r, r, r};
  for (PetscInt i = 0; i < n; ++i) {
    e[0] = std::max(e[0], std::fabs(t.nodes.x[i]));
    e[1] = std::max(e[1], std::fabs(t.nodes.y[i]));
    e[2] = std::max(e[2], std::fabs(t.nodes.z[i]));
  }
  const double h = std::sqrt(std::max(t.contact_area, t.surface_area) / (double)n);
  for (double &v : e) v = std::min(r, v + h);
  return e;
}

// Separating-axis test of two oriented boxes (the 3 + 3 face normals and the 9 edge crossings).
bool BoxesOverlap(const Box &a, const Box &b)
{
  double R[3][3], AR[3][3], t[3], d[3];
  for (int k = 0; k < 3; ++k) d[k] = b.c[k] - a.c[k];
  for (int i = 0; i < 3; ++i) {
    t[i] = a.R[i] * d[0] + a.R[3 + i] * d[1] + a.R[6 + i] * d[2]; // d in a's axes
    for (int j = 0; j < 3; ++j) {
      R[i][j]  = a.R[i] * b.R[j] + a.R[3 + i] * b.R[3 + j] + a.R[6 + i] * b.R[6 + j];
      AR[i][j] = std::fabs(R[i][j]) + 1e-12; // parallel edges: no false separation
    }
  }
  for (int i = 0; i < 3; ++i)
    if (std::fabs(t[i]) > a.e[i] + b.e[0] * AR[i][0] + b.e[1] * AR[i][1] + b.e[2] * AR[i][2]) return false;
  for (int j = 0; j < 3; ++j)
    if (std::fabs(t[0] * R[0][j] + t[1] * R[1][j] + t[2] * R[2][j]) > a.e[0] * AR[0][j] + a.e[1] * AR[1][j] + a.e[2] * AR[2][j] + b.e[j]) return false;
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = a.e[i1] * AR[i2][j] + a.e[i2] * AR[i1][j];
      const double rb = b.e[j1] * AR[i][j2] + b.e[j2] * AR[i][j1];
      if (std::fabs(t[i2] * R[i1][j] - t[i1] * R[i2][j]) > ra + rb) return false;
    }
  }
  return true;
}

class GeneratorInsert : public Generator {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Pack insertion options");
    PetscCall(CommonOptions(PetscOptionsObject));
    PetscCall(PetscOptionsInt("-generator_max_tries", "Attempts per particle before it is left out of the pack", "GeneratorInsert", tries_, &tries_, NULL));
    {
      const char *const tests[] = {"sphere", "box"};
      PetscInt          k       = boxes_ ? 1 : 0;
      PetscCall(PetscOptionsEList("-generator_overlap", "What a new grain must not overlap: bounding spheres (sphere) or oriented bounding boxes (box)", "GeneratorInsert", tests, 2,
                                  tests[k], &k, NULL));
      boxes_ = k == 1;
    }
    PetscOptionsHeadEnd();
    PetscCheck(tries_ > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sgenerator_max_tries must be positive, got %" PetscInt_FMT, prefix_.c_str(), tries_);
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Generator insert: packs of up to %" PetscInt_FMT " particles in [%g, %g] x [%g, %g] x [%g, %g], %" PetscInt_FMT " packs so far, %s apart\n", n_, lo_[0],
                                     hi_[0], lo_[1], hi_[1], lo_[2], hi_[2], packs_, boxes_ ? "oriented bounding boxes" : "bounding spheres"));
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
      std::vector<Box>                                   boxes; // with -generator_overlap box, one per ball
      std::vector<std::array<double, 3>>                 extents(boxes_ ? lib.Size() : 0);
      for (size_t k = 0; k < extents.size(); ++k) extents[k] = HalfExtents(lib[(PetscInt)k]);
      auto cell = [&](const double x[3], int a) { return (int64_t)std::floor((x[a] - lo_[a]) / h) + 4; };
      auto key  = [&](int64_t i, int64_t j, int64_t k) { return (k * 1048576 + j) * 1048576 + i; };
      auto box  = [&](const ParticleRecord &p) {
        Box b;
        for (int k = 0; k < 3; ++k) b.c[k] = p.x[k], b.e[k] = extents[p.shape][k];
        QuatToMatrix(p.q, b.R);
        return b;
      };
      auto put = [&](const ParticleRecord &p, double r) {
        grid[key(cell(p.x, 0), cell(p.x, 1), cell(p.x, 2))].push_back((PetscInt)balls.size());
        balls.push_back({p.x[0], p.x[1], p.x[2], r});
        if (boxes_) boxes.push_back(box(p));
      };
      for (const ParticleRecord &p : old) {
        bool near = true;
        for (int a = 0; a < 3; ++a) near = near && p.x[a] > lo_[a] - 2 * rmax && p.x[a] < hi_[a] + 2 * rmax;
        if (near) put(p, lib[p.shape].bounding_radius);
      }
      for (PetscInt i = 0; i < n_; ++i) {
        ParticleRecord p;
        p.shape        = lib.Size() > 1 ? lib.Draw(U(rng_)) : 0; // by draw weight
        const double r = lib[p.shape].bounding_radius;
        bool         ok = false;
        // Spheres apart: the orientation is drawn once the place is found (the draws of the
        // default stay those of earlier versions); boxes apart: each try draws its own.
        for (PetscInt t = 0; t < tries_ && !ok; ++t) {
          if (boxes_ && random_orientation_) RandomQuaternion(rng_, p.q);
          // A box stays inside the region on every axis by its world half extent along that axis.
          Box    bp{};
          double ext[3] = {r, r, r};
          if (boxes_) {
            bp = box(p);
            for (int a = 0; a < 3; ++a) ext[a] = std::fabs(bp.R[3 * a]) * bp.e[0] + std::fabs(bp.R[3 * a + 1]) * bp.e[1] + std::fabs(bp.R[3 * a + 2]) * bp.e[2];
          }
          for (int a = 0; a < 3; ++a) p.x[a] = lo_[a] + ext[a] + (hi_[a] - lo_[a] - 2 * ext[a]) * U(rng_);
          for (int a = 0; a < 3; ++a) bp.c[a] = p.x[a]; // the try's box, made once for every candidate below
          ok = true;
          const int64_t c0 = cell(p.x, 0), c1 = cell(p.x, 1), c2 = cell(p.x, 2);
          for (int dz = -1; dz <= 1 && ok; ++dz)
            for (int dy = -1; dy <= 1 && ok; ++dy)
              for (int dx = -1; dx <= 1 && ok; ++dx) {
                auto it = grid.find(key(c0 + dx, c1 + dy, c2 + dz));
                if (it == grid.end()) continue;
                for (PetscInt j : it->second) {
                  const auto &b = balls[j];
                  if (std::hypot(b[0] - p.x[0], b[1] - p.x[1], b[2] - p.x[2]) < b[3] + r && (!boxes_ || BoxesOverlap(boxes[j], bp))) { ok = false; break; }
                }
              }
        }
        if (!ok) continue; // the region is crowded: this one is left out of the pack
        for (int k = 0; k < 3; ++k) p.v[k] = v0_[k];
        if (random_orientation_ && !boxes_) RandomQuaternion(rng_, p.q);
        put(p, r);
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

  std::vector<std::pair<std::string, std::string>> Settings() const override { return {{"-generator_overlap", boxes_ ? "box" : "sphere"}}; }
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
  bool            boxes_ = false; // -generator_overlap box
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
