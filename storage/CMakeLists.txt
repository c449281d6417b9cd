# The store interface under the landmark store (sampling/kde) and the study database (study/), with its two
# engines: SQLite (SQLiteCpp) and PostgreSQL (libpqxx).
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)
procspace_add_library(storage
  PRIVATE_DEPS SQLiteCpp PkgConfig::PQXX procspace::models fmt::fmt)
