// ContactLaw "feng": the energy-conserving node-based potential of the paper
// (eq. 6-9) for the normal force and moment, and per-node incremental
// tangential springs capped by Coulomb friction (eq. 10-14).
//
// Potential of a pair (docs/levelset.md derives the normalisation):
//   w = sum_dir lambda sum_{i in dir} 2 kn S(d_i) w_i d_i / (pi d_i^own),
//   S(d) = x / sqrt(1 + x^2), x = cs d / d_own,
// with w_i the area of node i (in place of S_B / N_B), d_own the equivalent
// size of the particle the node belongs to, and lambda = 1/2 for the two
// directions of a particle pair (nodes of B in A, nodes of A in B), 1 for a
// wall (only the particle has nodes). Each node gets the force
//   f_i = dw_i/dd_i = lambda (2 kn w_i / (pi d_own)) (S + x (1 + x^2)^(-3/2))
// times |grad Phi| at the node, along the contact normal, at the node: this is
// -dw/dx and -dw/dtheta of eq. 6-7 for both bodies (exactly, on any grid). For two equal spheres the sum is F = kn delta S(delta)
// (slope -> kn); for a sphere on a plane F = 2 kn delta S(delta).
//
// Damping (docs/contact.md): a dashpot on the rate of change of the pair's
// elastic normal wrench, c / K = 2 zeta sqrt(m* / K) with K the pair's secant
// stiffness sum f_i / d_i (PairWrenchDamping), so zeta is the damping ratio of
// the contact at its actual stiffness (a face is ~80 kn stiff at c_s 100) and
// a grain rolling or sliding with a steady contact patch is not braked.
// Tangential: node i has stiffness lambda Kt w_i / W_dir (W_dir the intruding
// area of its direction) and is capped by mu f_i times the pair's normal force
// with its dashpot over the elastic one. Kt, the pair's tangential stiffness, is
// (kt/kn) sum f_i/d_i (-contact_tangential_stiffness ratio, the default: a face
// and a point contact have the same tangential-to-normal ratio, as Mindlin's
// k_t/k_n is the material's, and Kt converges with the node count as the normal
// force does) or kt whatever the contact (pair).
#include <reef/contact.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

namespace reef {
namespace {

class ContactFeng : public ContactLaw {
public:
  PetscErrorCode SetFromOptionsType(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Feng energy-conserving contact options");
    PetscCall(PetscOptionsReal("-contact_kn", "Equivalent normal stiffness (N/m)", "ContactFeng", kn_, &kn_, NULL));
    PetscCall(PetscOptionsReal("-contact_cs", "Sigmoid constant c_s of eq. 9", "ContactFeng", cs_, &cs_, NULL));
    PetscCall(PetscOptionsReal("-contact_feng_max_depth", "Largest node depth, as a fraction of the particle size, before the step is refused", "ContactFeng", dmax_,
                               &dmax_, NULL));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  double DefaultKt() const override { return 2.0 / 7.0 * kn_; }
  void   SetStiffness(double kn, double kt) override { kn_ = kn, kt_ = kt, kt_set_ = kt >= 0; }
  PetscErrorCode SetUp() override
  {
    PetscFunctionBegin;
    PetscCheck(kn_ > 0 && std::isfinite(kn_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_kn must be a positive stiffness in N/m, got %g", prefix_.c_str(), kn_);
    if (!kt_set_ && kt_ < 0) kt_ = DefaultKt(); // set up without options
    PetscCall(CheckCommon());
    PetscCheck(cs_ > 0 && std::isfinite(cs_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_cs must be positive, got %g", prefix_.c_str(), cs_);
    PetscCheck(dmax_ > 0 && dmax_ <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_feng_max_depth must be in (0, 1], got %g", prefix_.c_str(), dmax_);
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "ContactLaw feng: kn %g N/m, kt %g N/m (%s), cs %g, mu %g, damping ratio %g (pair dashpot), max node depth %g of the size\n", kn_, kt_,
                                     kt_ratio_ ? "kt/kn of each contact's normal stiffness" : "per pair", cs_, mu_, zeta_, dmax_));
    PetscCall(ViewRolling(v));
    PetscFunctionReturn(0);
  }
  bool   NeedsHistory() const override { return Tangential() || rolling_.Spring(); }
  double FaceTangentialRatio() const override { return kt_ratio_ && Tangential() ? kt_ / kn_ : 0; }
  bool   Damped() const override { return zeta_ > 0; }
  bool   Tangential() const { return mu_ > 0 && kt_ > 0; }
  bool   PerNode() const override { return true; }
  // Stiffest curved contact: d/d delta [kn delta S(delta)] <= 1.1 kn for a pair of
  // equal spheres (reduced mass m/2), 2.2 kn on a plane (mass m); both give
  // 2 sqrt(m / (2.2 kn)). The tangential spring adds kt.
  double CriticalTimeStep(double mass, double, double, double, double) const override
  {
    const double k = 2.2 * kn_ + 2 * kt_;
    return 2.0 * std::sqrt(mass / k) * (std::sqrt(1 + zeta_ * zeta_) - zeta_);
  }
  // Every node of a face at depth d << d_B/c_s carries 4 kn c_s w d / (pi d_B^2) (lambda = 1).
  double FaceStiffness(double area, double size) const override { return 4 * kn_ * cs_ * area / (M_PI * size * size); }
  PetscErrorCode ComputeForces(ContactWork &wk) const override;

private:
  PetscErrorCode AnalyticPair(ContactPair &pr, const BodyState &A, const BodyState &B, const Intrusions &rec, PetscInt r, ContactWork &wk, double *pe) const;

private:
  double kn_ = 1e5, cs_ = 100, dmax_ = 0.45;
};

PetscErrorCode ContactFeng::ComputeForces(ContactWork &wk) const
{
  PetscFunctionBegin;
  const bool        hist = wk.history != nullptr; // springs (friction) and/or the damping state
  const bool        tang = hist && Tangential();
  const Intrusions &rec  = *wk.rec;
  double            pe   = 0;
  std::vector<TangentialSpring> fresh;
  std::vector<double>           fi;
  for (size_t k = 0; k < wk.pairs->size(); ++k) {
    ContactPair     &pr = (*wk.pairs)[k];
    const BodyState &A = (*wk.state)[2 * k], &B = (*wk.state)[2 * k + 1];
    const PetscInt   nrec = (pr.end[0] - pr.begin[0]) + (pr.end[1] - pr.begin[1]);
    if (nrec == 0) continue;
    if (pr.analytic) { // exact sphere-sphere / sphere-plane point: the node sum in closed form
      PetscCall(AnalyticPair(pr, A, B, rec, pr.begin[0], wk, &pe));
      continue;
    }
    const bool   wall   = BodyIsWall(A);
    const double lambda = wall ? 1.0 : 0.5;
    const double mstar  = A.mass > 0 ? A.mass * B.mass / (A.mass + B.mass) : B.mass;
    // Elastic normal forces of the nodes; the pair's elastic wrench on B and its
    // secant stiffness (sum of f_i / d_i) for the dashpot.
    fi.resize(nrec);
    double   wdir[2] = {0, 0}, Fe[3] = {0, 0, 0}, Te[3] = {0, 0, 0}, K = 0, Tw[3] = {0, 0, 0}, Pf[3] = {0, 0, 0}, Fs = 0;
    // Patch records are marked up to the last one (Intrusions::k): a pair beyond has none.
    const bool patches = (size_t)std::min(pr.begin[0], pr.begin[1]) < rec.k.size();
    PetscInt m = 0;
    for (int dir = 0; dir < 2; ++dir) {
      const double dn = dir == 0 ? B.size : A.size; // size of the particle owning the nodes
      for (PetscInt r = pr.begin[dir]; r < pr.end[dir]; ++r, ++m) {
        const double d = rec.d[r];
        if (!(d <= dmax_ * dn)) {
          double vr[3];
          char   cure[320];
          RelativeVelocity(A, B, &rec.p[3 * r], vr);
          const double vn = -(vr[0] * rec.n[3 * r] + vr[1] * rec.n[3 * r + 1] + vr[2] * rec.n[3 * r + 2]);
          OverlapCure(vn, wk.dt, d, cure, sizeof cure);
          SETERRQ(PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
                  "Contact law feng at step %" PetscInt_FMT ": a node of particle %" PetscInt64_FMT " is %g m deep in %s %" PetscInt64_FMT ", %g of its size (limit -contact_feng_max_depth %g); %s",
                  wk.step, (PetscInt64)(dir == 0 ? pr.gid_b : pr.gid_a), d, wall ? "wall" : "particle", (PetscInt64)(dir == 0 ? pr.gid_a : pr.gid_b), d / dn, dmax_, cure);
        }
        const double x = cs_ * d / dn, q = 1 / std::sqrt(1 + x * x), S = x * q;
        const double c = lambda * 2 * kn_ * rec.w[r] / (M_PI * dn);
        if (patches && rec.k[r] > 0) {
          // A node patch: its share omega of the cap of a sphere on a plane, w = omega 2 pi delta / kappa,
          // whose energy (2 pi / kappa) int_0^delta of the node density is that of AnalyticPair.
          fi[m] = c * S;
          const double Ei = (c / d) * (dn / cs_) * (dn / cs_) * 0.5 * (x / q - std::asinh(x));
          pe += pr.share * Ei;
          // The weight's turn with the orientation: a couple -E_i d(ln omega)/dphi on the node's body.
          const double sg = dir == 0 ? -Ei : Ei; // Te is the torque on B; A's nodes' couple acts on A
          for (int c3 = 0; c3 < 3; ++c3) Tw[c3] += sg * rec.gw[3 * r + c3];
        } else {
          // dw/dd times |grad Phi|: the depth is Phi at the node, so the exact force of the
          // node potential is dw/dd grad Phi, whose length differs from dw/dd where Phi is
          // not a unit-gradient distance (a trilinear interpolant between grid nodes).
          fi[m] = c * (S + x * q * q * q) * rec.g[r];
          pe += pr.share * c * S * d; // a pair shared with another rank counts half here
        }
        wdir[dir] += rec.w[r];
        K += fi[m] / d;
        const double *n = &rec.n[3 * r], *p = &rec.p[3 * r];
        const double  rb[3] = {p[0] - B.x[0], p[1] - B.x[1], p[2] - B.x[2]}, F[3] = {fi[m] * n[0], fi[m] * n[1], fi[m] * n[2]};
        for (int c3 = 0; c3 < 3; ++c3) Fe[c3] += F[c3], Pf[c3] += fi[m] * p[c3];
        Fs += fi[m];
        Te[0] += rb[1] * F[2] - rb[2] * F[1], Te[1] += rb[2] * F[0] - rb[0] * F[2], Te[2] += rb[0] * F[1] - rb[1] * F[0];
      }
    }
    if (patches && (Tw[0] != 0 || Tw[1] != 0 || Tw[2] != 0)) { // node patches' couples, part of the elastic wrench
      const double zero[3] = {0, 0, 0};
      PairAddWrench(pr, A, B, zero, Tw);
      for (int c3 = 0; c3 < 3; ++c3) Te[c3] += Tw[c3];
    }
    ContactHistoryEntry      *he = hist ? &PairHistory(pr, *wk.history, wk.step) : nullptr;
    std::optional<NodeSprings> springs;
    if (tang) springs.emplace(he->springs, fresh);
    // The dashpot first: the friction limit is mu times the normal force applied, elastic plus
    // damping (as the point laws have it), so that a sliding impact takes mu J_n exactly; each
    // node's cap mu f_i is scaled by the pair's total over its elastic normal force.
    double Fd[3] = {0, 0, 0}, Td[3] = {0, 0, 0}, cap = 1;
    const bool damp = he && zeta_ > 0;
    if (damp) {
      PairWrenchDamping(*he, A, B, Fe, Te, K, mstar, zeta_, wk.dt, Fd, Td);
      const double fe2 = Fe[0] * Fe[0] + Fe[1] * Fe[1] + Fe[2] * Fe[2];
      if (fe2 > 0) cap = std::max(0.0, 1 + (Fd[0] * Fe[0] + Fd[1] * Fe[1] + Fd[2] * Fe[2]) / fe2);
    }
    // The pair's tangential stiffness and its dashpot 2 zeta sqrt(Kt m*), shared like the stiffness;
    // zeta is capped where the explicit step would not carry it (as PairWrenchDamping does).
    const double Kt = kt_ratio_ ? kt_ / kn_ * K : kt_;
    double       ct = 0;
    if (tang && zeta_ > 0 && Kt > 0) {
      const double fs = Fs > 0 ? 1 / Fs : 0, pc[3] = {Pf[0] * fs, Pf[1] * fs, Pf[2] * fs}; // the centre of the normal forces
      ct              = TangentialDashpot(zeta_, Kt, K, mstar, TangentialMass(A, B, pc), wk.dt);
    }
    m = 0;
    for (int dir = 0; dir < 2; ++dir)
      for (PetscInt r = pr.begin[dir]; r < pr.end[dir]; ++r, ++m) {
        const double *n = &rec.n[3 * r], *p = &rec.p[3 * r];
        double        F[3] = {fi[m] * n[0], fi[m] * n[1], fi[m] * n[2]};
        if (tang) {
          double vr[3];
          RelativeVelocity(A, B, p, vr);
          TangentialSpring sp  = springs->Take(rec.node[r]);
          const double     kti = wdir[dir] > 0 ? lambda * Kt * rec.w[r] / wdir[dir] : 0;
          double           ft[3];
          TangentialUpdate(sp.s, n, vr, wk.dt, kti, cap * fi[m], mu_, ft, ct * kti);
          for (int c = 0; c < 3; ++c) F[c] += ft[c];
          springs->Keep(sp);
        }
        PairAddForce(pr, A, B, p, F);
      }
    if (tang) springs->Finish();
    if (damp) PairAddWrench(pr, A, B, Fd, Td);
    if (rolling_.On()) { // about the pair's elastic normal force
      const double fe = std::sqrt(Fe[0] * Fe[0] + Fe[1] * Fe[1] + Fe[2] * Fe[2]);
      if (fe > 0) {
        const double nr[3] = {Fe[0] / fe, Fe[1] / fe, Fe[2] / fe};
        PairRolling(rolling_, he, pr, A, B, nr, fe, K, wk.dt);
      }
    }
  }
  wk.potential_energy = pe;
  PetscFunctionReturn(0);
}

// Two spheres (or a sphere and a plane) with overlap delta: in the paraboloid
// limit the node sum of each direction is (4 R*/d_own) kn delta S(delta), R* the
// reduced radius, and its potential (4 R*/d_own) kn (d_own/cs)^2 (X sqrt(1+X^2) - asinh X)/2.
PetscErrorCode ContactFeng::AnalyticPair(ContactPair &pr, const BodyState &A, const BodyState &B, const Intrusions &rec, PetscInt r, ContactWork &wk, double *pe) const
{
  PetscFunctionBegin;
  const bool   wall = BodyIsWall(A);
  const double d = rec.d[r], *n = &rec.n[3 * r], *p = &rec.p[3 * r];
  const double Rs = wall ? B.radius : A.radius * B.radius / (A.radius + B.radius);
  double       f = 0;
  for (int dir = 0; dir < (wall ? 1 : 2); ++dir) {
    const double dn = dir == 0 ? B.size : A.size, lam = wall ? 1.0 : 0.5;
    if (!(d <= dmax_ * dn)) {
      double vr[3];
      char   cure[320];
      RelativeVelocity(A, B, p, vr);
      OverlapCure(-(vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2]), wk.dt, d, cure, sizeof cure);
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED, "Contact law feng at step %" PetscInt_FMT ": particles %" PetscInt64_FMT " and %" PetscInt64_FMT " overlap by %g m, %g of the size (limit -contact_feng_max_depth %g); %s",
              wk.step, (PetscInt64)pr.gid_a, (PetscInt64)pr.gid_b, d, d / dn, dmax_, cure);
    }
    const double g = lam * 4 * Rs / dn * kn_, X = cs_ * d / dn;
    f += g * d * X / std::sqrt(1 + X * X);
    *pe += pr.share * g * (dn / cs_) * (dn / cs_) * 0.5 * (X * std::sqrt(1 + X * X) - std::asinh(X));
  }
  double vr[3];
  RelativeVelocity(A, B, p, vr);
  const double mstar = A.mass > 0 ? A.mass * B.mass / (A.mass + B.mass) : B.mass;
  const double fn    = f - 2 * zeta_ * std::sqrt(kn_ * mstar) * (vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2]);
  double       F[3]  = {fn * n[0], fn * n[1], fn * n[2]};
  ContactHistoryEntry *he = wk.history && (Tangential() || rolling_.Spring()) ? &PairHistory(pr, *wk.history, wk.step) : nullptr;
  if (he && Tangential()) {
    if (he->springs.empty()) he->springs.push_back({0, {0, 0, 0}});
    double ft[3];
    // ratio: kt/kn of the pair's secant normal stiffness f/d, as on the node path.
    TangentialUpdate(he->springs[0].s, n, vr, wk.dt, kt_ratio_ ? kt_ / kn_ * f / d : kt_, fn, mu_, ft); // capped by mu times the normal force applied
    for (int c = 0; c < 3; ++c) F[c] += ft[c];
  }
  PairAddForce(pr, A, B, p, F);
  if (rolling_.On()) PairRolling(rolling_, he, pr, A, B, n, f, f / d, wk.dt);
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode ContactLawCreate_Feng(std::unique_ptr<ContactLaw> *law)
{
  PetscFunctionBegin;
  PetscCallCXX(*law = std::make_unique<ContactFeng>());
  PetscFunctionReturn(0);
}

} // namespace reef
