// Registration of the core: the events, every core type, the core kinds and Sim's
// file options, in one place above the objects (explicit, not by static initialisers).
// Sys below knows none of them; modules register theirs in ReefInitializePackage.
#include <reef/contact.hpp>
#include <reef/detector.hpp>
#include <reef/generator.hpp>
#include <reef/integrator.hpp>
#include <reef/private/narrowphase.hpp>
#include <reef/shape.hpp>
#include <reef/wall.hpp>

namespace reef {

PetscErrorCode SimRegisterFileOptions(); // src/sim/simfiles.cpp

PetscErrorCode ReefCoreInitialize()
{
  static bool done = false;
  PetscFunctionBegin;
  if (done) PetscFunctionReturn(0);
  done = true;
  PetscCall(ReefEventsRegister());
  PetscCall(ShapeSphereRegisterAll()); // shape type, kind (nodes, exact contacts, the fused kernel), library builder
  PetscCall(NarrowPhaseRegisterKernel(ShapeKind::Plane, IntrudeKernel<PlaneEval>)); // node-to-wall pairs
  PetscCall(ContactLawRegister(CONTACT_LINEAR, ContactLawCreate_Linear));
  PetscCall(ContactLawRegister(CONTACT_HERTZ, ContactLawCreate_Hertz));
  PetscCall(IntegratorRegister(INTEGRATOR_VERLET, IntegratorCreate_Verlet));
  PetscCall(IntegratorRegister(INTEGRATOR_EULER, IntegratorCreate_Euler));
  PetscCall(DetectorRegister(DETECTOR_CELLS, DetectorCreate_Cells));
  PetscCall(WallRegister(WALL_PLANE, WallCreate_Plane));
  PetscCall(WallRegister(WALL_BOX, WallCreate_Box));
  PetscCall(GeneratorRegister(GENERATOR_LATTICE, GeneratorCreate_Lattice));
  PetscCall(GeneratorRegister(GENERATOR_RANDOM, GeneratorCreate_Random));
  PetscCall(GeneratorRegister(GENERATOR_INSERT, GeneratorCreate_Insert));
  PetscCall(SimRegisterFileOptions()); // -summary, -checkpoint, -output_file, -restart, -shape_library
  PetscFunctionReturn(0);
}

} // namespace reef
