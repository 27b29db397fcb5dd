// Output-path validators of the CLI (issue 15 D3).
#include "experiments/cli_paths.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace assistopt::experiments {
namespace {

// Parses `--out VALUE` with the validator; returns CLI11's error text ("" when accepted).
std::string Parse(const CLI::Validator& check, const std::string& value) {
  CLI::App app("test");
  std::string out;
  app.add_option("--out", out)->check(check);
  try {
    app.parse(std::vector<std::string>{value, "--out"});  // CLI11 takes the vector reversed
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(OutputPaths, EmptyAndWrongKindOfPathsAreRejectedNamingTheOption) {
  const std::string dir = ::testing::TempDir() + "/cli_paths_test";
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/a_file";
  std::ofstream(file) << "x";
  for (const std::string& blank : {std::string(""), std::string("  ")}) {
    const std::string e = Parse(OutputFolder(), blank);
    EXPECT_NE(e.find("--out"), std::string::npos) << e;
    EXPECT_NE(e.find("empty output path"), std::string::npos) << e;
    EXPECT_NE(Parse(OutputFile(), blank), "");
  }
  EXPECT_NE(Parse(OutputFolder(), file).find("is not a folder"), std::string::npos);
  EXPECT_NE(Parse(OutputFile(), dir).find("is a folder"), std::string::npos);
  EXPECT_EQ(Parse(OutputFolder(), dir), "");
  EXPECT_EQ(Parse(OutputFolder(), dir + "/new/sub"), "");  // created later
  EXPECT_EQ(Parse(OutputFile(), file), "");                // replaced atomically later
}

TEST(Seeds, NegativeFractionalAndHugeSeedsAreRejected) {
  for (const char* bad : {"-1", "1.5", "", "1e30", "18446744073709551615", "seven"})
    EXPECT_NE(Parse(SeedValue(), bad).find("not a whole number"), std::string::npos) << bad;
  for (const char* good : {"0", "1", "5001", "9007199254740992"})
    EXPECT_EQ(Parse(SeedValue(), good), "") << good;
}

}  // namespace
}  // namespace assistopt::experiments
