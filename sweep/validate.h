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
void resolve_spec(SweepSpec& spec, const std::vector<std::string>& variant_names);

// Loads and builds every (variant, grid point) once with the first seed, as `skein check` does.
// Throws std::invalid_argument with the loader's message and the variant and grid point.
void validate_runs(const SweepSpec& spec);

}  // namespace skein::sweep
