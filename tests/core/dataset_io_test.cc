#include "core/dataset_io.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "tests/core/test_util.h"

namespace assistopt::core {
namespace {

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "assistopt_dataset_io_test" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string LoadError(const std::string& dir) {
  try {
    LoadDataset(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(DatasetFiles, RoundTripKeepsValuesAndMetadataExactly) {
  Dataset data = testing::SyntheticDataset(3, 7, 1);
  data.episodes[1].object = "round_plate";
  data.episodes[1].outcome = "success";
  data.episodes[1].extra["note"] = "hand-made";
  data.episodes[0].x(2, 0) = 1.0 / 3.0;  // needs all 17 digits
  const std::string dir = TempDir("roundtrip");
  SaveDataset(data, dir);
  const Dataset loaded = LoadDataset(dir);
  ASSERT_EQ(loaded.episodes.size(), 3u);
  EXPECT_EQ(loaded.layout, data.layout);
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(loaded.episodes[i].x, data.episodes[i].x);
  EXPECT_EQ(loaded.episodes[1].object, "round_plate");
  EXPECT_EQ(loaded.episodes[1].extra.at("note"), "hand-made");
  EXPECT_EQ(loaded.episodes[2].seed, 2);
}

TEST(DatasetFiles, AnInterruptedRewriteNeverLeavesTheOldManifestOverNewEpisodes) {  // issue 15 D1
  const std::string dir = TempDir("rewrite");
  SaveDataset(testing::SyntheticDataset(3, 5, 1), dir);
  // The second write stops after its first episode (a folder stands where the second
  // goes), as a run killed there would; then the old second episode is put back, so
  // the folder holds exactly what a kill leaves: new episode 0, old episodes 1 and 2.
  const std::string old_second = ReadFile(dir + "/episode_0001.csv");
  std::filesystem::remove(dir + "/episode_0001.csv");
  std::filesystem::create_directories(dir + "/episode_0001.csv/blocker");
  EXPECT_ANY_THROW(SaveDataset(testing::SyntheticDataset(3, 6, 2), dir));
  std::filesystem::remove_all(dir + "/episode_0001.csv");
  WriteFileAtomically(dir + "/episode_0001.csv", old_second);
  const std::string e = LoadError(dir);
  EXPECT_NE(e.find("manifest.json"), std::string::npos)
      << "a mix of old and new episodes was accepted: " << e;
  // A complete rewrite loads, and no episode of the longer old dataset is left over.
  SaveDataset(testing::SyntheticDataset(2, 6, 2), dir);
  EXPECT_EQ(LoadDataset(dir).episodes.size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(dir + "/episode_0002.csv"));
}

class BadDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    SaveDataset(testing::SyntheticDataset(2, 4, 1), dir_);
  }
  void WriteCsv(const std::string& text) { WriteFileAtomically(dir_ + "/episode_0001.csv", text); }
  std::string dir_;
};

TEST_F(BadDataset, ANonNumberIsNamedByFileLineAndColumn) {
  WriteCsv("x,y,ux,uy,p\n1,2,3,4,0\n1,2,abc,4,0\n");
  const std::string error = LoadError(dir_);
  EXPECT_NE(error.find("episode_0001.csv:3: column 3 ('ux'): 'abc' is not a finite decimal number"),
            std::string::npos)
      << error;
}

TEST_F(BadDataset, NumberRulesAreTheDocumentedOnes) {  // issue 15 D8
  auto error_for = [&](const std::string& cell) {
    WriteCsv("x,y,ux,uy,p\n1,2,3,4,0\n" + cell + ",2,3,4,0\n");
    return LoadError(dir_);
  };
  // Too large for the normaliser: named with file, line and column here, not later.
  std::string e = error_for("1e200");
  EXPECT_NE(e.find("episode_0001.csv:3: column 1 ('x'): 1e200 is out of range"), std::string::npos)
      << e;
  // Hex floats, inf and nan are not decimal numbers.
  for (const char* bad : {"0x1p3", "inf", "-nan", "1e", ".", "1.2.3", "1 2"}) {
    e = error_for(bad);
    EXPECT_NE(e.find("is not a finite decimal number"), std::string::npos) << bad << ": " << e;
  }
  // Subnormals (what %.17g writes for tiny values) and the usual forms load.
  for (const char* good : {"4.9406564584124654e-324", "1e-310", "-0", "+1.5", "2.", ".5", "1E+3"}) {
    EXPECT_EQ(error_for(good), "") << good;
  }
  // A long bad cell is cut in the message.
  e = error_for(std::string(5000, '9') + "x");
  EXPECT_LT(e.size(), 400u) << e.size();
}

TEST_F(BadDataset, AByteOrderMarkIsNotPartOfTheFirstColumnName) {  // issue 15 D12
  WriteCsv("\xEF\xBB\xBFx,y,ux,uy,p\n1,2,3,4,0\n1,2,3,4,1\n");
  EXPECT_EQ(LoadError(dir_), "");
}

// Hostile input (2026-12-24): a header without rows failed later in the trainer, naming no file.
TEST_F(BadDataset, AnEpisodeWithoutRowsIsNamed) {
  WriteCsv("x,y,ux,uy,p\n");
  EXPECT_NE(LoadError(dir_).find("episode_0001.csv: no rows"), std::string::npos)
      << LoadError(dir_);
}

TEST_F(BadDataset, AMissingColumnIsNamed) {
  WriteCsv("x,y,ux,p\n1,2,3,0\n");
  const std::string error = LoadError(dir_);
  EXPECT_NE(error.find("episode_0001.csv:1: missing column 'uy'"), std::string::npos) << error;
}

TEST_F(BadDataset, AssistanceOutsideZeroOneIsRejected) {
  WriteCsv("x,y,ux,uy,p\n1,2,3,4,2\n");
  EXPECT_NE(LoadError(dir_).find("outside [0, 1]"), std::string::npos);
}

TEST_F(BadDataset, ARaggedRowIsRejected) {
  WriteCsv("x,y,ux,uy,p\n1,2,3,4\n");
  EXPECT_NE(LoadError(dir_).find(":2: has 4 cells, the header has 5"), std::string::npos);
}

TEST_F(BadDataset, ColumnsMayComeInAnyOrderWithExtras) {
  WriteCsv("time,p,uy,ux,y,x\n0.0,1,4,3,2,1\n");
  const Dataset d = LoadDataset(dir_);
  ASSERT_EQ(d.episodes[1].length(), 1);
  EXPECT_EQ(d.episodes[1].x(0, 0), 1.0);
  EXPECT_EQ(d.episodes[1].x(0, 3), 4.0);
  EXPECT_EQ(d.episodes[1].x(0, 4), 1.0);
}

TEST_F(BadDataset, AWrongManifestVersionAndBrokenJsonAreNamed) {
  WriteFileAtomically(dir_ + "/manifest.json",
                      "{\"format\": \"assistopt-dataset\", \"version\": 3}");
  EXPECT_NE(LoadError(dir_).find("field 'version' is 3"), std::string::npos);
  WriteFileAtomically(dir_ + "/manifest.json", "{not json");
  EXPECT_NE(LoadError(dir_).find("manifest.json: not valid JSON"), std::string::npos);
  // Hostile input (2026-12-24): a repeated key kept its last value without a word.
  WriteFileAtomically(dir_ + "/manifest.json",
                      "{\"format\": \"assistopt-dataset\", \"version\": 1, \"version\": 1}");
  EXPECT_NE(LoadError(dir_).find("manifest.json: key 'version' appears twice"), std::string::npos)
      << LoadError(dir_);
}

// The saved manifest with one substitution (issue 15 D9, D10).
std::string ManifestWith(const std::string& dir, const std::string& from, const std::string& to) {
  std::string text = ReadFile(dir + "/manifest.json");
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from << " not in " << text;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST_F(BadDataset, ManifestNumbersAreNotCoerced) {  // issue 15 D10
  const std::string good = ReadFile(dir_ + "/manifest.json");
  WriteFileAtomically(dir_ + "/manifest.json",
                      ManifestWith(dir_, "\"version\": 1", "\"version\": 4294967297"));
  EXPECT_NE(LoadError(dir_).find("field 'version' is 4294967297"), std::string::npos)
      << LoadError(dir_);
  for (const std::string& seed : {"1.5", "1e30", "18446744073709551616", "\"7\""}) {
    WriteFileAtomically(dir_ + "/manifest.json", good);
    WriteFileAtomically(dir_ + "/manifest.json",
                        ManifestWith(dir_, "\"seed\": 1", "\"seed\": " + seed));
    EXPECT_NE(LoadError(dir_).find("field 'seed' must be a whole number"), std::string::npos)
        << seed << ": " << LoadError(dir_);
  }
}

TEST_F(BadDataset, AnEpisodeListedTwiceIsRejected) {  // issue 15 D9
  WriteFileAtomically(dir_ + "/manifest.json",
                      ManifestWith(dir_, "\"episode_0001.csv\"", "\"episode_0000.csv\""));
  EXPECT_NE(LoadError(dir_).find("is already episodes[0]"), std::string::npos) << LoadError(dir_);
}

TEST_F(BadDataset, AFilePathEscapingTheDirectoryIsRejected) {
  WriteFileAtomically(dir_ + "/manifest.json",
                      R"({"format": "assistopt-dataset", "version": 1,
                          "layout": {"s_robot": ["x", "y"], "s_obj": [], "u": ["ux", "uy"], "p": "p"},
                          "episodes": [{"file": "../etc/passwd"}]})");
  EXPECT_NE(LoadError(dir_).find("plain relative name"), std::string::npos);
}

}  // namespace
}  // namespace assistopt::core
