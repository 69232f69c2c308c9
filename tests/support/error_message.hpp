#pragma once
// The message of the Error a call throws, for tests that look for pieces of it.
#include <string>

#include "core/error.hpp"

namespace bedmix::test {

/// what() of the Error `f` throws, or "(no error)"; `kind` receives its kind when given.
inline std::string message_of(auto&& f, ErrorKind* kind = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  }
  return "(no error)";
}

}  // namespace bedmix::test
