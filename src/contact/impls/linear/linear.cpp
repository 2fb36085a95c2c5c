// ContactLaw "linear": normal spring and viscous dashpot set by a damping
// ratio, incremental tangential spring capped by Coulomb friction (eq. 10-14).
//
// Convention: a contact lasts while the overlap is positive; the dashpot may
// then pull at the very end of a contact (no force clipping), so that the
// restitution is e = exp(-zeta pi / sqrt(1 - zeta^2)) and the duration
// tc = pi / (omega0 sqrt(1 - zeta^2)) exactly (Schwager & Poeschel 2007).
#include <reef/contact.hpp>
#include <reef/private/spherebatch.hpp>

#include <cmath>

namespace reef {
namespace {

class ContactLinear : public ContactLaw {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Linear spring-dashpot options");
    PetscCall(PetscOptionsReal("-contact_kn", "Normal stiffness (N/m)", "ContactLinear", kn_, &kn_, NULL));
    kt_ = 2.0 / 7.0 * kn_;
    PetscCall(PetscOptionsReal("-contact_kt", "Tangential stiffness (N/m), default 2/7 kn", "ContactLinear", kt_, &kt_, NULL));
    PetscCall(PetscOptionsReal("-contact_damping_ratio", "Normal damping ratio zeta (0 <= zeta < 1)", "ContactLinear", zeta_, &zeta_, NULL));
    PetscCall(PetscOptionsReal("-contact_mu", "Coulomb friction coefficient", "ContactLinear", mu_, &mu_, NULL));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  PetscErrorCode SetUp() override
  {
    PetscFunctionBegin;
    PetscCheck(kn_ > 0 && std::isfinite(kn_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_kn must be a positive stiffness in N/m, got %g", prefix_.c_str(), kn_);
    PetscCheck(kt_ >= 0 && std::isfinite(kt_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_kt must be >= 0 N/m, got %g", prefix_.c_str(), kt_);
    PetscCheck(zeta_ >= 0 && zeta_ < 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_damping_ratio must be in [0, 1), got %g", prefix_.c_str(), zeta_);
    PetscCheck(mu_ >= 0 && std::isfinite(mu_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_mu must be >= 0, got %g", prefix_.c_str(), mu_);
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "ContactLaw linear: kn %g N/m, kt %g N/m, damping ratio %g, mu %g\n", kn_, kt_, zeta_, mu_));
    PetscFunctionReturn(0);
  }
  bool   NeedsHistory() const override { return mu_ > 0 && kt_ > 0; }
  double Friction() const override { return mu_; }
  double CriticalTimeStep(double mass, double, double, double, double) const override
  {
    const double mstar = 0.5 * mass, w = std::sqrt(kn_ / mstar);
    return 2.0 / w * (std::sqrt(1 + zeta_ * zeta_) - zeta_);
  }
  bool           HasSphereBatch() const override { return true; }
  PetscErrorCode ComputeSphereBatch(SphereBatch &b) const override
  {
    const double kn = kn_, kt = kt_, z = zeta_;
    auto normal = [kn, kt, z](double d, double vn, double mstar, double, double, double, double *ktp, double *pe) {
      *ktp = kt;
      *pe += 0.5 * kn * d * d;
      return kn * d - 2 * z * std::sqrt(kn * mstar) * vn;
    };
    SphereBatchKernel(normal, 0, 0, mu_, NeedsHistory() && b.table, b);
    return 0;
  }
  PetscErrorCode ComputeForces(ContactWork &wk) const override
  {
    PetscFunctionBegin;
    const bool hist = wk.history && NeedsHistory();
    double     pe   = 0;
    for (size_t k = 0; k < wk.pairs->size(); ++k) {
      ContactPair     &pr = (*wk.pairs)[k];
      const BodyState &A = (*wk.state)[2 * k], &B = (*wk.state)[2 * k + 1];
      PointContact     pc;
      if (!ReducePairToPoint(pr, *wk.rec, &pc)) continue;
      const double mstar = A.mass > 0 ? A.mass * B.mass / (A.mass + B.mass) : B.mass;
      double       vr[3];
      RelativeVelocity(A, B, pc.p, vr);
      const double vn = vr[0] * pc.n[0] + vr[1] * pc.n[1] + vr[2] * pc.n[2];
      const double fn = kn_ * pc.d - 2 * zeta_ * std::sqrt(kn_ * mstar) * vn;
      double       f[3] = {fn * pc.n[0], fn * pc.n[1], fn * pc.n[2]};
      if (hist) {
        ContactHistoryEntry &e = PairHistory(pr, *wk.history, wk.step);
        if (e.springs.empty()) e.springs.push_back({0, {0, 0, 0}});
        double ft[3];
        TangentialUpdate(e.springs[0].s, pc.n, vr, wk.dt, kt_, fn, mu_, ft);
        for (int c = 0; c < 3; ++c) f[c] += ft[c];
      }
      PairAddForce(pr, A, B, pc.p, f);
      pe += pr.share * 0.5 * kn_ * pc.d * pc.d;
    }
    wk.potential_energy = pe;
    PetscFunctionReturn(0);
  }

private:
  double kn_ = 1e5, kt_ = 0, zeta_ = 0, mu_ = 0.5;
};

} // namespace

PetscErrorCode ContactLawCreate_Linear(std::unique_ptr<ContactLaw> *law)
{
  PetscFunctionBegin;
  PetscCallCXX(*law = std::make_unique<ContactLinear>());
  PetscFunctionReturn(0);
}

} // namespace reef
