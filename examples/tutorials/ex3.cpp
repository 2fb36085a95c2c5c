static char help[] = "Gravity deposition of N grains into a box (spheres of 2 mm by default; any -shape_type or -shape_library).\n\
  -n_particles N       number of grains (default 1000)\n\
  -final_state FILE    CSV of every particle at the end, sorted by global id: gid, x, v, omega, quaternion x,y,z,w, shape\n\
  -summary FILE        JSON: n_particles, steps, wall_seconds, final_kinetic_energy, packing_height, contacts,\n\
                       narrow_evals (node evaluations of this run), narrow_lists_built, narrow_lists_served,\n\
                       rank_particles (grains owned by each rank at the end), asleep and sleep_pairs_skipped (-sleep_velocity)\n\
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
// LIGGGHTS peer scene. The driver sets these values on the objects it makes
// (PETSc style: create, set, then set from options); every option given on the
// command line or in a file overrides them, and a value a chosen type does not
// have (the sphere radius with -shape_type ls, the Hertz moduli with -contact_type
// feng) is simply not set.
static PetscErrorCode Run(AppCtx *ctx)
{
  const MPI_Comm comm = PETSC_COMM_WORLD;
  PetscFunctionBeginUser;
  Sim sim(comm);
  {
    std::unique_ptr<Shape> shape; // used unless -shape_library names a file
    PetscCall(ShapeCreateType(comm, NULL, SHAPE_SPHERE, &shape));
    ShapeSphereSetRadius(*shape, 0.002);
    PetscCall(sim.AddShapesFromOptions(NULL, std::move(shape)));
  }
  sim.SetDefaultDensity(2500);
  sim.SetDefaultTimeStep(1e-5);
  sim.SetDefaultFinalTime(0.3);
  std::unique_ptr<ContactLaw> law;
  PetscCall(ContactLawCreateType(comm, NULL, CONTACT_HERTZ, &law));
  law->SetFriction(0.5);
  law->SetElasticModuli(1e7, 0.3);
  law->SetRestitution(0.5);
  PetscCall(ContactLawSetFromOptions(*law));
  sim.SetContactLaw(std::move(law));
  // Box and release region tall enough for the lattice of N grains of bounding radius r
  // (from the shapes already built, so any shape fits and a bad shape is reported as such).
  const double r = sim.Shapes().MaxBoundingRadius(), h = 2.1 * r, L = 0.1;
  PetscCheck(L > 2 * r, comm, PETSC_ERR_ARG_OUTOFRANGE, "The grains (bounding radius %g m) do not fit the %g m box of ex3", r, L);
  const PetscInt per_layer = (PetscInt)std::pow(std::floor((L - 2 * r) / h) + 1, 2);
  const double   H = (double)(ctx->n / per_layer + 2) * h + 2 * r;
  {
    std::unique_ptr<Wall> box;
    const double          lo[3] = {0, 0, 0}, hi[3] = {L, L, H + 0.01};
    PetscCall(WallCreateType(comm, NULL, WALL_BOX, &box));
    WallBoxSetBounds(*box, lo, hi);
    PetscCall(WallSetFromOptions(*box));
    sim.SetWall(std::move(box));
  }
  PetscCall(sim.SetFromOptions());
  std::unique_ptr<Generator> gen;
  {
    const double lo[3] = {0, 0, 0}, hi[3] = {L, L, H};
    PetscCall(GeneratorCreateType(comm, NULL, GENERATOR_LATTICE, &gen));
    gen->SetRegion(lo, hi);
    gen->SetCount(ctx->n); // -generator_n overrides -n_particles
    GeneratorLatticeSetJitter(*gen, 0.5);
    PetscCall(GeneratorSetFromOptions(*gen));
  }
  PetscCall(gen->Generate(sim));
  PetscCall(sim.SetUp());
  PetscBool set;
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
  j["asleep"]               = st.n_asleep;         // frozen at the end (-sleep_velocity)
  j["sleep_pairs_skipped"]  = st.sleep_pairs_skipped; // pair evaluations the frozen pairs saved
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
  PetscCall(FileOptionRegister("-final_state", FileRole::Out)); // checked with the run's other files
  PetscCall(ReefInitialize(&argc, &argv, NULL, help));
  PetscCall(ProcessOptions(&ctx));
  PetscCall(Run(&ctx));
  PetscCall(ReefFinalize());
  return 0;
}
