// Landmarks per model in an SQLite file (Talton et al. 2008 §7 keep theirs in SQLite) or, for a community
// map that many users' landmarks flow into, a PostgreSQL server: seeded from the model presets, every write
// in a transaction, every row validated against the model's spec when loaded.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "procspace/models/procedural_model.hpp"

namespace procspace::storage {
class Database;
}

namespace procspace::kde {

enum class LandmarkSource { kPreset, kUser };
const char* to_string(LandmarkSource source);  // "preset", "user"

struct StoredLandmark {
  int64_t id = 0;
  std::string model;
  std::string spec_hash;
  Params raw;  // raw values in spec order
  LandmarkSource source = LandmarkSource::kUser;
  std::string name;  // preset name, or empty
  int64_t created_unix = 0;
};

inline constexpr int kLandmarkStoreVersion = 1;

// kReadOnly: for callers that only list; the store must already be a landmark store.
enum class StoreAccess { kReadWrite, kReadOnly };

class LandmarkStore {
 public:
  // Opens the store at `location`, an SQLite file or a postgresql:// URI (storage::open_database); kReadWrite
  // creates its tables when the file is new or empty (a PostgreSQL database: has no landmark tables). Throws
  // IoError with the engine's reason if it cannot be opened or read ("database is locked"), FormatError if
  // it is not a landmark store of a known version: another SQLite database or garbage is refused before
  // anything is written to it. Every method throws IoError for an engine failure. Rows other processes
  // added are seen by the next list().
  explicit LandmarkStore(const std::string& location, StoreAccess access = StoreAccess::kReadWrite);
  ~LandmarkStore();
  LandmarkStore(const LandmarkStore&) = delete;
  LandmarkStore& operator=(const LandmarkStore&) = delete;

  // Validates raw against model.spec() (ParamError names the parameter) and inserts it; returns the row id.
  int64_t add(const ProceduralModel& model, const Params& raw, LandmarkSource source,
              const std::string& name = "");
  // All or nothing: one transaction; if any row fails validation nothing is written.
  std::vector<int64_t> add_all(const ProceduralModel& model, const std::vector<Params>& raws,
                               LandmarkSource source);
  // Inserts the presets of the model not yet stored (by name, for the current spec hash); returns how many.
  size_t seed_presets(const ProceduralModel& model);
  // Rows of the model, oldest first. Throws FormatError naming the row for a spec hash mismatch, a wrong
  // parameter count, a NaN or malformed value, or an unknown source; ParamError naming the row when a value
  // is out of range.
  std::vector<StoredLandmark> list(const ProceduralModel& model) const;
  // The listed rows normalized with model.spec(), N by d, ready for KernelDensity.
  Eigen::MatrixXd normalized(const ProceduralModel& model) const;
  // Throws ParamError if no row has this id. Its layout position goes with it.
  void remove(int64_t id);

  // The semantic layout of 2009 §4.1: map positions on the plane Pi that an operator gave landmarks, by id
  // (table `layout`; a store without it has none). Throws FormatError naming the row for a non-finite value.
  std::map<int64_t, Eigen::Vector2d> layout(const ProceduralModel& model) const;
  // Stores landmark id's map position (creating the table in an older store). Throws ParamError for an
  // unknown id or a non-finite position.
  void set_layout(int64_t id, const Eigen::Vector2d& position);
  // Back to its projection; nothing happens for a landmark without a layout position.
  void clear_layout(int64_t id);
  size_t count(const std::string& model) const;

 private:
  std::unique_ptr<storage::Database> db_;
  int64_t insert(const ProceduralModel& model, const Params& raw, LandmarkSource source,
                 const std::string& name);
};

}  // namespace procspace::kde
