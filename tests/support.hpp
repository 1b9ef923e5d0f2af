// Helpers shared by the tests (not a test program itself: the build globs tests/test_*.cpp).
#pragma once

#include "manikin/plan.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace manikin::test_support {

// An empty folder of the running test's own (the process and the test in its name, so tests
// run in parallel by CTest never share one).
inline std::filesystem::path test_folder(const std::string& prefix) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("manikin-" + prefix + "-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline void write_text(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

// The library's own measure (plan.hpp), so tests and the accessibility count agree.
using manikin::directed_hausdorff;

}  // namespace manikin::test_support
