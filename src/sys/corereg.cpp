// Registration of the core's types (explicit, not by static initialisers).
#include <reef/contact.hpp>
#include <reef/detector.hpp>
#include <reef/generator.hpp>
#include <reef/integrator.hpp>
#include <reef/private/narrowphase.hpp>
#include <reef/shape.hpp>
#include <reef/wall.hpp>

namespace reef {

PetscErrorCode ReefCoreRegisterAll()
{
  PetscFunctionBegin;
  PetscCall(ShapeRegister(SHAPE_SPHERE, ShapeCreate_Sphere));
  PetscCall(NarrowPhaseRegisterKind(ShapeKind::Sphere, SphereKindOps())); // nodes, exact contacts, the fused kernel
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
  PetscFunctionReturn(0);
}

} // namespace reef
