static char help[] = "Gravity deposition of N grains into a box (spheres of 2 mm by default; any -shape_type or -shape_library).\n\
  -n_particles N       number of grains (default 1000)\n\
  -final_state FILE    CSV of every particle at the end, sorted by global id: gid, x, v, omega, quaternion x,y,z,w, shape\n\
  -summary FILE        JSON: n_particles, steps, wall_seconds, final_kinetic_energy, packing_height, contacts,\n\
                       narrow_evals (node evaluations of this run), narrow_lists_built, narrow_lists_served,\n\
                       rank_particles (grains owned by each rank at the end)\n\
The box, the release lattice and the contact law come from options (see share/options/ex3.opts).\n";

#include <reef/reef.hpp>

#include <cmath>
#include <cstring>

using namespace reef;

struct AppCtx {
  PetscInt n = 1000;
  char     final_state[PETSC_MAX_PATH_LEN] = "";
};

static PetscErrorCode ProcessOptions(AppCtx *ctx)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Deposition options", "ex3");
  PetscCall(PetscOptionsInt("-n_particles", "Number of grains", "ex3", ctx->n, &ctx->n, NULL));
  PetscCall(PetscOptionsString("-final_state", "CSV of the final particles", "ex3", ctx->final_state, ctx->final_state, sizeof(ctx->final_state), NULL));
  PetscOptionsEnd();
  PetscCheck(ctx->n > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-n_particles must be positive, got %" PetscInt_FMT, ctx->n);
  PetscFunctionReturn(0);
}

// The built-in scene: 4 mm spheres, Hertz-Mindlin, a 0.1 m square box, as the
// LIGGGHTS peer scene; every value can be overridden on the command line.
static PetscErrorCode DefaultScene(const AppCtx *ctx, double r)
{
  // Defaults of a type apply only when that type is the one chosen (else they would be
  // options no object reads: -contact_type feng -options_left_error must run).
  const char *defaults[][2] = {{"-material_density", "2500"}, {"-contact_mu", "0.5"}, {"-wall_type", "box"}, {"-dt", "1e-5"}, {"-t_final", "0.3"}, {"-generator_type", "lattice"}};
  const char *hertz[][2]    = {{"-contact_E", "1e7"}, {"-contact_nu", "0.3"}, {"-contact_restitution", "0.5"}};
  PetscBool   set;
  char        ctype[64] = "hertz", wtype[64] = "";
  PetscFunctionBeginUser;
  for (auto &d : defaults) {
    PetscCall(PetscOptionsHasName(NULL, NULL, d[0], &set));
    if (!set) PetscCall(PetscOptionsSetValue(NULL, d[0], d[1]));
  }
  PetscCall(PetscOptionsGetString(NULL, NULL, "-contact_type", ctype, sizeof(ctype), &set));
  if (!set) PetscCall(PetscOptionsSetValue(NULL, "-contact_type", "hertz"));
  for (auto &d : hertz) {
    PetscCall(PetscOptionsHasName(NULL, NULL, d[0], &set));
    if (!set && !std::strcmp(ctype, "hertz")) PetscCall(PetscOptionsSetValue(NULL, d[0], d[1]));
  }
  PetscCall(PetscOptionsGetString(NULL, NULL, "-wall_type", wtype, sizeof(wtype), NULL));
  const bool box = !std::strcmp(wtype, "box");
  PetscCall(PetscOptionsHasName(NULL, NULL, "-wall_box_lo", &set));
  if (!set && box) PetscCall(PetscOptionsSetValue(NULL, "-wall_box_lo", "0,0,0"));
  PetscCall(PetscOptionsHasName(NULL, NULL, "-generator_lo", &set));
  if (!set) PetscCall(PetscOptionsSetValue(NULL, "-generator_lo", "0,0,0"));
  char gtype[64] = "";
  PetscCall(PetscOptionsGetString(NULL, NULL, "-generator_type", gtype, sizeof(gtype), NULL));
  PetscCall(PetscOptionsHasName(NULL, NULL, "-generator_jitter", &set));
  if (!set && !std::strcmp(gtype, "lattice")) PetscCall(PetscOptionsSetValue(NULL, "-generator_jitter", "0.5"));
  // Box and release region tall enough for the lattice of N grains of bounding radius r
  // (from the shapes already built, so any shape fits and a bad shape is reported as such).
  const double   h = 2.1 * r, L = 0.1;
  PetscCheck(L > 2 * r, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "The grains (bounding radius %g m) do not fit the %g m box of ex3", r, L);
  const PetscInt per_layer = (PetscInt)std::pow(std::floor((L - 2 * r) / h) + 1, 2);
  const double   H = (double)(ctx->n / per_layer + 2) * h + 2 * r;
  char           buf[128];
  PetscCall(PetscOptionsHasName(NULL, NULL, "-wall_box_hi", &set));
  if (!set && box) {
    PetscCall(PetscSNPrintf(buf, sizeof(buf), "%g,%g,%g", L, L, H + 0.01));
    PetscCall(PetscOptionsSetValue(NULL, "-wall_box_hi", buf));
  }
  PetscCall(PetscOptionsHasName(NULL, NULL, "-generator_hi", &set));
  if (!set) {
    PetscCall(PetscSNPrintf(buf, sizeof(buf), "%g,%g,%g", L, L, H));
    PetscCall(PetscOptionsSetValue(NULL, "-generator_hi", buf));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode Run(AppCtx *ctx)
{
  PetscFunctionBeginUser;
  Sim sim(PETSC_COMM_WORLD);
  {
    // The shape's own default radius is not this scene's: 2 mm unless given.
    PetscBool set, lib;
    char      type[64] = "sphere";
    PetscCall(PetscOptionsGetString(NULL, NULL, "-shape_type", type, sizeof(type), NULL));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-shape_library", &lib));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-shape_sphere_radius", &set));
    if (!set && !lib && !std::strcmp(type, "sphere")) PetscCall(PetscOptionsSetValue(NULL, "-shape_sphere_radius", "0.002"));
  }
  PetscCall(sim.AddShapesFromOptions(NULL));
  PetscCall(DefaultScene(ctx, sim.Shapes().MaxBoundingRadius()));
  PetscCall(sim.SetFromOptions());
  std::unique_ptr<Generator> gen;
  PetscCall(GeneratorCreate(PETSC_COMM_WORLD, NULL, &gen));
  PetscBool set;
  PetscCall(PetscOptionsHasName(NULL, NULL, "-generator_n", &set));
  if (!set) gen->SetCount(ctx->n);
  PetscCall(gen->Generate(sim));
  PetscCall(sim.SetUp());
  PetscCall(PetscOptionsHasName(NULL, NULL, "-sim_view", &set));
  if (set) PetscCall(sim.View(PETSC_VIEWER_STDOUT_WORLD));
  PetscCall(sim.Run());

  SimStats st;
  PetscCall(sim.Stats(&st));
  std::vector<ParticleRecord> parts;
  PetscCall(sim.Gather(parts));
  // Bed thickness: from the lowest particle bottom to the highest particle top.
  double top = -PETSC_MAX_REAL, floor = PETSC_MAX_REAL;
  for (auto &p : parts) {
    const double r = sim.Shapes()[p.shape].bounding_radius;
    top = std::max(top, p.x[2] + r), floor = std::min(floor, p.x[2] - r);
  }
  if (ctx->final_state[0]) PetscCall(sim.WriteStateCSV(ctx->final_state));
  json j;
  j["n_particles"]          = st.n_particles;
  j["steps"]                = sim.StepIndex(); // the step index reached (after -restart: counting the checkpoint's steps)
  j["wall_seconds"]         = sim.WallSeconds();
  j["final_kinetic_energy"] = st.kinetic;
  j["packing_height"]       = top - floor;
  j["contacts"]             = st.n_contacts;
  j["removed"]              = sim.Removed();
  j["dt"]                   = sim.Dt();
  j["narrow_evals"]         = st.narrow_evals; // node evaluations of the narrow phase over the run
  j["narrow_lists_built"]   = st.narrow_lists_built;
  j["narrow_lists_served"]  = st.narrow_lists_served;
  j["rank_particles"]       = st.rank_particles; // grains owned by each rank at the end (-domain_balance)
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  j["ranks"]                          = size;
  // Wall time of this run over the steps this run took (not the steps before a restart).
  j["seconds_per_particle_step"]      = sim.WallSeconds() / std::max<double>(1.0, (double)st.n_particles * sim.StepsTaken());
  PetscCall(SummaryWrite(PETSC_COMM_WORLD, j));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "deposited %" PetscInt_FMT " grains in %" PetscInt_FMT " steps (%.2f s, %.1f ns per particle-step): kinetic energy %.3e J, packing height %.4f m\n",
                        st.n_particles, sim.StepIndex(), sim.WallSeconds(), 1e9 * j["seconds_per_particle_step"].get<double>(), st.kinetic, top - floor));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  AppCtx ctx;
  PetscCall(ReefInitialize(&argc, &argv, NULL, help));
  PetscCall(ProcessOptions(&ctx));
  PetscCall(Run(&ctx));
  PetscCall(ReefFinalize());
  return 0;
}
