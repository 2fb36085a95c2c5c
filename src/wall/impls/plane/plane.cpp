// Wall "plane": one half-space boundary through a point with an inward normal.
#include <reef/wall.hpp>

#include <cmath>

namespace reef {
namespace {

class WallPlaneType : public Wall {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscReal *p = p_, *n = n_, v[3] = {0, 0, 0}; // defaults: WallPlaneSetPlane, else z = 0 facing +z
    PetscInt  np = 3, nn = 3, nv = 3;
    PetscBool set;
    WallPlane w;
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Plane wall options");
    PetscCall(PetscOptionsRealArray("-wall_plane_point", "A point of the plane x,y,z (m)", "WallPlane", p, &np, &set));
    PetscCheck(!set || np == 3, comm_, PETSC_ERR_ARG_SIZ, "-%swall_plane_point needs 3 values x,y,z, got %" PetscInt_FMT, prefix_.c_str(), np);
    PetscCall(PetscOptionsRealArray("-wall_plane_normal", "Normal pointing to the particles' side nx,ny,nz", "WallPlane", n, &nn, &set));
    PetscCheck(!set || nn == 3, comm_, PETSC_ERR_ARG_SIZ, "-%swall_plane_normal needs 3 values, got %" PetscInt_FMT, prefix_.c_str(), nn);
    PetscCall(PetscOptionsRealArray("-wall_plane_velocity", "Velocity of the plane (m/s)", "WallPlane", v, &nv, &set));
    PetscCheck(!set || nv == 3, comm_, PETSC_ERR_ARG_SIZ, "-%swall_plane_velocity needs 3 values, got %" PetscInt_FMT, prefix_.c_str(), nv);
    PetscCall(PetscOptionsReal("-wall_plane_remove_time", "Time from which the plane is removed (s; < 0 never)", "WallPlane", w.t_remove, &w.t_remove, NULL));
    PetscCall(PetscOptionsReal("-wall_E", "Young's modulus of the wall (Pa; 0: the particle's)", "Wall", E_, &E_, NULL));
    PetscCall(PetscOptionsReal("-wall_nu", "Poisson's ratio of the wall", "Wall", nu_, &nu_, NULL));
    PetscOptionsHeadEnd();
    const double nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    PetscCheck(nl > 0 && std::isfinite(nl), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%swall_plane_normal must be a non-zero vector", prefix_.c_str());
    w.name = prefix_ + "plane"; // several plane walls (-walls) keep distinct names
    for (int k = 0; k < 3; ++k) w.p0[k] = p[k], w.n[k] = n[k] / nl, w.v[k] = v[k];
    planes_.assign(1, w);
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    const WallPlane &w = planes_[0];
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Wall plane through (%g, %g, %g), normal (%g, %g, %g)\n", w.p0[0], w.p0[1], w.p0[2], w.n[0], w.n[1], w.n[2]));
    PetscFunctionReturn(0);
  }
  void SetPlane(const double p[3], const double n[3])
  {
    for (int k = 0; k < 3; ++k) p_[k] = p[k], n_[k] = n[k];
  }

private:
  double p_[3] = {0, 0, 0}, n_[3] = {0, 0, 1};
};

} // namespace

void WallPlaneSetPlane(Wall &w, const double point[3], const double normal[3])
{
  if (auto *p = dynamic_cast<WallPlaneType *>(&w)) p->SetPlane(point, normal);
}

PetscErrorCode WallCreate_Plane(std::unique_ptr<Wall> *w)
{
  PetscFunctionBegin;
  PetscCallCXX(*w = std::make_unique<WallPlaneType>());
  PetscFunctionReturn(0);
}

} // namespace reef
