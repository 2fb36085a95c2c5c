// ContactLaw "hertz": Hertz normal force with Mindlin's no-slip tangential
// stiffness, from Young's modulus and Poisson's ratio.
//   Fn = 4/3 E* sqrt(R*) d^(3/2) - c vn,  c = 2 zeta sqrt(kn(d) m*),  kn(d) = 2 E* sqrt(R* d)
//   kt(d) = 8 G* sqrt(R* d),   1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2,  1/G* = 2(2-nu1)(1+nu1)/E1 + ...
// Walls have infinite radius; their material is the wall's (-wall_E, -wall_nu) or the particle's.
#include <reef/contact.hpp>
#include <reef/private/spherebatch.hpp>

#include <cmath>

namespace reef {
namespace {

// LIGGGHTS' damping ratio of a Hertz contact with restitution e.
double DampingRatioFromRestitution(double e)
{
  const double l = std::log(e);
  return -std::sqrt(5.0 / 6.0) * l / std::sqrt(l * l + M_PI * M_PI);
}

class ContactHertz : public ContactLaw {
public:
  PetscErrorCode SetFromOptionsType(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Hertz-Mindlin options");
    PetscCall(PetscOptionsReal("-contact_E", "Young's modulus (Pa), used where the material gives none", "ContactHertz", E_, &E_, NULL));
    PetscCall(PetscOptionsReal("-contact_nu", "Poisson's ratio", "ContactHertz", nu_, &nu_, NULL));
    PetscReal e = -1;
    PetscBool eset;
    PetscCall(PetscOptionsReal("-contact_restitution", "Restitution coefficient; sets the damping ratio as LIGGGHTS does (zeta = -sqrt(5/6) ln e / sqrt(ln^2 e + pi^2))", "ContactHertz", e, &e, &eset));
    if (eset) {
      PetscCheck(e > 0 && e <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_restitution must be in (0, 1], got %g", prefix_.c_str(), e);
      zeta_ = DampingRatioFromRestitution(e);
    }
    PetscCall(PetscOptionsBool("-contact_tangential", "Mindlin tangential spring (off: frictionless)", "ContactHertz", tangential_, &tangential_, NULL));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  bool PointLaw() const override { return true; }
  void SetElasticModuli(double E, double nu) override { E_ = E, nu_ = nu; }
  void SetRestitution(double e) override { zeta_ = e > 0 && e <= 1 ? DampingRatioFromRestitution(e) : -1; } // SetUp reports a bad e
  PetscErrorCode SetUp() override
  {
    PetscFunctionBegin;
    PetscCheck(E_ > 0 && std::isfinite(E_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_E must be a positive modulus in Pa, got %g", prefix_.c_str(), E_);
    PetscCheck(nu_ > -1 && nu_ < 0.5, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%scontact_nu must be in (-1, 0.5), got %g", prefix_.c_str(), nu_);
    PetscCall(CheckCommon());
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "ContactLaw hertz: E %g Pa, nu %g, damping ratio %g, mu %g, Mindlin tangential %s\n", E_, nu_, zeta_, mu_, tangential_ ? "on" : "off"));
    PetscCall(ViewRolling(v));
    PetscFunctionReturn(0);
  }
  bool   Tangential() const { return mu_ > 0 && tangential_; }
  bool   NeedsHistory() const override { return Tangential() || rolling_.Spring(); }
  bool   Damped() const override { return zeta_ > 0; }
  // Rayleigh time step pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
  double CriticalTimeStep(double mass, double R, double E, double nu, double) const override
  {
    if (!(E > 0)) E = E_, nu = nu_;
    const double rho = mass / (4.0 / 3.0 * M_PI * R * R * R), G = E / (2 * (1 + nu));
    return M_PI * R * std::sqrt(rho / G) / (0.1631 * nu + 0.8766);
  }
  bool           HasSphereBatch() const override { return true; }
  // Fn = 4/3 E* a d - 2 zeta sqrt(kn m*) vn with a = sqrt(R* d), kn = 2 E* a; Mindlin kt = 8 G* a.
  auto Normal() const
  {
    const double z = zeta_;
    const bool   tan = tangential_;
    return [z, tan](double d, double vn, double mstar, double Rs, double Es, double Gs, double *ktp, double *pe) {
      const double a = std::sqrt(Rs * d), kn = 2 * Es * a;
      *ktp = tan ? 8 * Gs * a : 0;
      *pe += 8.0 / 15.0 * Es * a * d * d;
      return 4.0 / 3.0 * Es * a * d - 2 * z * std::sqrt(kn * mstar) * vn;
    };
  }
  PetscErrorCode ComputeSphereBatch(SphereBatch &b) const override
  {
    SphereBatchKernel(Normal(), E_, nu_, mu_, Tangential() && b.table, b, rolling_);
    return CheckDepth(b.worst_depth, b.worst_a, b.worst_b, b.step);
  }
  PetscErrorCode ComputeForces(ContactWork &wk) const override
  {
    PointLawPairs(Normal(), E_, nu_, mu_, Tangential() && wk.history, wk, smooth_depth_, rolling_, kt_ratio_);
    return CheckDepth(wk.worst_depth, wk.worst_a, wk.worst_b, wk.step);
  }


private:
  double    E_ = 1e7, nu_ = 0.3;
  PetscBool tangential_ = PETSC_TRUE;
};

} // namespace

PetscErrorCode ContactLawCreate_Hertz(std::unique_ptr<ContactLaw> *law)
{
  PetscFunctionBegin;
  PetscCallCXX(*law = std::make_unique<ContactHertz>());
  PetscFunctionReturn(0);
}

} // namespace reef
