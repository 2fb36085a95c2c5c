// RF-SH's registration: the generator, the LS template cache of a library (its
// builder of many entries at once) and the generator's source file option.
#include <reef/generator.hpp>
#include <reef/rfsh.hpp>
#include <reef/templatecache.hpp>

namespace reef {

PetscErrorCode RFSHRegisterAll()
{
  PetscFunctionBegin;
  PetscCall(ShapeLibraryRegisterBuilderMany(SHAPE_LS, ShapeLibraryBuildMany_LS));
  PetscCall(GeneratorRegister(GENERATOR_RFSH, GeneratorCreate_RFSH));
  PetscCall(FileOptionRegister("-generator_rfsh_source", FileRole::In));
  PetscFunctionReturn(0);
}

} // namespace reef
