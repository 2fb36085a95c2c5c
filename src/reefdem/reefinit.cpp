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
#include <reef/shapelib.hpp>
#include <reef/sim.hpp>
#if HAVE_REEF_RFSH
  #include <reef/generator.hpp>
  #include <reef/rfsh.hpp>
#endif

namespace reef {

PetscErrorCode ShapeSurfaceMesh(const ShapeTemplate &t, PetscInt cells, std::vector<double> *x, std::vector<std::uint32_t> *tri); // surface.cpp

PetscErrorCode ReefInitializePackage()
{
  static bool done = false;
  PetscFunctionBegin;
  if (done) PetscFunctionReturn(0);
  done = true;
  PetscCall(ReefCoreInitialize());
  PetscCall(ContactLawRegister(CONTACT_FENG, ContactLawCreate_Feng));
  SetShapeSurfaceFunction(ShapeSurfaceMesh); // grain surfaces in snapshots (-output_surfaces)
#if HAVE_REEF_LS
  PetscCall(ShapeRegister(SHAPE_LS, ShapeCreate_LS));
  PetscCall(NarrowPhaseRegisterKernel(ShapeKind::LevelSet, LSIntrudeKernel)); // IntrudeKernel<LSEval<double|float|int8>> by storage
#endif
#if HAVE_REEF_SH
  PetscCall(ShapeRegister(SHAPE_SH, ShapeCreate_SH));
  PetscCall(NarrowPhaseRegisterKernel(ShapeKind::Harmonic, IntrudeKernel<SHEval>));
#endif
  // Shape libraries: how a group becomes a template in each representation (-shape_library_as).
  PetscCall(ShapeLibraryRegisterBuilder(SHAPE_SPHERE, ShapeLibraryBuild_Sphere));
#if HAVE_REEF_RFSH
  PetscCall(ShapeLibraryRegisterBuilder(SHAPE_SH, ShapeLibraryBuild_SH));
  PetscCall(ShapeLibraryRegisterBuilder(SHAPE_LS, ShapeLibraryBuild_LS));
  PetscCall(GeneratorRegister(GENERATOR_RFSH, GeneratorCreate_RFSH));
#endif
  PetscFunctionReturn(0);
}

PetscErrorCode ReefInitialize(int *argc, char ***argv, const char file[], const char help[])
{
  PetscFunctionBegin;
  PetscCall(PetscInitialize(argc, argv, file, help));
  PetscCall(ReefInitializePackage());
  PetscCall(CheckOutputOptions(PETSC_COMM_WORLD)); // a bad output path fails now, not after the run
  PetscFunctionReturn(0);
}

} // namespace reef
