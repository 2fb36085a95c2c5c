static char help[] = "Single-particle impacts against a wall or an identical particle, for every shape type.\n\
  -impact_target wall|particle  what the particle hits (particle: an identical one at rest, free to move)\n\
  -impact_speed V               impact speed (m/s); for a particle target, the relative speed\n\
  -impact_angle DEG             angle of the velocity from the contact normal (degrees)\n\
  -impact_spin W                initial angular velocity about the y axis (rad/s)\n\
  -impact_gap G                 initial gap as a fraction of the bounding radius (default 1e-3; < 0: the bodies start overlapping)\n\
  -summary FILE                 JSON: contact_duration, max_overlap, max_normal_force, restitution_normal,\n\
                                restitution_tangential, rebound_angular_velocity, rebound_angle\n\
The contact normal is +z; the particle moves in the x-z plane. Gravity is off unless -gravity is given.\n";

#include <reef/reef.hpp>

#include <cmath>
#include <cstring>

using namespace reef;

struct AppCtx {
  char   target[16] = "wall";
  double speed = 1.0, angle = 0.0, spin = 0.0, gap = 1e-3;
};

static PetscErrorCode ProcessOptions(AppCtx *ctx)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Impact test options", "ex2");
  PetscCall(PetscOptionsString("-impact_target", "wall or particle", "ex2", ctx->target, ctx->target, sizeof(ctx->target), NULL));
  PetscCall(PetscOptionsReal("-impact_speed", "Impact speed (m/s)", "ex2", ctx->speed, &ctx->speed, NULL));
  PetscCall(PetscOptionsReal("-impact_angle", "Impact angle from the normal (degrees)", "ex2", ctx->angle, &ctx->angle, NULL));
  PetscCall(PetscOptionsReal("-impact_spin", "Initial angular velocity about y (rad/s)", "ex2", ctx->spin, &ctx->spin, NULL));
  PetscCall(PetscOptionsReal("-impact_gap", "Initial gap / bounding radius (< 0: start overlapping)", "ex2", ctx->gap, &ctx->gap, NULL));
  PetscOptionsEnd();
  PetscCheck(!std::strcmp(ctx->target, "wall") || !std::strcmp(ctx->target, "particle"), PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG,
             "-impact_target must be wall or particle, got \"%s\"", ctx->target);
  PetscCheck(ctx->speed > 0 && std::isfinite(ctx->speed), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_speed must be positive (m/s), got %g", ctx->speed);
  PetscCheck(ctx->gap > -1 && ctx->gap < 1, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_gap must be in (-1, 1) bounding radii, got %g", ctx->gap);
  PetscCheck(ctx->angle >= 0 && ctx->angle < 90, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_angle must be in [0, 90) degrees, got %g", ctx->angle);
  PetscFunctionReturn(0);
}

static PetscErrorCode Run(AppCtx *ctx)
{
  const bool wall = !std::strcmp(ctx->target, "wall");
  PetscFunctionBeginUser;
  // Scene defaults set on the objects; anything given on the command line wins.
  Sim          sim(PETSC_COMM_WORLD);
  const double g0[3] = {0, 0, 0};
  sim.SetDefaultGravity(g0);
  if (wall) { // the floor z = 0
    std::unique_ptr<Wall> plane;
    const double          p[3] = {0, 0, 0}, n[3] = {0, 0, 1};
    PetscCall(WallCreateType(PETSC_COMM_WORLD, NULL, WALL_PLANE, &plane));
    WallPlaneSetPlane(*plane, p, n);
    PetscCall(WallSetFromOptions(*plane));
    sim.SetWall(std::move(plane));
  }
  PetscCall(sim.SetFromOptions());
  PetscInt s;
  PetscCall(sim.AddShapeFromOptions(NULL, &s));
  const ShapeTemplate &t   = sim.Shapes()[s];
  const double         R   = t.bounding_radius, th = ctx->angle * M_PI / 180.0;
  const double         gap = ctx->gap * R;
  std::vector<ParticleRecord> parts;
  PetscMPIInt                 rank;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0) {
    ParticleRecord p;
    p.shape = s;
    p.x[2]  = wall ? R + gap : 2 * R + gap;
    p.v[0] = ctx->speed * std::sin(th), p.v[2] = -ctx->speed * std::cos(th);
    p.w[1] = ctx->spin;
    parts.push_back(p);
    if (!wall) {
      ParticleRecord b;
      b.shape = s;
      parts.push_back(b);
    }
  }
  PetscCall(sim.AddParticles(parts));
  // Default dt: 1 % of the critical step; default length: until the bodies separate.
  sim.SetDefaultTimeStepFraction(0.01);
  sim.SetDefaultSteps(100000000);
  sim.SetRecordContacts(true); // the step hook reads every contact
  PetscCall(sim.SetUp());

  // Contact start and end to a fraction of a step: extrapolate the overlap of
  // the first and last contact steps with the approach and separation speeds.
  const double vapp = ctx->speed * std::cos(th);
  double max_overlap = 0, max_fn = 0, t_start = -1, t_end = -1, t_last = -1, d_last = 0;
  bool   touching = false;
  PetscInt after = 0;
  sim.SetStepHook([&](Sim &S) -> PetscErrorCode {
    std::vector<PairReport> c;
    PetscFunctionBeginUser;
    PetscCall(S.Contacts(c));
    const bool now = !c.empty();
    if (now) {
      max_overlap   = std::max(max_overlap, c[0].depth);
      const double fn = std::fabs(c[0].f[0] * c[0].n[0] + c[0].f[1] * c[0].n[1] + c[0].f[2] * c[0].n[2]);
      max_fn = std::max(max_fn, fn);
    }
    if (now && !touching && t_start < 0) t_start = S.Time() - std::min(c[0].depth / vapp, S.Dt());
    if (now) t_last = S.Time(), d_last = c[0].depth;
    if (!now && touching) t_end = S.Time();
    touching = now;
    if (t_end > 0 && ++after > 10) S.RequestStop();
    PetscFunctionReturn(0);
  });
  PetscCall(sim.Run());
  PetscCheck(t_end > 0, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED, "The impact did not end within the run (t = %g s); raise -steps or -t_final", sim.Time());

  std::vector<ParticleRecord> now;
  PetscCall(sim.Gather(now));
  const ParticleRecord &a = now[0];
  double vn0 = -ctx->speed * std::cos(th), vt0 = ctx->speed * std::sin(th), vn1, vt1;
  if (wall) vn1 = a.v[2], vt1 = a.v[0];
  else vn1 = a.v[2] - now[1].v[2], vt1 = a.v[0] - now[1].v[0];
  if (std::fabs(vn1) > 0) t_end = t_last + std::min(d_last / std::fabs(vn1), sim.Dt());
  const double wmag = std::sqrt(a.w[0] * a.w[0] + a.w[1] * a.w[1] + a.w[2] * a.w[2]);
  json         j;
  j["shape_type"]               = t.type;
  j["impact_target"]            = ctx->target;
  j["impact_speed"]             = ctx->speed;
  j["impact_angle"]             = ctx->angle;
  j["dt"]                       = sim.Dt();
  j["critical_dt"]              = sim.CriticalTimeStep();
  j["mass"]                     = sim.ShapeMaterial(s).density * t.volume;
  j["radius"]                   = R;
  j["contact_duration"]         = t_end - t_start;
  j["max_overlap"]              = max_overlap;
  j["max_normal_force"]         = max_fn;
  j["restitution_normal"]       = -vn1 / vn0;
  j["restitution_tangential"]   = vt0 != 0 ? vt1 / vt0 : 0.0;
  j["rebound_angular_velocity"] = wmag;
  j["rebound_angle"]            = std::atan2(vt1, vn1) * 180.0 / M_PI;
  j["steps"]                    = sim.StepIndex();
  PetscCall(SummaryWrite(PETSC_COMM_WORLD, j));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "impact on %s: duration %.6e s, max overlap %.6e m, max normal force %.6e N, e_n %.6f, e_t %.6f, |w'| %.6e rad/s\n", ctx->target,
                        t_end - t_start, max_overlap, max_fn, -vn1 / vn0, vt0 != 0 ? vt1 / vt0 : 0.0, wmag));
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
