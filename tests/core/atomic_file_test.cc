#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace assistopt::core {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, ReplacesContentsCreatesFoldersAndLeavesNoTemporaryFile) {
  const fs::path dir = fs::temp_directory_path() / "assistopt_atomic_file_test";
  fs::remove_all(dir);
  const fs::path path = dir / "sub" / "a.txt";
  WriteFileAtomically(path.string(), "first");
  WriteFileAtomically(path.string(), "second");
  EXPECT_EQ(ReadFile(path.string()), "second");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir / "sub")) {
    EXPECT_EQ(entry.path().filename(), "a.txt");
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, AnUnwritablePathThrowsNamingIt) {
  try {
    WriteFileAtomically("/proc/definitely/not/here.txt", "x");
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/definitely/not/here.txt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace assistopt::core
