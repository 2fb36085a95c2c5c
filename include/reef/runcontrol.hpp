// Run control shared by Sim and the drivers that run it in phases: the one
// SIGTERM/SIGINT handler and the collective check of a signal.
#pragma once

#include <petscsys.h>

namespace reef {

// Installs the SIGTERM/SIGINT handler Sim::Run uses, for the whole program: a signal
// between two Run() calls is remembered (InterruptSignal) so that the phase that comes
// next stops instead of the process dying mid-write; a second signal kills. The same
// signal again within a second is one request delivered twice (timeout(1) signals the
// child and then its process group), not a second one.
PetscErrorCode CatchInterruptSignals();
// Whether any rank of comm has had a signal (collective, so that every rank stops at
// the same place); the signal is then InterruptSignal() on every rank.
PetscErrorCode InterruptSignalled(MPI_Comm comm, bool *any);

} // namespace reef
