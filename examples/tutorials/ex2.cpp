static char help[] = "Single-particle impacts against a wall or a particle, for every shape type.\n\
  -impact_target wall|particle  what the particle hits (particle: one at rest, free to move)\n\
  -impact_speed V               impact speed (m/s); for a particle target, the relative speed\n\
  -impact_angle DEG             angle of the velocity from the contact normal (degrees)\n\
  -impact_normal_velocity VN    the velocity by components instead (m/s): approach speed along the normal ...\n\
  -impact_tangential_velocity VT  ... and the tangential velocity along +x (m/s, default 0)\n\
  -impact_spin W                initial angular velocity about the y axis (rad/s)\n\
  -impact_target_spin W         initial angular velocity of the target particle about y (rad/s)\n\
  -target_shape_type T ...      the target particle's own shape (-target_shape_*; default: the impactor's);\n\
                                -target_shape_material NAME gives it a material of -materials\n\
  -impact_gap G                 initial gap as a fraction of the bounding radius (default 1e-3; < 0: the bodies start overlapping)\n\
  -impact_csv FILE              time series of the contact: time, overlap, normal and tangential force on the impactor\n\
  -summary FILE                 JSON: contact_duration, max_overlap, max_normal_force, restitution_normal,\n\
                                restitution_tangential, rebound_angular_velocity, rebound_angle, and the\n\
                                velocities after the impact (velocity, angular_velocity, target_*,\n\
                                contact_tangential_velocity_before/_after, rebound_contact_angle)\n\
The contact normal is +z; the particle moves in the x-z plane, above the wall or the target. The contact\n\
point's tangential velocity is v_x - R w_y for the impactor and v_x + R2 w_y for the target.\n\
Gravity is off unless -gravity is given.\n";

#include <reef/reef.hpp>

#include <cmath>
#include <cstring>
#include <sstream>

using namespace reef;

struct AppCtx {
  char   target[16] = "wall";
  double speed = 1.0, angle = 0.0, spin = 0.0, gap = 1e-3;
  double vn = 0, vt = 0, target_spin = 0; // approach speed and tangential velocity (from -impact_speed/-impact_angle or given)
  bool   target_shape = false;            // -target_shape_type given
  char   csv[PETSC_MAX_PATH_LEN] = "";
};

static PetscErrorCode ProcessOptions(AppCtx *ctx)
{
  PetscBool speed_set, angle_set, vn_set, vt_set, tspin_set, tshape_set;
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Impact test options", "ex2");
  PetscCall(PetscOptionsString("-impact_target", "wall or particle", "ex2", ctx->target, ctx->target, sizeof(ctx->target), NULL));
  PetscCall(PetscOptionsReal("-impact_speed", "Impact speed (m/s)", "ex2", ctx->speed, &ctx->speed, &speed_set));
  PetscCall(PetscOptionsReal("-impact_angle", "Impact angle from the normal (degrees)", "ex2", ctx->angle, &ctx->angle, &angle_set));
  PetscCall(PetscOptionsReal("-impact_normal_velocity", "Approach speed along the normal (m/s); with -impact_tangential_velocity, replaces -impact_speed/-impact_angle", "ex2", ctx->vn, &ctx->vn, &vn_set));
  PetscCall(PetscOptionsReal("-impact_tangential_velocity", "Tangential velocity along +x (m/s)", "ex2", ctx->vt, &ctx->vt, &vt_set));
  PetscCall(PetscOptionsReal("-impact_spin", "Initial angular velocity about y (rad/s)", "ex2", ctx->spin, &ctx->spin, NULL));
  PetscCall(PetscOptionsReal("-impact_target_spin", "Initial angular velocity of the target particle about y (rad/s)", "ex2", ctx->target_spin, &ctx->target_spin, &tspin_set));
  PetscCall(PetscOptionsReal("-impact_gap", "Initial gap / bounding radius (< 0: start overlapping)", "ex2", ctx->gap, &ctx->gap, NULL));
  PetscCall(PetscOptionsString("-impact_csv", "Time series of the contact (CSV)", "ex2", ctx->csv, ctx->csv, sizeof(ctx->csv), NULL));
  PetscOptionsEnd();
  PetscCall(PetscOptionsHasName(NULL, "target_", "-shape_type", &tshape_set));
  ctx->target_shape = tshape_set;
  const bool wall = !std::strcmp(ctx->target, "wall");
  PetscCheck(wall || !std::strcmp(ctx->target, "particle"), PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "-impact_target must be wall or particle, got \"%s\"", ctx->target);
  PetscCheck(ctx->gap > -1 && ctx->gap < 1, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_gap must be in (-1, 1) bounding radii, got %g", ctx->gap);
  PetscCheck(std::isfinite(ctx->spin), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_spin must be a finite angular velocity (rad/s), got %g", ctx->spin);
  PetscCheck(std::isfinite(ctx->target_spin), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_target_spin must be a finite angular velocity (rad/s), got %g", ctx->target_spin);
  PetscCheck(!wall || !tspin_set, PETSC_COMM_WORLD, PETSC_ERR_ARG_INCOMP, "-impact_target_spin needs -impact_target particle (a wall does not spin)");
  PetscCheck(!wall || !tshape_set, PETSC_COMM_WORLD, PETSC_ERR_ARG_INCOMP, "-target_shape_type needs -impact_target particle (the wall is a plane: its material is -wall_E, -wall_nu)");
  if (vn_set || vt_set) { // the velocity by components
    PetscCheck(!speed_set && !angle_set, PETSC_COMM_WORLD, PETSC_ERR_ARG_INCOMP,
               "Give the impact velocity either as -impact_speed/-impact_angle or as -impact_normal_velocity/-impact_tangential_velocity, not both");
    PetscCheck(vn_set, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "-impact_tangential_velocity needs -impact_normal_velocity (the approach speed, m/s)");
    PetscCheck(ctx->vn > 0 && std::isfinite(ctx->vn), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_normal_velocity must be a positive approach speed (m/s), got %g", ctx->vn);
    PetscCheck(std::isfinite(ctx->vt), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_tangential_velocity must be finite (m/s), got %g", ctx->vt);
    ctx->speed = std::hypot(ctx->vn, ctx->vt), ctx->angle = std::atan2(ctx->vt, ctx->vn) * 180.0 / M_PI;
  } else {
    PetscCheck(ctx->speed > 0 && std::isfinite(ctx->speed), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_speed must be positive (m/s), got %g", ctx->speed);
    PetscCheck(ctx->angle >= 0 && ctx->angle < 90, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-impact_angle must be in [0, 90) degrees, got %g", ctx->angle);
    const double th = ctx->angle * M_PI / 180.0;
    ctx->vn = ctx->speed * std::cos(th), ctx->vt = ctx->speed * std::sin(th);
  }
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
  PetscInt s, s2;
  PetscCall(sim.AddShapeFromOptions(NULL, &s));
  s2 = s;
  if (ctx->target_shape) PetscCall(sim.AddShapeFromOptions("target_", &s2));
  const double R = sim.Shapes()[s].bounding_radius, R2 = wall ? 0 : sim.Shapes()[s2].bounding_radius;
  const double gap = ctx->gap * R;
  std::vector<ParticleRecord> parts;
  PetscMPIInt                 rank;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0) {
    ParticleRecord p;
    p.shape = s;
    p.x[2]  = R + R2 + gap;
    p.v[0] = ctx->vt, p.v[2] = -ctx->vn;
    p.w[1] = ctx->spin;
    parts.push_back(p);
    if (!wall) {
      ParticleRecord b;
      b.shape = s2;
      b.w[1]  = ctx->target_spin;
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
  const double vapp = ctx->vn;
  double max_overlap = 0, max_fn = 0, t_start = -1, t_end = -1, t_last = -1, d_last = 0;
  bool   touching = false;
  PetscInt after = 0;
  std::ostringstream series; // -impact_csv: forces on the impactor (the wall's pair has it as B, a particle pair as A)
  series.precision(10);
  series << "time_s,overlap_m,normal_force_N,tangential_force_N\n";
  sim.SetStepHook([&](Sim &S) -> PetscErrorCode {
    std::vector<PairReport> c;
    PetscFunctionBeginUser;
    PetscCall(S.Contacts(c));
    const bool now = !c.empty();
    if (now) {
      max_overlap   = std::max(max_overlap, c[0].depth);
      const double fn = std::fabs(c[0].f[0] * c[0].n[0] + c[0].f[1] * c[0].n[1] + c[0].f[2] * c[0].n[2]);
      max_fn = std::max(max_fn, fn);
      if (ctx->csv[0]) series << S.Time() << "," << c[0].depth << "," << fn << "," << (wall ? c[0].f[0] : -c[0].f[0]) << "\n";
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
  if (ctx->csv[0]) PetscCall(WriteFileAtomic(PETSC_COMM_WORLD, ctx->csv, series.str()));

  std::vector<ParticleRecord> now;
  PetscCall(sim.Gather(now));
  const ParticleRecord &a = now[0];
  const ParticleRecord  b = wall ? ParticleRecord() : now[1]; // a wall: at rest, no spin
  // Relative velocities of the impactor to the target: centres, and the contact points (tangential, along x).
  const double vn0 = -ctx->vn, vt0 = ctx->vt, vn1 = a.v[2] - b.v[2], vt1 = a.v[0] - b.v[0];
  // Lever arms: the equivalent spheres' radii (an LS or SH sphere's bounding radius lies outside its surface).
  const double Rc = 0.5 * sim.Shapes()[s].equivalent_diameter, Rc2 = wall ? 0 : 0.5 * sim.Shapes()[s2].equivalent_diameter;
  const double vc0 = ctx->vt - Rc * ctx->spin - Rc2 * ctx->target_spin, vc1 = vt1 - Rc * a.w[1] - Rc2 * b.w[1];
  if (std::fabs(vn1) > 0) t_end = t_last + std::min(d_last / std::fabs(vn1), sim.Dt());
  const double wmag = std::sqrt(a.w[0] * a.w[0] + a.w[1] * a.w[1] + a.w[2] * a.w[2]);
  json         j;
  j["shape_type"]               = sim.Shapes()[s].type;
  j["impact_target"]            = ctx->target;
  j["impact_speed"]             = ctx->speed;
  j["impact_angle"]             = ctx->angle;
  j["impact_normal_velocity"]   = ctx->vn;
  j["impact_tangential_velocity"] = ctx->vt;
  j["dt"]                       = sim.Dt();
  j["critical_dt"]              = sim.CriticalTimeStep();
  j["mass"]                     = sim.ShapeMaterial(s).density * sim.Shapes()[s].volume;
  j["radius"]                   = R;
  j["equivalent_radius"]        = Rc;
  j["contact_duration"]         = t_end - t_start;
  j["max_overlap"]              = max_overlap;
  j["max_normal_force"]         = max_fn;
  j["restitution_normal"]       = -vn1 / vn0;
  j["restitution_tangential"]   = vt0 != 0 ? vt1 / vt0 : 0.0;
  j["rebound_angular_velocity"] = wmag;
  j["rebound_angle"]            = std::atan2(vt1, vn1) * 180.0 / M_PI;
  j["velocity"]                 = {a.v[0], a.v[1], a.v[2]};
  j["angular_velocity"]         = {a.w[0], a.w[1], a.w[2]};
  j["contact_tangential_velocity_before"] = vc0;
  j["contact_tangential_velocity_after"]  = vc1;
  j["rebound_contact_angle"]    = std::atan2(vc1, vn1) * 180.0 / M_PI; // of the contact point's velocity
  if (!wall) {
    j["target_radius"]           = R2;
    j["target_equivalent_radius"] = Rc2;
    j["target_mass"]             = sim.ShapeMaterial(s2).density * sim.Shapes()[s2].volume;
    j["target_velocity"]         = {b.v[0], b.v[1], b.v[2]};
    j["target_angular_velocity"] = {b.w[0], b.w[1], b.w[2]};
  }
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
