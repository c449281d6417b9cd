// Shared helpers of the storage tests.
#pragma once
#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace procspace::storage::testing {

// The message of the E that fn throws; a test failure when it throws none.
template <class E>
std::string message_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error of the expected type";
  return "";
}

}  // namespace procspace::storage::testing
