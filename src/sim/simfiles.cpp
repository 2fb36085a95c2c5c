// The file options of Sim and its output, registered with the run's file checks (reef/sys.hpp).
#include <reef/sys.hpp>

namespace reef {

PetscErrorCode SimRegisterFileOptions()
{
  PetscFunctionBegin;
  PetscCall(FileOptionRegister("-summary", FileRole::Out));
  // A restart may go on writing the checkpoint it started from (it is replaced whole, atomically).
  PetscCall(FileOptionRegister("-checkpoint", FileRole::Out, {}, "", "", "-restart"));
  PetscCall(FileOptionRegister("-output_file", FileRole::Out, {}, ".h5", ".xmf")); // and its .xmf sidecar
  PetscCall(FileOptionRegister("-restart", FileRole::In));
  PetscCall(FileOptionRegister("-shape_library", FileRole::In));
  PetscFunctionReturn(0);
}

} // namespace reef
