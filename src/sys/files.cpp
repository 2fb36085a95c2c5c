// The files of a run: every input and output named by an option of any ReefDEM
// program, checked before any work (folders there and writable, inputs there, no
// two of them the same file), and the temporary files to remove on exit.
#include <reef/sys.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sys/stat.h>
#include <unistd.h>

namespace reef {

namespace {

enum class Role { Out, In, InOut, Prefix };

// The file options of every ReefDEM program and tool (an option a program does not
// have is simply not set). Suffixes: further files written beside the file, or
// under the prefix.
struct FileOption {
  const char               *option;
  Role                      role;
  std::vector<const char *> beside;
};

const std::vector<FileOption> &FileOptions()
{
  static const std::vector<FileOption> t = {
    {"-summary", Role::Out, {}},
    {"-final_state", Role::Out, {}},
    {"-csv", Role::Out, {}},
    {"-checkpoint", Role::Out, {}},
    {"-output_file", Role::Out, {}}, // and its .xmf sidecar (Files below)
    {"-collapse_profile", Role::Out, {}},
    {"-collapse_speed", Role::Out, {}},
    {"-collapse_plot", Role::Prefix, {"_profile.csv", "_speed.csv", "_fabric.csv", "_measures.json"}},
    {"-collapse_packing", Role::InOut, {".fill.json", ".part"}},
    {"-ct_library", Role::Out, {}},
    {"-ct_csv", Role::Out, {}},
    {"-ct_morph", Role::Out, {}},
    {"-o", Role::Out, {}},
    {"-study_csv", Role::Out, {}},
    {"-output", Role::Prefix, {".json", ".raw", "_labels.json", "_labels.raw", "_truth.json", ".tif", ".h5"}},
    {"-restart", Role::In, {}},
    {"-shape_library", Role::In, {}},
    {"-shape_ls_file", Role::In, {}},
    {"-shape_sh_file", Role::In, {}},
    {"-generator_rfsh_source", Role::In, {}},
    {"-source", Role::In, {}},
    {"-input", Role::In, {}},
  };
  return t;
}

struct RunFile {
  std::string option, path;
  Role        role;
};

// The files one option names.
std::vector<RunFile> Files(const FileOption &o, const std::string &value)
{
  std::vector<RunFile> f;
  if (o.role == Role::Prefix) {
    for (const char *s : o.beside) f.push_back({o.option, value + s, Role::Out});
    return f;
  }
  std::string path = value;
  if (o.role == Role::In) { // FILE.h5:/dataset or FILE.h5:/group (-input, -shape_ls_file)
    struct stat st;
    const size_t c = path.find(':');
    if (c != std::string::npos && stat(path.c_str(), &st) != 0) path = path.substr(0, c);
  }
  f.push_back({o.option, path, o.role});
  for (const char *s : o.beside) f.push_back({o.option, path + s, o.role == Role::InOut ? Role::InOut : Role::Out});
  if (!std::strcmp(o.option, "-output_file")) {
    const size_t dot = path.rfind(".h5");
    f.push_back({o.option, (dot != std::string::npos ? path.substr(0, dot) : path) + ".xmf", Role::Out});
  }
  return f;
}

// A name for the file that two spellings of it share: device and inode when it
// exists, else its folder's real path and its own name.
std::string FileIdentity(const std::string &path)
{
  struct stat st;
  char        buf[PETSC_MAX_PATH_LEN + 64];
  if (stat(path.c_str(), &st) == 0) {
    std::snprintf(buf, sizeof buf, "inode %llu:%llu", (unsigned long long)st.st_dev, (unsigned long long)st.st_ino);
    return buf;
  }
  const size_t      s    = path.find_last_of('/');
  const std::string dir  = s == std::string::npos ? "." : s == 0 ? "/" : path.substr(0, s);
  const std::string base = s == std::string::npos ? path : path.substr(s + 1);
  char             *real = realpath(dir.c_str(), nullptr);
  std::string       id   = std::string(real ? real : dir.c_str()) + "/" + base;
  std::free(real);
  return id;
}

// Why the run cannot use its files ("" if it can), on the rank that checks.
std::string CheckRunFiles(std::vector<RunFile> &files)
{
  for (const RunFile &f : files) {
    struct stat st;
    if (f.role == Role::In && stat(f.path.c_str(), &st) != 0) return f.option + " " + f.path + " does not exist (an input of this run)";
    if (f.role == Role::In && access(f.path.c_str(), R_OK) != 0) return f.option + " " + f.path + ": the file is not readable";
  }
  std::vector<std::string> id(files.size());
  for (size_t i = 0; i < files.size(); ++i) id[i] = FileIdentity(files[i].path);
  for (size_t i = 0; i < files.size(); ++i)
    for (size_t j = i + 1; j < files.size(); ++j) {
      const RunFile &a = files[i], &b = files[j];
      if (id[i] != id[j] || a.option == b.option) continue;
      const bool a_out = a.role != Role::In, b_out = b.role != Role::In;
      if (!a_out && !b_out) continue; // two inputs may be one file
      // A restart may go on writing the checkpoint it started from (it is replaced whole, atomically).
      if ((a.option == "-restart" && b.option == "-checkpoint") || (a.option == "-checkpoint" && b.option == "-restart")) continue;
      const RunFile &in = a_out ? b : a, &out = a_out ? a : b;
      if (!a_out || !b_out)
        return out.option + " " + out.path + " is the input file " + in.option + " " + in.path + " of this run: writing it would destroy it. Give " + out.option +
               " a file of its own";
      return a.option + " " + a.path + " and " + b.option + " " + b.path + " name the same file: one output would overwrite the other. Give each output a file of its own";
    }
  return "";
}

} // namespace

PetscErrorCode FirstMessage(MPI_Comm comm, const std::string &mine, std::string *first)
{
  PetscMPIInt rank, size, who;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscMPIInt me = mine.empty() ? size : rank;
  PetscCallMPI(MPI_Allreduce(&me, &who, 1, MPI_INT, MPI_MIN, comm));
  if (who == size) {
    first->clear();
    PetscFunctionReturn(0);
  }
  long long n = rank == who ? (long long)mine.size() : 0;
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_LONG_LONG, who, comm));
  PetscCallCXX(*first = rank == who ? mine : std::string((size_t)n, ' '));
  PetscCallMPI(MPI_Bcast(&(*first)[0], (int)n, MPI_CHAR, who, comm));
  PetscFunctionReturn(0);
}

PetscErrorCode CheckOutputOptions(MPI_Comm comm)
{
  std::vector<RunFile> files;
  char                 buf[PETSC_MAX_PATH_LEN];
  PetscBool            set;
  PetscMPIInt          rank;
  PetscFunctionBegin;
  for (const FileOption &o : FileOptions()) {
    buf[0] = 0;
    PetscCall(PetscOptionsGetString(NULL, NULL, o.option, buf, sizeof(buf), &set));
    if (!set) continue;
    if (o.role != Role::In) PetscCall(CheckOutputPath(comm, o.option, o.role == Role::Prefix ? std::string(buf) + o.beside[0] : std::string(buf)));
    if (buf[0]) PetscCallCXX(for (RunFile &f : Files(o, buf)) files.push_back(f));
  }
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  std::string why;
  if (rank == 0) PetscCallCXX(why = CheckRunFiles(files));
  long long n = (long long)why.size();
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, comm));
  why.resize((size_t)n);
  if (n) PetscCallMPI(MPI_Bcast(&why[0], (int)n, MPI_CHAR, 0, comm));
  PetscCheck(why.empty(), comm, PETSC_ERR_FILE_OPEN, "The files of this run do not fit together: %s", why.c_str());
  // What a run killed while writing these outputs left (kill -9 runs no code): its
  // temporary files and Open MPI's lock files beside them.
  if (rank == 0)
    for (const RunFile &f : files) {
      if (f.role == Role::In) continue;
      std::remove((f.path + ".tmp").c_str());
      RemoveLockFiles(f.path);
      RemoveLockFiles(f.path + ".tmp");
    }
  PetscFunctionReturn(0);
}

} // namespace reef
