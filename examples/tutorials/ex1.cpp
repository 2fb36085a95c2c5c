static char help[] = "Two-body contact test: a particle pushed at a slow constant speed into another (or into a wall).\n\
Reproduces the single-contact test of the SDF-DEM paper (Fig. 20), for every shape type.\n\
  -push_target particle|wall  what the moving particle is pushed into (particle: held fixed)\n\
  -push_speed V               approach speed (m/s)\n\
  -push_depth D               final displacement after first contact, as a fraction of the equivalent size\n\
  -push_axis x|y|z            direction of the push (in the particles' principal frame)\n\
  -csv FILE                   force against overlap, one row per step in contact\n\
  -summary FILE               JSON: stiffness_fit (N/m), r2, max_force, max_overlap, ...\n";

#include <reef/reef.hpp>

#include <cmath>
#include <cstring>
#include <sstream>

using namespace reef;

struct AppCtx {
  char   target[16] = "particle", axis[4] = "x";
  char   csv[PETSC_MAX_PATH_LEN] = "";
  double speed = 1e-3, depth = 0.05;
};

static PetscErrorCode ProcessOptions(AppCtx *ctx)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Contact test options", "ex1");
  PetscCall(PetscOptionsString("-push_target", "particle or wall", "ex1", ctx->target, ctx->target, sizeof(ctx->target), NULL));
  PetscCall(PetscOptionsReal("-push_speed", "Approach speed (m/s)", "ex1", ctx->speed, &ctx->speed, NULL));
  PetscCall(PetscOptionsReal("-push_depth", "Final displacement after first contact / equivalent size", "ex1", ctx->depth, &ctx->depth, NULL));
  PetscCall(PetscOptionsString("-push_axis", "Push direction x, y or z", "ex1", ctx->axis, ctx->axis, sizeof(ctx->axis), NULL));
  PetscCall(PetscOptionsString("-csv", "Force-overlap CSV file", "ex1", ctx->csv, ctx->csv, sizeof(ctx->csv), NULL));
  PetscOptionsEnd();
  PetscCheck(!std::strcmp(ctx->target, "wall") || !std::strcmp(ctx->target, "particle"), PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "-push_target must be particle or wall, got \"%s\"",
             ctx->target);
  PetscCheck(ctx->speed > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-push_speed must be positive (m/s), got %g", ctx->speed);
  PetscCheck(ctx->depth > 0 && ctx->depth < 0.5, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-push_depth must be in (0, 0.5), got %g", ctx->depth);
  PetscCheck(ctx->axis[1] == 0 && (ctx->axis[0] == 'x' || ctx->axis[0] == 'y' || ctx->axis[0] == 'z'), PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "-push_axis must be x, y or z, got \"%s\"",
             ctx->axis);
  PetscFunctionReturn(0);
}

static PetscErrorCode Run(AppCtx *ctx)
{
  const bool wall = !std::strcmp(ctx->target, "wall");
  const int  ax   = ctx->axis[0] - 'x';
  PetscFunctionBeginUser;
  // Scene defaults set on the objects; options override them.
  Sim          sim(PETSC_COMM_WORLD);
  const double g0[3] = {0, 0, 0};
  sim.SetDefaultGravity(g0);
  if (wall) { // a plane facing the particle along the push axis
    std::unique_ptr<Wall> plane;
    const double          p[3] = {0, 0, 0}, n[3] = {ax == 0 ? 1.0 : 0.0, ax == 1 ? 1.0 : 0.0, ax == 2 ? 1.0 : 0.0};
    PetscCall(WallCreateType(PETSC_COMM_WORLD, NULL, WALL_PLANE, &plane));
    WallPlaneSetPlane(*plane, p, n);
    PetscCall(WallSetFromOptions(*plane));
    sim.SetWall(std::move(plane));
  }
  PetscCall(sim.SetFromOptions());
  PetscInt s;
  PetscCall(sim.AddShapeFromOptions(NULL, &s));
  const ShapeTemplate &t = sim.Shapes()[s];
  // Start just apart: the extent of the shape along the push axis, from its nodes (the bounding radius for spheres).
  double ext = t.bounding_radius;
  if (t.nodes.size() > 0 && t.kind != ShapeKind::Sphere) {
    ext = 0;
    const std::vector<double> &c = ax == 0 ? t.nodes.x : ax == 1 ? t.nodes.y : t.nodes.z;
    for (double v : c) ext = std::max(ext, std::fabs(v));
  }
  const double size = t.equivalent_diameter, gap = 0.01 * size;
  std::vector<ParticleRecord> parts;
  PetscMPIInt                 rank;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0) {
    ParticleRecord p;
    p.shape = s, p.flags = PARTICLE_FIXED;
    p.x[ax] = (wall ? ext : 2 * ext) + gap;
    p.v[ax] = -ctx->speed;
    parts.push_back(p);
    if (!wall) {
      ParticleRecord b;
      b.shape = s, b.flags = PARTICLE_FIXED;
      parts.push_back(b);
    }
  }
  PetscCall(sim.AddParticles(parts));
  sim.SetDefaultTimeStepFraction(0.05);
  sim.SetDefaultSteps(100000000);
  sim.SetRecordContacts(true); // the step hook reads every contact
  PetscCall(sim.SetUp());

  // Overlap = displacement since first contact (interpolated within the step).
  std::vector<double> ov, fo;
  double              t0 = -1;
  const double        dmax = ctx->depth * size;
  sim.SetStepHook([&](Sim &S) -> PetscErrorCode {
    std::vector<PairReport> c;
    PetscFunctionBeginUser;
    PetscCall(S.Contacts(c));
    if (c.empty()) {
      if (t0 >= 0) SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_PLIB, "Contact was lost while pushing at t = %g s", S.Time());
      PetscFunctionReturn(0);
    }
    // Force along the push on the fixed body; the moving body is B (larger gid) for particles, or A is the wall.
    double fn = 0;
    for (auto &r : c) fn += std::fabs(r.f[ax]);
    if (t0 < 0) t0 = S.Time() - std::min(c[0].depth / ctx->speed, S.Dt());
    const double d = ctx->speed * (S.Time() - t0);
    ov.push_back(d), fo.push_back(fn);
    if (d >= dmax) S.RequestStop();
    PetscFunctionReturn(0);
  });
  PetscCall(sim.Run());
  PetscCheck(ov.size() >= 3, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED, "Too few steps in contact (%zu) to fit a stiffness; lower -dt or raise -push_depth", ov.size());
  // Least squares F = k d + b.
  const double n = (double)ov.size();
  double       sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < ov.size(); ++i) sx += ov[i], sy += fo[i], sxx += ov[i] * ov[i], sxy += ov[i] * fo[i], syy += fo[i] * fo[i];
  const double k = (n * sxy - sx * sy) / (n * sxx - sx * sx), b = (sy - k * sx) / n;
  double       ssr = 0, sst = 0;
  for (size_t i = 0; i < ov.size(); ++i) ssr += std::pow(fo[i] - (k * ov[i] + b), 2), sst += std::pow(fo[i] - sy / n, 2);
  const double r2 = sst > 0 ? 1 - ssr / sst : 0;
  if (ctx->csv[0]) {
    std::ostringstream o;
    o << "overlap_m,normalized_overlap,force_N\n";
    o.precision(10);
    for (size_t i = 0; i < ov.size(); ++i) o << ov[i] << "," << ov[i] / size << "," << fo[i] << "\n";
    PetscCall(WriteFileAtomic(PETSC_COMM_WORLD, ctx->csv, o.str()));
  }
  json j;
  j["shape_type"]          = t.type;
  j["push_target"]         = ctx->target;
  j["equivalent_size"]     = size;
  j["stiffness_fit"]       = k;
  j["intercept"]           = b;
  j["r2"]                  = r2;
  j["max_force"]           = *std::max_element(fo.begin(), fo.end());
  j["max_overlap"]         = ov.back();
  j["points"]              = ov.size();
  j["dt"]                  = sim.Dt();
  PetscCall(SummaryWrite(PETSC_COMM_WORLD, j));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "contact test (%s, %s): stiffness fit %.6e N/m, r2 %.6f, max force %.6e N at overlap %.6e m\n", t.type.c_str(), ctx->target, k, r2,
                        j["max_force"].get<double>(), ov.back()));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  AppCtx ctx;
  PetscCall(FileOptionRegister("-csv", FileRole::Out)); // checked with the run's other files
  PetscCall(ReefInitialize(&argc, &argv, NULL, help));
  PetscCall(ProcessOptions(&ctx));
  PetscCall(Run(&ctx));
  PetscCall(ReefFinalize());
  return 0;
}
