// The two engines behind storage::Database; open_database picks one by the location.
#pragma once
#include <memory>
#include <string>

#include "procspace/storage/database.hpp"

namespace procspace::storage {

std::unique_ptr<Database> open_sqlite(const std::string& path, Access access, std::string what,
                                      int busy_timeout_ms);
std::unique_ptr<Database> open_postgres(const std::string& uri, Access access, std::string what);

}  // namespace procspace::storage
