// Checks on the results a stopped run writes: its mixing.csv holds the rows of the frames it had,
// each one exactly as the finished run writes it.
#pragma once

#include <set>
#include <sstream>
#include <string>

namespace bedmix::test {

/// The number of data rows of the CSV text `part` if it has the header of `whole` and every row of
/// it is a row of `whole`; -1 (and the offending line in `bad`) otherwise.
inline long rows_within(const std::string& part, const std::string& whole, std::string* bad = nullptr) {
  std::istringstream w(whole), p(part);
  std::string line, header;
  std::getline(w, header);
  std::set<std::string> rows;
  while (std::getline(w, line)) rows.insert(line);
  if (!std::getline(p, line) || line != header) {
    if (bad) *bad = "header: " + line;
    return -1;
  }
  long n = 0;
  while (std::getline(p, line)) {
    if (!rows.count(line)) {
      if (bad) *bad = line;
      return -1;
    }
    ++n;
  }
  return n;
}

}  // namespace bedmix::test
