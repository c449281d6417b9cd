# User-study operator tooling (Yumer et al. 2015, "User Study"): study files, counterbalancing, the study
# database (SQLite or PostgreSQL, shared with the explorer's interaction log), simulated participants and the report. No Qt.
procspace_add_library(study
  PUBLIC_DEPS procspace::models procspace::storage  # storage: a location is a file or a postgresql:// URI
  PRIVATE_DEPS procspace::train procspace::sampling procspace::features fmt::fmt
               nlohmann_json::nlohmann_json)
target_compile_definitions(procspace_study PRIVATE PROCSPACE_BUNDLES_DIR="${PROJECT_SOURCE_DIR}/data/bundles")
