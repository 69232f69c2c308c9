#pragma once
// The one error type of bedmix: what is wrong, where (file:line, frame, key, cell, time), and what
// to do about it. Thrown for bad input and for runs that cannot go on; the CLI prints it and exits
// with its exit code. Internal invariants use BEDMIX_ASSERT, which is compiled out of release builds;
// a contract that must hold in release builds too (settings a component is handed) throws
// internal_error. User messages (with file:line and the key) come from the case readers only.
#include <cassert>
#include <stdexcept>
#include <string>

namespace bedmix {

enum class ErrorKind {
  input,     ///< the user's input is wrong (case file, data file, option): exit code 2
  diverged,  ///< a simulation lost stability or produced non-finite values: exit code 3
  runtime,   ///< anything else that stops a run (I/O failure, resources): exit code 1
  internal,  ///< a broken contract between components (a bug, not the user's input): exit code 1
};

class Error : public std::runtime_error {
 public:
  Error(std::string what, std::string where = {}, std::string hint = {}, ErrorKind kind = ErrorKind::input);

  const std::string& problem() const noexcept { return problem_; }
  const std::string& where() const noexcept { return where_; }
  const std::string& hint() const noexcept { return hint_; }
  ErrorKind kind() const noexcept { return kind_; }
  int exit_code() const noexcept;

  /// A copy with more context prepended to where(), e.g. the file around a line number.
  Error with_context(const std::string& outer) const;

 private:
  std::string problem_;
  std::string where_;
  std::string hint_;
  ErrorKind kind_;
};

/// An Error of kind internal: a component was handed values its caller should have refused.
Error internal_error(std::string what, std::string where = {});

}  // namespace bedmix

#define BEDMIX_ASSERT(cond) assert(cond)
