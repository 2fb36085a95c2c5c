// Wall registry. Walls are optional: without -wall_type a scene has none and
// no wall search is done.
#include <reef/private/narrowphase.hpp>
#include <reef/wall.hpp>

#include <cmath>

namespace reef {

static Registry WallList;

PetscErrorCode WallRegister(const char name[], WallCreateFn create)
{
  PetscFunctionBegin;
  PetscCall(WallList.Add(name, (void (*)(void))create));
  PetscFunctionReturn(0);
}

PetscErrorCode WallCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Wall> *wall)
{
  PetscBool set;
  char      type[64];
  PetscFunctionBegin;
  wall->reset();
  PetscCall(PetscOptionsGetString(NULL, prefix, "-wall_type", type, sizeof(type), &set));
  if (!set) PetscFunctionReturn(0);
  PetscCall(ObjectCreate(comm, prefix, "-wall_type", type, "Walls", WallList, wall));
  PetscCall((*wall)->SetUp());
  PetscFunctionReturn(0);
}

PetscErrorCode WallCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Wall> *wall)
{ return ObjectCreateType(comm, prefix, "-wall_type", deftype, "Walls", WallList, wall); }

PetscErrorCode WallSetFromOptions(Wall &wall)
{
  PetscFunctionBegin;
  PetscCall(ObjectSetFromOptions(wall, "Walls"));
  PetscCall(wall.SetUp());
  PetscFunctionReturn(0);
}

namespace {
// Planes given in code; no options of its own.
class WallPlanes : public Wall {
public:
  WallPlanes(const std::string &name, const std::vector<WallPlane> &planes) : name_(name) { planes_ = planes; }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Wall %s with %zu planes:", name_.c_str(), planes_.size()));
    for (auto &w : planes_) PetscCall(PetscViewerASCIIPrintf(v, " %s", w.name.c_str()));
    PetscCall(PetscViewerASCIIPrintf(v, "\n"));
    PetscFunctionReturn(0);
  }

private:
  std::string name_;
};
} // namespace

PetscErrorCode WallCreateFromPlanes(MPI_Comm comm, const std::string &name, const std::vector<WallPlane> &planes, std::unique_ptr<Wall> *wall)
{
  PetscFunctionBegin;
  for (const WallPlane &p : planes) {
    const double nn = p.n[0] * p.n[0] + p.n[1] * p.n[1] + p.n[2] * p.n[2];
    PetscCheck(std::fabs(nn - 1) < 1e-12, comm, PETSC_ERR_ARG_WRONG, "Wall %s: plane %s has a normal of length %g, not 1", name.c_str(), p.name.c_str(), std::sqrt(nn));
  }
  PetscCallCXX(*wall = std::make_unique<WallPlanes>(name, planes));
  (*wall)->SetIdentity(comm, "planes", "");
  PetscFunctionReturn(0);
}

ShapeTemplate PlaneTemplate(const std::string &name, const double n[3])
{
  ShapeTemplate t;
  auto          g = std::make_shared<PlaneGeometry>();
  for (int k = 0; k < 3; ++k) g->n[k] = n[k];
  t.kind = ShapeKind::Plane, t.type = "plane", t.name = name, t.geometry = g;
  return t;
}

} // namespace reef
