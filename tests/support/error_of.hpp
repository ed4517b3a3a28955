#pragma once
// The message of the exception a callable throws, or "" if it throws none: for tests that check
// that an error names what is wrong.

#include <exception>
#include <functional>
#include <string>

namespace dynzone::test {

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace dynzone::test
