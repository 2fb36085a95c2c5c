// Wall registry. Walls are optional: without -wall_type a scene has none and
// no wall search is done.
#include <reef/wall.hpp>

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
  PetscCall(ReefCoreInitialize());
  wall->reset();
  PetscCall(PetscOptionsGetString(NULL, prefix, "-wall_type", type, sizeof(type), &set));
  if (!set) PetscFunctionReturn(0);
  PetscCall(ObjectCreate(comm, prefix, "-wall_type", type, "Walls", WallList, wall));
  PetscCall((*wall)->SetUp());
  PetscFunctionReturn(0);
}

} // namespace reef
