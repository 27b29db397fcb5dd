#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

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

// Hostile input: a folder read as "" (a sweep's base config became "none"), /dev/zero read
// until memory ran out, a FIFO that blocked for ever. Each is refused, naming the path.
TEST(ReadFile, RefusesWhatIsNotARegularFileNamingIt) {
  const fs::path dir = fs::temp_directory_path() / "assistopt_read_file_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string fifo = (dir / "fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::create_symlink("/dev/zero", dir / "zero.csv");
  for (const std::string path : {dir.string(), fifo, (dir / "zero.csv").string()}) {
    try {
      ReadFile(path);
      ADD_FAILURE() << path << " was read";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("'" + path + "' is not a regular file"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(ReadFile((dir / "missing").string()), std::runtime_error);
  WriteFileAtomically((dir / "ok.txt").string(), "fine");
  EXPECT_EQ(ReadFile((dir / "ok.txt").string()), "fine");
}

TEST(AtomicFile, TemporariesOfAKilledWriterAreRemovedByTheNextWrite) {  // issue 15 D14
  const fs::path dir = fs::temp_directory_path() / "assistopt_atomic_file_stale";
  fs::remove_all(dir);
  fs::create_directories(dir);
  char host_c[256] = {};
  ASSERT_EQ(gethostname(host_c, sizeof(host_c) - 1), 0);
  std::string host(host_c);
  for (char& c : host) c = (c == '.' || c == '/') ? '_' : c;
  // A process that has exited: its pid is free.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  waitpid(child, nullptr, 0);
  auto touch = [&](const std::string& name) { std::ofstream(dir / name) << "half"; };
  const std::string dead = "m.model.tmp." + host + "." + std::to_string(child) + ".Ab12Cd";
  const std::string alive = "m.model.tmp." + host + "." + std::to_string(getppid()) + ".Ef34Gh";
  const std::string other_host = "m.model.tmp.someotherhost." + std::to_string(child) + ".Ij56Kl";
  const std::string other_target = "n.model.tmp." + host + "." + std::to_string(child) + ".Mn78Op";
  for (const auto& n : {dead, alive, other_host, other_target}) touch(n);
  WriteFileAtomically((dir / "m.model").string(), "complete");
  EXPECT_FALSE(fs::exists(dir / dead));         // its writer is gone
  EXPECT_TRUE(fs::exists(dir / alive));         // a live writer's file stays
  EXPECT_TRUE(fs::exists(dir / other_host));    // a shared folder's other hosts judge their own
  EXPECT_TRUE(fs::exists(dir / other_target));  // another target's
  EXPECT_EQ(ReadFile((dir / "m.model").string()), "complete");
}

TEST(AtomicFile, AnUnwritablePathThrowsNamingIt) {
  try {
    WriteFileAtomically("/proc/definitely/not/here.txt", "x");
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/definitely/not/here.txt"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace assistopt::core
