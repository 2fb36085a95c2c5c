// Package initialisation: the core's types plus every module's.
#include <reef/contact.hpp>
#include <reef/private/narrowphase.hpp>
#include <reef/shape.hpp>
#if HAVE_REEF_SH
  #include <reef/sh.hpp>
#endif
#if HAVE_REEF_LS
  #include <reef/ls.hpp>
#endif

namespace reef {

PetscErrorCode ReefInitializePackage()
{
  static bool done = false;
  PetscFunctionBegin;
  if (done) PetscFunctionReturn(0);
  done = true;
  PetscCall(ReefCoreInitialize());
  PetscCall(ContactLawRegister(CONTACT_FENG, ContactLawCreate_Feng));
#if HAVE_REEF_LS
  PetscCall(ShapeRegister(SHAPE_LS, ShapeCreate_LS));
  PetscCall(NarrowPhaseRegisterKernel(ShapeKind::LevelSet, LSIntrudeKernel)); // IntrudeKernel<LSEval<double|float|int8>> by storage
#endif
#if HAVE_REEF_SH
  PetscCall(ShapeRegister(SHAPE_SH, ShapeCreate_SH));
  PetscCall(NarrowPhaseRegisterKernel(ShapeKind::Harmonic, IntrudeKernel<SHEval>));
#endif
  PetscFunctionReturn(0);
}

PetscErrorCode ReefInitialize(int *argc, char ***argv, const char file[], const char help[])
{
  PetscFunctionBegin;
  PetscCall(PetscInitialize(argc, argv, file, help));
  PetscCall(ReefInitializePackage());
  PetscFunctionReturn(0);
}

} // namespace reef
