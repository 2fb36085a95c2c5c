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
  PetscErrorCode SetFromOptionsType(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Linear spring-dashpot options");
    PetscCall(PetscOptionsReal("-contact_kn", "Normal stiffness (N/m)", "ContactLinear", kn_, &kn_, NULL));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  double DefaultKt() const override { return 2.0 / 7.0 * kn_; }
  bool   PointLaw() const override { return true; }
  void   SetStiffness(double kn, double kt) override { kn_ = kn, kt_ = kt, kt_set_ = kt >= 0; }
  PetscErrorCode SetUp() override
  {
    PetscFunctionBegin;
    PetscCheck(kn_ > 0 && std::isfinite(kn_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_kn must be a positive stiffness in N/m, got %g", prefix_.c_str(), kn_);
    if (!kt_set_ && kt_ < 0) kt_ = DefaultKt(); // set up without options
    PetscCall(CheckCommon());
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "ContactLaw linear: kn %g N/m, kt %g N/m, damping ratio %g, mu %g\n", kn_, kt_, zeta_, mu_));
    PetscCall(ViewRolling(v));
    PetscFunctionReturn(0);
  }
  bool   Tangential() const { return mu_ > 0 && kt_ > 0; }
  bool   NeedsHistory() const override { return Tangential() || rolling_.Spring(); }
  bool   Damped() const override { return zeta_ > 0; }
  double CriticalTimeStep(double mass, double, double, double, double) const override
  {
    const double mstar = 0.5 * mass, w = std::sqrt(kn_ / mstar);
    return 2.0 / w * (std::sqrt(1 + zeta_ * zeta_) - zeta_);
  }
  bool           HasSphereBatch() const override { return true; }
  // Fn = kn d - 2 zeta sqrt(kn m*) vn; constant kt.
  auto Normal() const
  {
    const double kn = kn_, kt = kt_, z = zeta_;
    return [kn, kt, z](double d, double vn, double mstar, double, double, double, double *ktp, double *pe) {
      *ktp = kt;
      *pe += 0.5 * kn * d * d;
      return kn * d - 2 * z * std::sqrt(kn * mstar) * vn;
    };
  }
  PetscErrorCode ComputeSphereBatch(SphereBatch &b) const override
  {
    SphereBatchKernel(Normal(), 0, 0, mu_, Tangential() && b.table, b, rolling_);
    return CheckDepth(b.worst_depth, b.worst_a, b.worst_b, b.step);
  }
  PetscErrorCode ComputeForces(ContactWork &wk) const override
  {
    PointLawPairs(Normal(), 0, 0, mu_, Tangential() && wk.history, wk, smooth_depth_, rolling_, kt_ratio_);
    return CheckDepth(wk.worst_depth, wk.worst_a, wk.worst_b, wk.step);
  }


private:
  double kn_ = 1e5;
};

} // namespace

PetscErrorCode ContactLawCreate_Linear(std::unique_ptr<ContactLaw> *law)
{
  PetscFunctionBegin;
  PetscCallCXX(*law = std::make_unique<ContactLinear>());
  PetscFunctionReturn(0);
}

} // namespace reef
