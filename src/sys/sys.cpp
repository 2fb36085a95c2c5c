// Package events, registries, option helpers and atomic file output.
#include <reef/sys.hpp>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

// Open MPI's shared-memory shared-file-pointer component (OMPIO sharedfp/sm) keeps
// a named POSIX semaphore per file name in /dev/shm while a file is open. A run
// killed while it holds one (kill -9 in the middle of an HDF5 write) leaves it
// locked, and every later open of a file of that name -- by any run on the
// machine -- then waits for ever. ReefDEM never uses shared file pointers, so
// before MPI starts (this runs when the program loads) it asks Open MPI to leave
// that component out; the others lock with fcntl, which dies with the process.
// A user's own OMPI_MCA_sharedfp is kept.
__attribute__((constructor)) static void ReefAvoidSharedFilePointerSemaphores() { setenv("OMPI_MCA_sharedfp", "^sm", 0); }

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

namespace {
struct DeferredFile {
  MPI_Comm    comm;
  std::string path, text;
};
std::vector<DeferredFile> deferred;
} // namespace

PetscErrorCode WriteFileAtFinalize(MPI_Comm comm, const std::string &path, const std::string &text)
{
  PetscFunctionBegin;
  for (auto &d : deferred)
    if (d.path == path) {
      d.text = text;
      PetscFunctionReturn(0);
    }
  PetscCallCXX(deferred.push_back({comm, path, text}));
  PetscFunctionReturn(0);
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
      for (auto &d : deferred) PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s not written: -options_left_error and an unused option\n", d.path.c_str()));
      deferred.clear();
      PetscCall(PetscFinalize());
      std::exit(2);
    }
  }
  for (auto &d : deferred) PetscCall(WriteFileAtomic(d.comm, d.path, d.text));
  deferred.clear();
  if (const int sig = InterruptSignal()) {
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "Run stopped early by signal %d (%s): results are incomplete\n", sig, sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal"));
    PetscCall(PetscFinalize());
    std::exit(128 + sig);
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
    if (n != text.size() || c != 0) std::remove(tmp.c_str()); // leave no half file behind
    PetscCheck(n == text.size() && c == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Writing %s failed (disk full?)", tmp.c_str());
    PetscCheck(std::rename(tmp.c_str(), path.c_str()) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s", tmp.c_str(), path.c_str());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CheckOutputPath(MPI_Comm comm, const char option[], const std::string &path)
{
  PetscMPIInt rank;
  char        why[PETSC_MAX_PATH_LEN + 128] = "";
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    const size_t      s   = path.find_last_of('/');
    const std::string dir = s == std::string::npos ? "." : s == 0 ? "/" : path.substr(0, s);
    struct stat       st;
    if (path.empty()) PetscCall(PetscSNPrintf(why, sizeof(why), "needs a file name"));
    else if (path.back() == '/') PetscCall(PetscSNPrintf(why, sizeof(why), "%s names a folder, not a file", path.c_str()));
    else if (stat(dir.c_str(), &st) != 0) PetscCall(PetscSNPrintf(why, sizeof(why), "%s: the folder %s does not exist", path.c_str(), dir.c_str()));
    else if (!S_ISDIR(st.st_mode)) PetscCall(PetscSNPrintf(why, sizeof(why), "%s: %s is not a folder", path.c_str(), dir.c_str()));
    else if (access(dir.c_str(), W_OK | X_OK) != 0) PetscCall(PetscSNPrintf(why, sizeof(why), "%s: the folder %s is not writable", path.c_str(), dir.c_str()));
    else if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) PetscCall(PetscSNPrintf(why, sizeof(why), "%s is a folder, not a file", path.c_str()));
    else if (stat(path.c_str(), &st) == 0 && access(path.c_str(), W_OK) != 0) PetscCall(PetscSNPrintf(why, sizeof(why), "%s exists and is not writable", path.c_str()));
  }
  PetscCallMPI(MPI_Bcast(why, sizeof(why), MPI_CHAR, 0, comm));
  PetscCheck(!why[0], comm, PETSC_ERR_FILE_OPEN, "Output file of %s cannot be written: %s", option, why);
  PetscFunctionReturn(0);
}

PetscErrorCode CheckOutputOptions(MPI_Comm comm)
{
  const char *opts[] = {"-summary", "-final_state", "-csv", "-checkpoint", "-output_file"};
  char        buf[PETSC_MAX_PATH_LEN];
  PetscBool   set;
  PetscFunctionBegin;
  for (const char *o : opts) {
    buf[0] = 0;
    PetscCall(PetscOptionsGetString(NULL, NULL, o, buf, sizeof(buf), &set));
    if (set) PetscCall(CheckOutputPath(comm, o, buf));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsIntChecked(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscInt current, PetscInt *value, PetscBool *set,
                                 PetscInt lb, PetscInt ub)
{
  char      buf[256];
  PetscBool has = PETSC_FALSE;
  PetscFunctionBegin;
  PetscCall(PetscOptionsGetString(items->options, items->prefix, opt, buf, sizeof(buf), &has));
  if (has && buf[0]) {
    char *end = nullptr;
    errno     = 0;
    const long long v = std::strtoll(buf, &end, 10);
    if (end != buf && *end == 0)
      PetscCheck(errno != ERANGE && v >= (long long)lb && v <= (long long)ub, items->comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "-%s%s %s is out of range: give an integer from %" PetscInt_FMT " to %" PetscInt_FMT, items->prefix ? items->prefix : "", opt + 1, buf, lb, ub);
  }
  // The bounds apply to a value given, not to the default (which may mean "unset", e.g. -1).
  PetscCall(PetscOptionsInt_Private(items, opt, text, man, current, value, set, PETSC_MIN_INT, PETSC_MAX_INT));
  PetscFunctionReturn(0);
}

namespace {
volatile std::sig_atomic_t interrupt_signal = 0;
}

int  InterruptSignal() { return (int)interrupt_signal; }
void SetInterruptSignal(int sig) { interrupt_signal = sig; }

} // namespace reef
