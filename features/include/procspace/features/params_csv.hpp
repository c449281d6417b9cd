// Feature CSV (docs/FORMATS.md): the shapes `procspace features --params-csv` describes. A header of
// parameter names of one model, then one shape per row of raw parameter values; columns not named take the
// model's defaults.
#pragma once
#include <string>
#include <vector>

#include "procspace/models/procedural_model.hpp"

namespace procspace {

// Parses CSV text. Blank lines are skipped; cells are trimmed of blanks. Each row is checked against the
// model's spec. Throws FormatError / ParamError, one line naming `source`, the row (and its line) and the
// column, for: an empty file, a header without rows, an empty, unknown or repeated column name, a row with
// another count of values than the header, a value that is no finite number, and a value out of range.
std::vector<Params> parse_params_csv(const ProceduralModel& m, const std::string& text,
                                     const std::string& source);
// Reads and parses a file (IoError if it cannot be read).
std::vector<Params> read_params_csv(const ProceduralModel& m, const std::string& path);

}  // namespace procspace
