// ContactLaw registry and the helpers shared by every law.
#include <reef/private/narrowphase.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace reef {

static Registry        ContactLawList;
static ShapeKindOps    KindOps[(int)ShapeKind::Count];

PetscErrorCode ContactLawRegister(const char name[], ContactLawCreateFn create)
{
  PetscFunctionBegin;
  PetscCall(ContactLawList.Add(name, (void (*)(void))create));
  PetscFunctionReturn(0);
}

PetscErrorCode ContactLawCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<ContactLaw> *law)
{ return ObjectCreate(comm, prefix, "-contact_type", CONTACT_LINEAR, "Contact law", ContactLawList, law); }

PetscErrorCode ContactLawCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<ContactLaw> *law)
{ return ObjectCreateType(comm, prefix, "-contact_type", deftype, "Contact law", ContactLawList, law); }

PetscErrorCode ContactLawSetFromOptions(ContactLaw &law)
{ return ObjectSetFromOptions(law, "Contact law"); }

PetscErrorCode NarrowPhaseRegisterKind(ShapeKind kind, const ShapeKindOps &ops)
{
  PetscFunctionBegin;
  PetscCheck((int)kind >= 0 && kind < ShapeKind::Count, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Unknown shape kind %d", (int)kind);
  KindOps[(int)kind] = ops;
  PetscFunctionReturn(0);
}

PetscErrorCode NarrowPhaseRegisterKernel(ShapeKind kind, IntrudeKernelFn fn)
{
  ShapeKindOps ops;
  ops.kernel = fn;
  return NarrowPhaseRegisterKind(kind, ops);
}

PetscErrorCode NarrowReachFromOptions(MPI_Comm comm, NarrowReach *r)
{
  PetscFunctionBegin;
  PetscOptionsBegin(comm, NULL, "Narrow-phase node lists (-narrow_coherence)", "Sim");
  PetscCall(PetscOptionsReal("-narrow_reach_steps", "Steps of relative motion a pair's node list is made for", "Sim", r->steps, &r->steps, NULL));
  PetscCall(PetscOptionsReal("-narrow_reach_floor", "Least reach of a new list, a fraction of the bounding radius", "Sim", r->floor, &r->floor, NULL));
  PetscCall(PetscOptionsReal("-narrow_reach_cap", "Largest reach of a list, a fraction of the bounding radius", "Sim", r->cap, &r->cap, NULL));
  PetscOptionsEnd();
  PetscCheck(r->steps > 0 && std::isfinite(r->steps), comm, PETSC_ERR_ARG_OUTOFRANGE, "-narrow_reach_steps must be a positive number of steps, got %g", r->steps);
  PetscCheck(r->floor > 0 && r->floor <= r->cap && r->cap <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-narrow_reach_floor and -narrow_reach_cap are fractions of the bounding radius with 0 < floor <= cap <= 1, got %g and %g", r->floor, r->cap);
  PetscFunctionReturn(0);
}

const ShapeKindOps &NarrowPhaseKindOps(ShapeKind kind) { return KindOps[(int)kind]; }
IntrudeKernelFn     NarrowPhaseGetKernel(ShapeKind kind) { return KindOps[(int)kind].kernel; }

PetscErrorCode ContactLaw::MaxDepthOption(PetscOptionItems *PetscOptionsObject)
{
  PetscFunctionBegin;
  PetscCall(PetscOptionsReal("-contact_max_depth", "Largest overlap, as a fraction of the smaller particle's size, before the step is refused", "ContactLaw", max_depth_,
                             &max_depth_, NULL));
  PetscCheck(max_depth_ > 0 && max_depth_ <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_max_depth must be in (0, 1] (a fraction of the particle size), got %g", prefix_.c_str(),
             max_depth_);
  char buf[16] = "deepest";
  PetscCall(PetscOptionsString("-contact_point_depth", "Depth of a non-spherical pair: deepest (deepest node) | smooth (conservative pair potential; faces rest and stick, docs/contact.md)", "ContactLaw",
                               buf, buf, sizeof buf, NULL));
  PetscCheck(!std::strcmp(buf, "deepest") || !std::strcmp(buf, "smooth"), comm_, PETSC_ERR_ARG_WRONG, "-%scontact_point_depth %s; valid values are deepest, smooth", prefix_.c_str(), buf);
  smooth_depth_ = !std::strcmp(buf, "smooth");
  PetscFunctionReturn(0);
}

PetscErrorCode ContactLaw::CheckDepth(double ratio, int64_t gid_a, int64_t gid_b, PetscInt step) const
{
  PetscFunctionBegin;
  if (!(ratio > max_depth_)) PetscFunctionReturn(0); // NaN falls through to the state check
  if (gid_a < 0)
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
            "Contact law %s at step %" PetscInt_FMT ": particle %" PetscInt64_FMT " overlaps wall plane %" PetscInt64_FMT " by %g of its size (limit -contact_max_depth %g): the time step is "
            "too large for this impact (or the particle was placed inside the wall); lower -dt",
            type_.c_str(), step, (PetscInt64)gid_b, (PetscInt64)(-1 - gid_a), ratio, max_depth_);
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
          "Contact law %s at step %" PetscInt_FMT ": particles %" PetscInt64_FMT " and %" PetscInt64_FMT " overlap by %g of the smaller size (limit -contact_max_depth %g): the time step is too "
          "large for this impact (they would pass through each other), or they were placed overlapping; lower -dt",
          type_.c_str(), step, (PetscInt64)gid_a, (PetscInt64)gid_b, ratio, max_depth_);
}

void ContactHistory::Prune(PetscInt step)
{
  for (auto it = map_.begin(); it != map_.end();) {
    if (it->second.stamp < step) it = map_.erase(it);
    else ++it;
  }
}

void TangentialUpdate(double s[3], const double n[3], const double vr[3], double dt, double kt, double fn, double mu, double ft[3], double ct)
{
  // Carry the spring onto the current contact plane, keeping its length (the
  // plane rotates with the particles; PFC tracks the same two components).
  const double len0 = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  const double sn   = s[0] * n[0] + s[1] * n[1] + s[2] * n[2];
  for (int k = 0; k < 3; ++k) s[k] -= sn * n[k];
  const double len1 = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  if (len1 > 0)
    for (int k = 0; k < 3; ++k) s[k] *= len0 / len1;
  // Incremental elastic force (eq. 10-11) from the tangential relative velocity.
  const double vn = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2];
  for (int k = 0; k < 3; ++k) s[k] -= kt * (vr[k] - vn * n[k]) * dt;
  // Coulomb cap (eq. 12-14): sliding, the force is mu fn exactly.
  const double fs = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]), fmax = mu * (fn > 0 ? fn : 0);
  if (fs > fmax) {
    const double c = fs > 0 ? fmax / fs : 0;
    for (int k = 0; k < 3; ++k) s[k] *= c, ft[k] = s[k];
    return;
  }
  // Sticking: the spring and its dashpot, together within mu fn.
  double f2 = 0;
  for (int k = 0; k < 3; ++k) ft[k] = s[k] - ct * (vr[k] - vn * n[k]), f2 += ft[k] * ft[k];
  if (f2 > fmax * fmax) {
    const double c = fmax / std::sqrt(f2);
    for (int k = 0; k < 3; ++k) ft[k] *= c;
  }
}

void PairWrenchDamping(ContactHistoryEntry &e, const BodyState &A, const BodyState &B, const double Fe[3], const double Te[3], double K, double mstar, double zeta, double dt,
                       double Fd[3], double Td[3])
{
  // The explicit step damps stably only while sqrt(1 + zeta^2) - zeta >= a, a = omega dt / 2
  // (central differences with a lagged dashpot); a stiff face (under feng ~80 kn at c_s 100)
  // may be near that limit at the step the user chose, so zeta is capped at (1 - a^2) / (2a).
  double c = 0;
  if (zeta > 0 && K > 0 && mstar > 0) {
    const double inv_w = std::sqrt(mstar / K), a = 0.5 * dt / inv_w;
    const double z     = a < 1 ? std::min(zeta, 0.9 * (1 - a * a) / (2 * a)) : 0;
    c                  = 2 * z * inv_w / dt;
  }
  for (int k = 0; k < 3; ++k) {
    const double f0 = e.has_wrench ? e.wrench[k] : 0, t0 = e.has_wrench ? e.wrench[3 + k] : 0;
    Fd[k] = c * (Fe[k] - f0), Td[k] = c * (Te[k] - t0);
    e.wrench[k] = Fe[k], e.wrench[3 + k] = Te[k];
  }
  e.has_wrench = true;
  // dW/dt also holds the turning of the lever arms (the geometric stiffness),
  // which is negative where a grain balances on an edge or rocks on a curved
  // face: there c dW/dt would feed the motion. A dashpot never does work on
  // the pair, so a wrench whose power on the relative motion of B is positive
  // is dropped. Relative twist of B at its centroid: v_B - v_A - w_A x (x_B - x_A), w_B - w_A.
  const double r[3]  = {B.x[0] - A.x[0], B.x[1] - A.x[1], B.x[2] - A.x[2]};
  const double vr[3] = {B.v[0] - A.v[0] - (A.w[1] * r[2] - A.w[2] * r[1]), B.v[1] - A.v[1] - (A.w[2] * r[0] - A.w[0] * r[2]),
                        B.v[2] - A.v[2] - (A.w[0] * r[1] - A.w[1] * r[0])};
  double       P = 0;
  for (int k = 0; k < 3; ++k) P += Fd[k] * vr[k] + Td[k] * (B.w[k] - A.w[k]);
  if (P > 0)
    for (int k = 0; k < 3; ++k) Fd[k] = 0, Td[k] = 0;
}

bool ReducePairToPoint(const ContactPair &pr, const Intrusions &rec, PointContact *pc, bool smooth)
{
  if (pr.analytic) { // one exact record, or none when apart
    if (pr.end[0] == pr.begin[0]) return false;
    const PetscInt r = pr.begin[0];
    pc->d            = rec.d[r];
    for (int k = 0; k < 3; ++k) pc->n[k] = rec.n[3 * r + k], pc->p[k] = rec.p[3 * r + k];
    return true;
  }
  double dmax[2] = {0, 0}, sw = 0, sw2 = 0, n[3] = {0, 0, 0}, p[3] = {0, 0, 0};
  bool   any[2] = {false, false};
  for (int dir = 0; dir < 2; ++dir)
    for (PetscInt r = pr.begin[dir]; r < pr.end[dir]; ++r) {
      const double wd = rec.w[r] * rec.d[r];
      any[dir]        = true;
      dmax[dir]       = std::max(dmax[dir], rec.d[r]);
      sw += wd, sw2 += wd * rec.d[r];
      for (int k = 0; k < 3; ++k) n[k] += wd * rec.n[3 * r + k], p[k] += wd * rec.p[3 * r + k];
    }
  if (!any[0] && !any[1]) return false;
  const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(nn > 0) || !(sw > 0)) return false;
  pc->d = smooth ? 1.5 * sw2 / sw : (any[0] && any[1] ? 0.5 * (dmax[0] + dmax[1]) : (any[0] ? dmax[0] : dmax[1]));
  for (int k = 0; k < 3; ++k) pc->n[k] = n[k] / nn, pc->p[k] = p[k] / sw;
  return true;
}

} // namespace reef
