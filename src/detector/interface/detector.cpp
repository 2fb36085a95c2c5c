// Detector registry.
#include <reef/detector.hpp>

namespace reef {

static Registry DetectorList;

PetscErrorCode DetectorRegister(const char name[], DetectorCreateFn create)
{
  PetscFunctionBegin;
  PetscCall(DetectorList.Add(name, (void (*)(void))create));
  PetscFunctionReturn(0);
}

PetscErrorCode DetectorCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Detector> *det)
{ return ObjectCreate(comm, prefix, "-detector_type", DETECTOR_CELLS, "Broad-phase contact detector", DetectorList, det); }

PetscErrorCode DetectorCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Detector> *det)
{ return ObjectCreateType(comm, prefix, "-detector_type", deftype, "Broad-phase contact detector", DetectorList, det); }

PetscErrorCode DetectorSetFromOptions(Detector &det)
{ return ObjectSetFromOptions(det, "Broad-phase contact detector"); }

} // namespace reef
