// Everything about a sweep that can be refused is refused before its first run: each (variant,
// grid point) is loaded with its overrides and built as `skein check` builds it (the controller's
// start-up checks included), so a grid key that does not exist or a value that fails validation
// stops the sweep with the scenario loader's own message (file, field, value).
#pragma once

#include "sweep/spec.h"

namespace skein::sweep {

// Resolves spec.scenario to an absolute path and `variants` ("all" or empty → the file's, {""}
// when it has none; "base" = the file as written; unknown names refused) and checks the options
// (seeds, jobs, timeout, grid keys given twice). Cheap: only the file's variant names are read.
void resolve_spec(SweepSpec& spec, const std::vector<std::string>& asked);
// Whether --variants asked for every variant of the file: nothing given, or "all".
bool asks_all_variants(const std::vector<std::string>& asked);

// Loads and builds every (variant, grid point) once with the first seed, as `skein check` does.
// keep_going = false: throws std::invalid_argument at the first refused point, with the loader's
// message and the variant and grid point. keep_going = true (`skein sweep --keep-going`, e.g. a
// campaign over meshes some of which a controller refuses): returns those messages, one per
// refused point, and throws only if every point is refused (nothing would run). The refused
// points' runs are not skipped: each `skein run` exits 2 with the same message, recorded as the
// run's error, so the tables say which points could not fly and why.
std::vector<std::string> validate_runs(const SweepSpec& spec, bool keep_going = false);

}  // namespace skein::sweep
