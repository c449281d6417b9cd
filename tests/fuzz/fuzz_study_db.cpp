// Study databases (study/study_db.hpp), opened read-only from the input as an SQLite file: every reader and,
// when a study is bound, check_rows against it.
#include "fuzz_support.hpp"
#include "procspace/study/study_db.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string path = fuzz::reset_scratch("study_db") + "/study.sqlite";
  fuzz::write_bytes(path, {reinterpret_cast<const char*>(data), size});
  fuzz::expect_only_procspace_errors([&] {
    const study::StudyDb db(path, study::DbAccess::kReadOnly);
    fuzz::expect_only_procspace_errors([&] { db.participants(); });
    fuzz::expect_only_procspace_errors([&] { db.tasks(); });
    fuzz::expect_only_procspace_errors([&] { db.events(); });
    fuzz::expect_only_procspace_errors([&] { db.answers(); });
    fuzz::expect_only_procspace_errors([&] {
      if (db.has_study()) study::check_rows(db, db.study());
    });
  });
  return 0;
}
