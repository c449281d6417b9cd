// Explorer session files (explorer/session.hpp parse_session_json; Qt-free): a parsed session reads back.
#include <optional>

#include "fuzz_support.hpp"
#include "procspace/explorer/session.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string text = fuzz::as_string(data, size);
  std::optional<explorer::Session> session;
  fuzz::expect_only_procspace_errors([&] { session = explorer::parse_session_json(text); });
  if (session) explorer::parse_session_json(explorer::session_to_json(*session));  // a throw is a finding
  return 0;
}
