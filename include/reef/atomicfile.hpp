// Files written whole or not at all: every ReefDEM output goes to a temporary file
// beside its target, renamed onto it once complete; a failed write removes the
// temporary file and leaves the target as it was.
#pragma once

#include <petscsys.h>

#include <cstdio>
#include <functional>
#include <string>

namespace reef {

// `write` writes the whole file to the temporary path it is given (path + suffix,
// e.g. ".tmp"), which is renamed onto path once it succeeded on every rank of comm.
// Collective on comm (an HDF5 file all ranks write, committed by rank 0); with
// PETSC_COMM_SELF a file of this rank alone. The temporary file is removed at exit
// while it is in progress (TempFileAdd).
PetscErrorCode WriteAtomic(MPI_Comm comm, const std::string &path, const char suffix[], const std::function<PetscErrorCode(const std::string &tmp)> &write);
// The bytes `write` streams into a FILE (false: a short write), on rank 0 of comm.
// WriteFileAtomic (sys.hpp) is this with a string.
PetscErrorCode WriteStreamAtomic(MPI_Comm comm, const std::string &path, const std::function<bool(FILE *)> &write);

// The same in two calls, for a file an object writes across calls (a library it adds
// to): AtomicFileBegin gives the temporary path (registered for removal at exit);
// AtomicFileEnd renames it onto path when ok, else removes it (rank 0 of comm, which
// every rank of it calls). WriteAtomic is these two around `write`.
std::string    AtomicFileBegin(MPI_Comm comm, const std::string &path, const char suffix[]);
PetscErrorCode AtomicFileEnd(MPI_Comm comm, const std::string &path, const char suffix[], bool ok);

} // namespace reef
