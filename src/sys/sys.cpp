// Package events, registries, option helpers and atomic file output.
#include <reef/sys.hpp>

#include <cstdio>
#include <fstream>

namespace reef {

PetscClassId  REEF_CLASSID = 0;
PetscLogEvent REEF_Migrate, REEF_Ghosts, REEF_BroadPhase, REEF_NarrowPhase, REEF_ContactLaw, REEF_Walls, REEF_Integrate, REEF_Output, REEF_Setup;

PetscErrorCode ReefCoreRegisterAll(); // src/sys/corereg.cpp

// Events and the core's types; safe to call many times. The full package
// (ReefInitializePackage, in libreefdem) calls this and adds the other modules' types.
PetscErrorCode ReefCoreInitialize()
{
  static bool done = false;
  PetscFunctionBegin;
  if (done) PetscFunctionReturn(0);
  done = true;
  PetscCall(PetscClassIdRegister("Reef", &REEF_CLASSID));
  PetscCall(PetscLogEventRegister("ReefSetUp", REEF_CLASSID, &REEF_Setup));
  PetscCall(PetscLogEventRegister("ReefMigrate", REEF_CLASSID, &REEF_Migrate));
  PetscCall(PetscLogEventRegister("ReefGhosts", REEF_CLASSID, &REEF_Ghosts));
  PetscCall(PetscLogEventRegister("ReefBroadPhase", REEF_CLASSID, &REEF_BroadPhase));
  PetscCall(PetscLogEventRegister("ReefNarrowPhase", REEF_CLASSID, &REEF_NarrowPhase));
  PetscCall(PetscLogEventRegister("ReefContactLaw", REEF_CLASSID, &REEF_ContactLaw));
  PetscCall(PetscLogEventRegister("ReefWalls", REEF_CLASSID, &REEF_Walls));
  PetscCall(PetscLogEventRegister("ReefIntegrate", REEF_CLASSID, &REEF_Integrate));
  PetscCall(PetscLogEventRegister("ReefOutput", REEF_CLASSID, &REEF_Output));
  PetscCall(ReefCoreRegisterAll());
  PetscFunctionReturn(0);
}

PetscErrorCode Registry::Add(const char name[], void (*fn)(void))
{
  PetscFunctionBegin;
  PetscCall(PetscFunctionListAdd_Private(&list, name, fn));
  for (auto &n : names)
    if (n == name) PetscFunctionReturn(0);
  PetscCallCXX(names.emplace_back(name));
  PetscFunctionReturn(0);
}

std::string Registry::Names() const
{
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

PetscErrorCode ReefFinalize()
{
  PetscInt  nleft = 0;
  PetscBool left_error = PETSC_FALSE;
  PetscFunctionBegin;
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-options_left_error", &left_error, NULL));
  PetscCall(PetscOptionsAllUsed(NULL, &nleft));
  if (nleft) {
    char    **names, **values;
    PetscInt  n;
    PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
    for (PetscInt i = 0; i < n; ++i) PetscCall(PetscPrintf(PETSC_COMM_WORLD, "WARNING: option -%s was set but never used (misspelt, or not read by the types chosen)\n", names[i]));
    PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
    if (left_error) {
      PetscCall(PetscFinalize());
      std::exit(2);
    }
  }
  return PetscFinalize();
}

PetscErrorCode WriteFileAtomic(MPI_Comm comm, const std::string &path, const std::string &text)
{
  PetscMPIInt rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    const std::string tmp = path + ".tmp";
    FILE             *fp  = std::fopen(tmp.c_str(), "w");
    PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write file %s (is the folder there and writable?)", tmp.c_str());
    const size_t n = std::fwrite(text.data(), 1, text.size(), fp);
    const int    c = std::fclose(fp);
    PetscCheck(n == text.size() && c == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Writing %s failed (disk full?)", tmp.c_str());
    PetscCheck(std::rename(tmp.c_str(), path.c_str()) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s", tmp.c_str(), path.c_str());
  }
  PetscFunctionReturn(0);
}

} // namespace reef
