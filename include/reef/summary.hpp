// -summary FILE: a JSON object of a run's key results, written atomically by rank 0.
#pragma once

#include <reef/sys.hpp>

#include <nlohmann/json.hpp>

namespace reef {

using json = nlohmann::json;

// Writes j, with "complete" (false after SIGTERM/SIGINT), to the file named by option
// -summary, if given; the file is written at ReefFinalize (see WriteFileAtFinalize).
PetscErrorCode SummaryWrite(MPI_Comm comm, const json &j);

} // namespace reef
