# The SQLite layer (SQLiteCpp) under the landmark store (sampling/kde) and the study database (study/).
procspace_add_library(storage
  PUBLIC_DEPS SQLiteCpp
  PRIVATE_DEPS procspace::models fmt::fmt)
