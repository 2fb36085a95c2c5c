// The scene of YADE's level-set discharge example (examples/levelSet/discharge.py,
// Duriez & Bonelli 2021, section 6) in ReefDEM, for a side-by-side timing:
// 1,000 superellipsoids of 5 shapes (longest half-length 1 cm), 2,000 surface
// nodes each, grids of 20 cells across the smallest extent, dropped into a
// 0.25 m square box under gravity; kn = 1e5 N/m, kt = 7e4 N/m, friction 25 deg,
// Cundall local damping 0.3, dt = 25 us. ReefDEM uses the feng law (YADE: a
// linear Cundall-Strack law on one contact point); particles start on a lattice
// (YADE: a random cloud) with the same column height.
// -positions FILE takes the centres from YADE's saved cloud (discharge.spheres:
// x y z r per line) and the orientations from its spaceRot(i, n) (z axis onto
// the i-th direction of a spiral), so both codes start from the same column
// (up to each template's own frame: ReefDEM sorts the axes by extent).
// -save FILE writes a checkpoint at the end; -restart FILE (Sim's option) then goes on
// from it, so that the flowing part of the run is timed alone (same scene options).
//   bench_ls_discharge [-nsteps 16000] [-chunk 4000] [-n 1000] [-nodes 2000] [-cells 20] [-cluster 32] [-precision double|float|int8] [-positions FILE] [-save FILE]
// (-cluster: nodes per culling cluster, as -shape_ls_cluster; another value reorders the
// nodes, so a -restart from a state saved with the default needs -restart_allow shapes.)
// Prints one line per chunk: ms per step (wall clock) and the contacts. Under
// valgrind --tool=callgrind --instr-atstart=no the steps alone are instrumented
// (the set-up, seconds of grid building, runs at native speed).
#include <reef/ls.hpp>
#include <reef/reef.hpp>

#include <cmath>
#include <fstream>
#if __has_include(<valgrind/callgrind.h>)
  #include <valgrind/callgrind.h>
#else
  #define CALLGRIND_START_INSTRUMENTATION
#endif
#include <sstream>

using namespace reef;

static PetscErrorCode Run()
{
  PetscInt nsteps = 16000, chunk = 4000, n = 1000, nodes = 2000, cells = 20;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-nsteps", &nsteps, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-chunk", &chunk, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-n", &n, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-nodes", &nodes, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-cells", &cells, NULL));
  PetscInt per_cluster = LSBuildSpec().nodes.per_cluster;
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-cluster", &per_cluster, NULL));
  PetscCheck(per_cluster > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-cluster (nodes per culling cluster) must be positive, got %d", (int)per_cluster);
  char pos[PETSC_MAX_PATH_LEN] = "", save[PETSC_MAX_PATH_LEN] = "";
  PetscCall(PetscOptionsGetString(NULL, NULL, "-positions", pos, sizeof(pos), NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-save", save, sizeof(save), NULL));
  const char *precs[] = {"double", "float", "int8"}; // storage of the grid values, as -shape_ls_precision
  PetscInt    iprec   = 0;
  PetscCall(PetscOptionsGetEList(NULL, NULL, "-precision", precs, 3, &iprec, NULL));
  PetscCheck(nsteps > 0 && chunk > 0 && n > 0 && nodes > 0 && cells >= 4, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-nsteps, -chunk, -n, -nodes must be positive and -cells >= 4; got %d %d %d %d %d", (int)nsteps, (int)chunk, (int)n, (int)nodes, (int)cells);
  const double base = 0.25, rcar = 0.01, kn = 1e5, kt = 7e4, mu = std::tan(25 * M_PI / 180), dt = 25e-6;
  const double eps[5][2] = {{0.1, 0.5}, {0.1, 1}, {1, 0.5}, {1.4, 1.2}, {0.4, 1.6}};
  const double rv[5][3]  = {{0.58, 1, 0.83}, {0.42, 1, 0.83}, {0.42, 1, 0.83}, {0.5, 0.7, 1.}, {0.4, 1., 0.8}};
  // The scene through the objects' setters; any of its options on the command line overrides them.
  const MPI_Comm comm = PETSC_COMM_WORLD;
  Sim            sim(comm);
  std::unique_ptr<ContactLaw> law;
  PetscCall(ContactLawCreateType(comm, NULL, CONTACT_FENG, &law));
  law->SetStiffness(kn, kt);
  law->SetFriction(mu);
  PetscCall(ContactLawSetFromOptions(*law));
  sim.SetContactLaw(std::move(law));
  std::unique_ptr<Integrator> integ;
  PetscCall(IntegratorCreateType(comm, NULL, INTEGRATOR_VERLET, &integ));
  integ->SetLocalDamping(0.3);
  PetscCall(IntegratorSetFromOptions(*integ));
  sim.SetIntegrator(std::move(integ));
  const double g[3] = {0, 0, -9.8};
  sim.SetDefaultGravity(g);
  sim.SetDefaultTimeStep(dt);
  // The column: YADE's cloud is about 0.9 m tall; the lattice below is as tall.
  const double rmax = rcar * std::sqrt(0.58 * 0.58 + 1 + 0.83 * 0.83), h = 2.1 * rmax;
  const int    per = (int)std::floor((base / 1.1 - 2 * rmax) / h) + 1;
  const double top = 1.2; // above YADE's cloud (0.93 m) and the lattice
  const double lo[3] = {-base / 2, -base / 2, 0}, hi[3] = {base / 2, base / 2, top};
  sim.SetDomain(lo, hi);
  std::unique_ptr<Wall> box;
  PetscCall(WallCreateType(comm, NULL, WALL_BOX, &box));
  WallBoxSetBounds(*box, lo, hi);
  PetscCall(WallBoxSetOpen(*box, {"zmax"}));
  PetscCall(WallSetFromOptions(*box));
  sim.SetWall(std::move(box));
  PetscCall(sim.SetFromOptions());
  sim.SetDefaultSteps(nsteps + 1);
  double t0 = MPI_Wtime();
  for (int s = 0; s < 5; ++s) {
    LSBuildSpec sp;
    sp.from = "superellipsoid", sp.axes = Vec3(rv[s][0], rv[s][1], rv[s][2]) * rcar, sp.epsE = eps[s][0], sp.epsN = eps[s][1];
    sp.cells = cells, sp.nodes.n = nodes, sp.precision = (LSPrecision)iprec, sp.nodes.per_cluster = per_cluster;
    std::shared_ptr<ShapeTemplate> t;
    PetscCall(LSTemplateCreate(PETSC_COMM_WORLD, sp, &t));
    PetscInt idx;
    PetscCall(sim.AddShape(t, &idx));
  }
  const double tbuild = MPI_Wtime() - t0;
  std::vector<ParticleRecord> parts;
  PetscMPIInt                 rank;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0) {
    uint64_t z = 88172645463325252ull;
    auto     U = [&]() { z ^= z << 13, z ^= z >> 7, z ^= z << 17; return (double)(z >> 11) * (1.0 / 9007199254740992.0); };
    std::vector<Eigen::Vector3d> xs;
    if (pos[0]) {
      std::ifstream in(pos);
      PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open -positions %s", pos);
      std::string line;
      while (std::getline(in, line)) {
        std::istringstream ls(line);
        double x, y, zz;
        if (ls >> x >> y >> zz) xs.emplace_back(x, y, zz);
      }
      PetscCheck((PetscInt)xs.size() >= n, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "-positions %s holds %d centres, fewer than -n %d", pos, (int)xs.size(), (int)n);
    }
    for (PetscInt i = 0; i < n; ++i) {
      ParticleRecord p;
      const int ix = (int)(i % per), iy = (int)((i / per) % per), iz = (int)(i / (per * per));
      p.shape = i % 5;
      p.x[0] = -base / 2.2 + rmax + ix * h, p.x[1] = -base / 2.2 + rmax + iy * h, p.x[2] = rmax + 0.005 + iz * h;
      Eigen::Quaterniond q(U() - 0.5, U() - 0.5, U() - 0.5, U() - 0.5);
      if (pos[0]) {
        for (int a = 0; a < 3; ++a) p.x[a] = xs[i][a];
        const double          phi = i * M_PI * (3 - std::sqrt(5.0)), th = std::acos(-1.0 + (2.0 * i + 1.0) / n);
        const Eigen::Vector3d v(std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi), std::cos(th));
        q = Eigen::Quaterniond(Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ().cross(v).normalized()));
      }
      q.normalize();
      p.q[0] = q.x(), p.q[1] = q.y(), p.q[2] = q.z(), p.q[3] = q.w();
      parts.push_back(p);
    }
  }
  PetscCall(sim.AddParticles(parts));
  PetscCall(sim.SetUp());
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "REEF_LS_BENCH setup: 5 templates in %.2f s; %d particles, %d nodes each, dt %g s (%.3f of the critical step)\n", tbuild, (int)n, (int)nodes, sim.Dt(),
                        sim.Dt() / sim.CriticalTimeStep()));
  CALLGRIND_START_INSTRUMENTATION;
  PetscCall(sim.Step());
  SimStats st0;
  PetscCall(sim.Stats(&st0));
  for (PetscInt done = 0; done < nsteps; done += chunk) {
    const double a = MPI_Wtime();
    for (PetscInt k = 0; k < chunk; ++k) PetscCall(sim.Step());
    const double b = MPI_Wtime();
    SimStats     st;
    PetscCall(sim.Stats(&st));
    // Per step over the chunk: node evaluations, node lists made and pair sides served from one.
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "REEF_LS_BENCH particles=%d nodes=%d step=%d contacts=%d ms_per_step=%.3f KE=%.4g evals=%.4g lists_built=%.4g lists_served=%.4g\n", (int)st.n_particles,
                          (int)nodes, (int)sim.StepIndex(), (int)st.n_contacts, 1e3 * (b - a) / chunk, st.kinetic, (st.narrow_evals - st0.narrow_evals) / chunk,
                          (st.narrow_lists_built - st0.narrow_lists_built) / chunk, (st.narrow_lists_served - st0.narrow_lists_served) / chunk));
    st0 = st;
  }
  if (save[0]) PetscCall(sim.WriteCheckpoint(save));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(ReefInitialize(&argc, &argv, NULL, "Level-set discharge scene of YADE's example, for timing"));
  PetscCall(Run());
  PetscCall(ReefFinalize());
  return 0;
}
