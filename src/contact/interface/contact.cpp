// ContactLaw registry and the helpers shared by every law.
#include <reef/private/narrowphase.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace reef {

static Registry ContactLawList;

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

PetscErrorCode ContactLaw::SetFromOptions(PetscOptionItems *PetscOptionsObject)
{
  PetscFunctionBegin;
  PetscOptionsHeadBegin(PetscOptionsObject, "Contact law options of every type");
  PetscCall(PetscOptionsReal("-contact_mu", "Coulomb friction coefficient", "ContactLaw", mu_, &mu_, NULL));
  PetscCall(PetscOptionsReal("-contact_damping_ratio", "Normal damping ratio zeta of the contact dashpot (0 <= zeta < 1)", "ContactLaw", zeta_, &zeta_, NULL));
  PetscOptionsHeadEnd();
  PetscCall(SetFromOptionsType(PetscOptionsObject));
  PetscOptionsHeadBegin(PetscOptionsObject, "Contact law options of every type (tangential, rolling)");
  if (DefaultKt() >= 0) {
    if (!kt_set_) kt_ = DefaultKt();
    PetscCall(PetscOptionsReal("-contact_kt", "Tangential stiffness of a contact (N/m), default 2/7 kn", "ContactLaw", kt_, &kt_, NULL));
  }
  if (PointLaw()) PetscCall(MaxDepthOption(PetscOptionsObject));
  PetscCall(TangentialStiffnessOption(PetscOptionsObject));
  PetscCall(RollingOptions(PetscOptionsObject));
  PetscOptionsHeadEnd();
  PetscFunctionReturn(0);
}

PetscErrorCode ContactLaw::CheckCommon() const
{
  PetscFunctionBegin;
  PetscCheck(mu_ >= 0 && std::isfinite(mu_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_mu must be >= 0, got %g", prefix_.c_str(), mu_);
  PetscCheck(zeta_ >= 0 && zeta_ < 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_damping_ratio must be in [0, 1), got %g", prefix_.c_str(), zeta_);
  PetscCheck(DefaultKt() < 0 || (kt_ >= 0 && std::isfinite(kt_)), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_kt must be >= 0 N/m, got %g", prefix_.c_str(), kt_);
  PetscFunctionReturn(0);
}

PetscErrorCode ContactLaw::MaxDepthOption(PetscOptionItems *PetscOptionsObject)
{
  PetscFunctionBegin;
  PetscCall(PetscOptionsReal("-contact_max_depth", "Largest overlap, as a fraction of the smaller particle's size, before the step is refused", "ContactLaw", max_depth_,
                             &max_depth_, NULL));
  PetscCheck(max_depth_ > 0 && max_depth_ <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_max_depth must be in (0, 1] (a fraction of the particle size), got %g", prefix_.c_str(),
             max_depth_);
  char buf[16] = "smooth";
  PetscCall(PetscOptionsString("-contact_point_depth", "Depth of a non-spherical pair: smooth (conservative pair potential; faces rest and stick, docs/contact.md) | deepest (deepest node)", "ContactLaw",
                               buf, buf, sizeof buf, NULL));
  PetscCheck(!std::strcmp(buf, "deepest") || !std::strcmp(buf, "smooth"), comm_, PETSC_ERR_ARG_WRONG, "-%scontact_point_depth %s; valid values are deepest, smooth", prefix_.c_str(), buf);
  smooth_depth_ = !std::strcmp(buf, "smooth");
  PetscFunctionReturn(0);
}

PetscErrorCode ContactLaw::RollingOptions(PetscOptionItems *PetscOptionsObject)
{
  const char *types[] = {"none", "constant", "epsd"};
  PetscInt    t       = (PetscInt)rolling_.type;
  PetscBool   muset = PETSC_FALSE, krset = PETSC_FALSE, etaset = PETSC_FALSE;
  PetscFunctionBegin;
  PetscCall(PetscOptionsEList("-contact_rolling_type", "Rolling resistance: none | constant (torque mu_r R_r F_n against the relative rolling) | epsd (elastic-plastic spring-dashpot)",
                              "ContactLaw", types, 3, types[t], &t, NULL));
  PetscCall(PetscOptionsReal("-contact_rolling_mu", "Rolling resistance coefficient mu_r (>= 0; the couple is at most mu_r R_r F_n)", "ContactLaw", rolling_.mu, &rolling_.mu, &muset));
  PetscCall(PetscOptionsReal("-contact_rolling_kr", "epsd: rolling stiffness k_r (N m/rad); 0: 2.25 k_n mu_r^2 R_r^2 of each contact", "ContactLaw", rolling_.kr, &rolling_.kr, &krset));
  PetscCall(PetscOptionsReal("-contact_rolling_damping", "epsd: damping ratio eta_r of the rolling dashpot 2 eta_r sqrt(I_r k_r), in [0, 1]", "ContactLaw", rolling_.eta, &rolling_.eta,
                             &etaset));
  rolling_.type = (RollingType)t;
  PetscCheck(std::isfinite(rolling_.mu) && rolling_.mu >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_rolling_mu must be a finite number >= 0, got %g", prefix_.c_str(), rolling_.mu);
  PetscCheck(std::isfinite(rolling_.kr) && rolling_.kr >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_rolling_kr must be >= 0 N m/rad (0: 2.25 k_n mu_r^2 R_r^2), got %g",
             prefix_.c_str(), rolling_.kr);
  PetscCheck(rolling_.eta >= 0 && rolling_.eta <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_rolling_damping must be in [0, 1], got %g", prefix_.c_str(), rolling_.eta);
  PetscCheck(rolling_.type == RollingType::None || rolling_.mu > 0, comm_, PETSC_ERR_ARG_WRONG,
             "-%scontact_rolling_type %s needs -%scontact_rolling_mu > 0 (the couple is at most mu_r R_r F_n)", prefix_.c_str(), types[t], prefix_.c_str());
  PetscCheck(rolling_.type == RollingType::Epsd || !(krset || etaset), comm_, PETSC_ERR_ARG_INCOMP,
             "-%scontact_rolling_kr and -%scontact_rolling_damping belong to -%scontact_rolling_type epsd (the type is %s)", prefix_.c_str(), prefix_.c_str(), prefix_.c_str(), types[t]);
  if (rolling_.type == RollingType::None && muset && rolling_.mu > 0)
    PetscCall(PetscInfo(NULL, "-contact_rolling_mu %g without -contact_rolling_type: no rolling resistance\n", rolling_.mu));
  PetscFunctionReturn(0);
}

PetscErrorCode ContactLaw::ViewRolling(PetscViewer v) const
{
  PetscFunctionBegin;
  if (rolling_.type == RollingType::Constant) PetscCall(PetscViewerASCIIPrintf(v, "  rolling resistance constant: mu_r %g\n", rolling_.mu));
  if (rolling_.type == RollingType::Epsd) {
    if (rolling_.kr > 0) PetscCall(PetscViewerASCIIPrintf(v, "  rolling resistance epsd: mu_r %g, k_r %g N m/rad, damping ratio %g\n", rolling_.mu, rolling_.kr, rolling_.eta));
    else PetscCall(PetscViewerASCIIPrintf(v, "  rolling resistance epsd: mu_r %g, k_r 2.25 k_n mu_r^2 R_r^2 per contact, damping ratio %g\n", rolling_.mu, rolling_.eta));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ContactLaw::TangentialStiffnessOption(PetscOptionItems *PetscOptionsObject)
{
  const char *forms[] = {"ratio", "pair"};
  PetscInt    f       = kt_ratio_ ? 0 : 1;
  PetscFunctionBegin;
  PetscCall(PetscOptionsEList("-contact_tangential_stiffness",
                              "Tangential stiffness of a node-path contact: ratio (k_t/k_n times its normal stiffness, a face as a point) | pair (k_t whatever the contact)", "ContactLaw",
                              forms, 2, forms[f], &f, NULL));
  kt_ratio_ = f == 0;
  PetscFunctionReturn(0);
}

void OverlapCure(double vn, double dt, double depth, char buf[], size_t len)
{
  if (vn * dt > 0.01 * depth)
    snprintf(buf, len, "it closes at %g m/s, %.3g of its depth per step: the time step is too large for this impact; lower -dt (below %.3g s keeps it under 1 %% a step)", vn,
             vn * dt / depth, 0.01 * depth / vn);
  else
    snprintf(buf, len,
             "it closes at %g m/s, only %.3g of its depth per step, so a smaller -dt would not stop it: the grains were placed overlapping (a generator or packing), or a wall or a "
             "load presses them through a contact too soft for it (raise -contact_kn)",
             vn, vn > 0 ? vn * dt / depth : 0.0);
}

void RollingTorque(const RollingParams &rp, double roll[3], const double wa[3], const double wb[3], double inv_I, const double n[3], double fn, double kn, double Rr, double dt,
                   double M[3])
{
  M[0] = M[1] = M[2] = 0;
  double       wr[3] = {wb[0] - wa[0], wb[1] - wa[1], wb[2] - wa[2]};
  const double wn    = wr[0] * n[0] + wr[1] * n[1] + wr[2] * n[2];
  for (int k = 0; k < 3; ++k) wr[k] -= wn * n[k]; // the twist about the normal is not rolling
  const double Mmax = rp.mu * Rr * (fn > 0 ? fn : 0), len = std::sqrt(wr[0] * wr[0] + wr[1] * wr[1] + wr[2] * wr[2]);
  if (rp.type == RollingType::Constant) {
    if (!(len > 0) || !(Mmax > 0)) return;
    // At most the couple that stops the relative rolling within this step: a grain at rest
    // is not flipped back and forth by a full mu_r R_r F_n each step.
    const double m = inv_I > 0 ? std::min(Mmax, len / (inv_I * dt)) : Mmax;
    for (int k = 0; k < 3; ++k) M[k] = -m * wr[k] / len;
    return;
  }
  if (rp.type != RollingType::Epsd) return;
  // Carry the spring onto the current contact plane keeping its length, load it by the rolling
  // of this step, and cap it (the plastic limit).
  const double l0 = std::sqrt(roll[0] * roll[0] + roll[1] * roll[1] + roll[2] * roll[2]), sn = roll[0] * n[0] + roll[1] * n[1] + roll[2] * n[2];
  for (int k = 0; k < 3; ++k) roll[k] -= sn * n[k];
  const double l1 = std::sqrt(roll[0] * roll[0] + roll[1] * roll[1] + roll[2] * roll[2]);
  if (l1 > 0)
    for (int k = 0; k < 3; ++k) roll[k] *= l0 / l1;
  const double kr = rp.kr > 0 ? rp.kr : 2.25 * kn * rp.mu * rp.mu * Rr * Rr;
  for (int k = 0; k < 3; ++k) roll[k] -= kr * wr[k] * dt;
  const double ls = std::sqrt(roll[0] * roll[0] + roll[1] * roll[1] + roll[2] * roll[2]);
  if (ls > Mmax) { // fully mobilised: the limit couple, no dashpot
    const double c = ls > 0 ? Mmax / ls : 0;
    for (int k = 0; k < 3; ++k) roll[k] *= c, M[k] = roll[k];
    return;
  }
  // Holding: spring and dashpot, the dashpot no stronger than what stops the rolling in one step.
  double cr = 0;
  if (rp.eta > 0 && inv_I > 0 && kr > 0) cr = std::min(rp.eta * 2 * std::sqrt(kr / inv_I), 1 / (inv_I * dt));
  for (int k = 0; k < 3; ++k) M[k] = roll[k] - cr * wr[k];
}

void PairRolling(const RollingParams &rp, ContactHistoryEntry *he, ContactPair &pr, const BodyState &A, const BodyState &B, const double n[3], double fn, double kn, double dt)
{
  const bool   wall  = BodyIsWall(A);
  const double Rr    = wall || !(A.radius > 0) ? B.radius : A.radius * B.radius / (A.radius + B.radius);
  const double inv_I = (B.inertia > 0 ? 1 / B.inertia : 0) + (!wall && A.inertia > 0 ? 1 / A.inertia : 0);
  double       scratch[3] = {0, 0, 0}, *roll = scratch;
  if (rp.type == RollingType::Epsd && he) {
    if (!he->has_roll) he->roll[0] = he->roll[1] = he->roll[2] = 0; // a new contact's spring
    roll = he->roll, he->has_roll = true;
  }
  double       M[3];
  const double zero[3] = {0, 0, 0};
  RollingTorque(rp, roll, A.w, B.w, inv_I, n, fn, kn, Rr, dt, M); // a wall's w is 0
  PairAddWrench(pr, A, B, zero, M);
}

PetscErrorCode ContactLaw::CheckDepth(double ratio, int64_t gid_a, int64_t gid_b, PetscInt step) const
{
  PetscFunctionBegin;
  if (!(ratio > max_depth_)) PetscFunctionReturn(0); // NaN falls through to the state check
  if (gid_a < 0)
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
            "Contact law %s at step %" PetscInt_FMT ": particle %" PetscInt64_FMT " overlaps wall plane %" PetscInt64_FMT " by %g of its size (limit -contact_max_depth %g): the time step is "
            "too large for this impact (lower -dt), or, where a smaller -dt fails as well, the particle was placed inside the wall or is pressed into it by a load the contact is too soft for (raise -contact_kn)",
            type_.c_str(), step, (PetscInt64)gid_b, (PetscInt64)(-1 - gid_a), ratio, max_depth_);
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
          "Contact law %s at step %" PetscInt_FMT ": particles %" PetscInt64_FMT " and %" PetscInt64_FMT " overlap by %g of the smaller size (limit -contact_max_depth %g): the time step is too "
          "large for this impact (they would pass through each other: lower -dt), or, where a smaller -dt fails as well, they were placed overlapping or are pressed together by a load the contact is too soft for (raise -contact_kn)",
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
    c                  = 2 * StableDampingRatio(zeta, a) * inv_w / dt;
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
  double dmax[2] = {0, 0}, sw = 0, sw2 = 0, sw3 = 0, n[3] = {0, 0, 0}, p[3] = {0, 0, 0};
  bool   any[2] = {false, false};
  for (int dir = 0; dir < 2; ++dir)
    for (PetscInt r = pr.begin[dir]; r < pr.end[dir]; ++r) {
      const double wd = rec.w[r] * rec.d[r];
      any[dir]        = true;
      dmax[dir]       = std::max(dmax[dir], rec.d[r]);
      sw += wd, sw2 += wd * rec.d[r], sw3 += wd * rec.d[r] * rec.d[r];
      for (int k = 0; k < 3; ++k) n[k] += wd * rec.n[3 * r + k], p[k] += wd * rec.p[3 * r + k];
    }
  if (!any[0] && !any[1]) return false;
  const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(nn > 0) || !(sw > 0)) return false;
  // Smooth: 4/3 sum w d^3 / sum w d^2, the overlap of a paraboloid of many nodes; its derivative
  // in a node's depth vanishes as the node enters or leaves, so the node forces are continuous.
  pc->d = smooth ? (4.0 / 3.0) * sw3 / sw2 : (any[0] && any[1] ? 0.5 * (dmax[0] + dmax[1]) : (any[0] ? dmax[0] : dmax[1]));
  for (int k = 0; k < 3; ++k) pc->n[k] = n[k] / nn, pc->p[k] = p[k] / sw;
  return true;
}

} // namespace reef
