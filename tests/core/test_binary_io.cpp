// The checkpoint codec shared by every solver: values and arrays round-trip exactly, and a file
// that ends early, holds an array of the wrong length or claims an absurd length is an input Error
// naming the file and what was being read (never a crash, a huge allocation or a partial read).
#include "core/binary_io.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace bedmix {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}

TEST(BinaryIo, ValuesAndArraysRoundTripExactly) {
  std::stringstream s;
  const std::vector<double> v{0.1, -0.0, std::numeric_limits<double>::denorm_min(), 1e300};
  binary::put(s, 3.5);
  binary::put<std::int64_t>(s, -7);
  binary::put_vector(s, v);
  binary::put_vector(s, std::vector<int>{});
  EXPECT_EQ(binary::get<double>(s, "f", "x"), 3.5);
  std::int64_t i = 0;
  binary::get(s, i, "f");
  EXPECT_EQ(i, -7);
  EXPECT_EQ(binary::get_vector<double>(s, "f", "v", 4), v);
  std::vector<int> empty{1, 2};
  binary::get_vector(s, empty, 3, "f", true);  // an empty array where 3 are expected, allowed
  EXPECT_TRUE(empty.empty());
}

TEST(BinaryIo, DamagedInputIsAnInputErrorThatSaysWhat) {
  std::stringstream full;
  binary::put_vector(full, std::vector<double>(5, 1.0));
  const std::string bytes = full.str();
  {
    std::stringstream cut(bytes.substr(0, bytes.size() - 3));
    const std::string m = message_of([&] { binary::get_vector<double>(cut, "state.bin", "the pressure", 5); });
    EXPECT_NE(m.find("truncated or damaged: it ends inside the pressure"), std::string::npos) << m;
    EXPECT_NE(m.find("state.bin"), std::string::npos) << m;
  }
  {
    std::stringstream wrong(bytes);
    const std::string m = message_of([&] { binary::get_vector<double>(wrong, "state.bin", "the pressure", 6); });
    EXPECT_NE(m.find("has 5 values where the case needs 6"), std::string::npos) << m;
  }
  {
    std::stringstream absurd;
    binary::put<std::uint64_t>(absurd, std::uint64_t{1} << 60);
    const std::string m = message_of([&] { binary::get_vector<double>(absurd, "state.bin", "the ids"); });
    EXPECT_NE(m.find("claims"), std::string::npos) << m;
  }
  {
    std::stringstream nothing;
    const std::string m = message_of([&] { binary::get<double>(nothing, "state.bin", "the time"); });
    EXPECT_NE(m.find("it ends inside the time"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace bedmix
