// Errors thrown by every ProcSpace library. The CLI maps them to one line and exit code 2.
#pragma once
#include <stdexcept>
#include <string>

namespace procspace {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// A parameter name, value or vector that does not fit its ParamSpec.
struct ParamError : Error {
  using Error::Error;
};
// A file whose content does not follow its format (version, shape, NaN, truncation...).
struct FormatError : Error {
  using Error::Error;
};
// A file that cannot be opened, read or written.
struct IoError : Error {
  using Error::Error;
};
// A mesh, dataset or other structure that fails its validate().
struct ValidationError : Error {
  using Error::Error;
};

}  // namespace procspace
