#include "core/error.hpp"

namespace bedmix {
namespace {

std::string compose(const std::string& what, const std::string& where, const std::string& hint) {
  std::string s = what;
  if (!where.empty()) s += "\n  where: " + where;
  if (!hint.empty()) s += "\n  what to do: " + hint;
  return s;
}

}  // namespace

Error::Error(std::string what, std::string where, std::string hint, ErrorKind kind)
    : std::runtime_error(compose(what, where, hint)),
      problem_(std::move(what)),
      where_(std::move(where)),
      hint_(std::move(hint)),
      kind_(kind) {}

int Error::exit_code() const noexcept {
  switch (kind_) {
    case ErrorKind::input: return 2;
    case ErrorKind::diverged: return 3;
    case ErrorKind::runtime: return 1;
    case ErrorKind::internal: return 1;
  }
  return 1;
}

Error internal_error(std::string what, std::string where) {
  return Error("internal error: " + what, std::move(where),
               "this is a bug (a caller passed values its case reader should have refused); please report it with the case",
               ErrorKind::internal);
}

Error Error::with_context(const std::string& outer) const {
  return Error(problem_, where_.empty() ? outer : outer + ", " + where_, hint_, kind_);
}

}  // namespace bedmix
