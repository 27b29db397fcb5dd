#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "core/model.h"
#include "tests/core/test_util.h"

namespace assistopt::core {
namespace {

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "assistopt_model_io_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string LoadError(const std::string& path) {
  try {
    LoadModel(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ModelFile, RoundTripIsExact) {
  const Layout layout = Layout::Toy2d();
  AutoregressiveModel model = testing::RandomModel(layout, 9, 5);
  model.metadata()["trained_on"] = "unit test";
  const std::string path = TempPath("roundtrip.model");
  SaveModel(model, path);
  const AutoregressiveModel loaded = LoadModel(path, layout);
  EXPECT_EQ(loaded.weights().flat(), model.weights().flat());
  EXPECT_EQ(loaded.normalizer().offset(), model.normalizer().offset());
  EXPECT_EQ(loaded.normalizer().scale(), model.normalizer().scale());
  EXPECT_EQ(loaded.layout(), layout);
  EXPECT_EQ(loaded.metadata().at("trained_on"), "unit test");
  EXPECT_EQ(loaded.hidden(), 9);
}

class CorruptModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = TempPath("good.model");
    SaveModel(testing::RandomModel(Layout::Toy2d(), 4, 6), path_);
    bytes_ = ReadFile(path_);
  }
  std::string Write(const std::string& name, const std::string& bytes) {
    const std::string p = TempPath(name);
    WriteFileAtomically(p, bytes);
    return p;
  }
  std::string path_, bytes_;
};

TEST_F(CorruptModelFile, AFlippedWeightByteFailsTheChecksum) {
  std::string bad = bytes_;
  bad[bad.size() - 40] ^= 0x10;
  const std::string error = LoadError(Write("flipped.model", bad));
  EXPECT_NE(error.find("checksum mismatch"), std::string::npos) << error;
  EXPECT_NE(error.find("flipped.model"), std::string::npos) << error;
}

TEST_F(CorruptModelFile, ATruncatedFileIsRejected) {
  for (size_t keep : {size_t{5}, size_t{40}, bytes_.size() / 2, bytes_.size() - 3}) {
    const std::string error = LoadError(Write("truncated.model", bytes_.substr(0, keep)));
    EXPECT_FALSE(error.empty()) << "kept " << keep << " bytes";
    EXPECT_NE(error.find("truncated.model"), std::string::npos) << error;
  }
}

TEST_F(CorruptModelFile, AnotherVersionIsRejectedByNumber) {
  std::string bad = bytes_;
  bad.replace(bad.find("version 1"), 9, "version 7");
  const std::string error = LoadError(Write("version.model", bad));
  EXPECT_NE(error.find("version 7 is not supported"), std::string::npos) << error;
}

TEST_F(CorruptModelFile, NotAModelIsRejectedByMagic) {
  const std::string error = LoadError(Write("magic.model", "hello world\n"));
  EXPECT_NE(error.find("bad magic"), std::string::npos) << error;
}

TEST_F(CorruptModelFile, ALayoutMismatchNamesBothLayouts) {
  try {
    LoadModel(path_, Layout::Washing());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("layout mismatch"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("agent_x"), std::string::npos) << e.what();
  }
}

TEST(Model, RejectsInputsOfTheWrongSize) {
  const AutoregressiveModel model = testing::RandomModel(Layout::Toy2d(), 4, 8);
  LstmState next;
  Eigen::VectorXd pred;
  EXPECT_THROW(model.Step(model.InitialState(), Eigen::VectorXd::Zero(6), &next, &pred), std::invalid_argument);
  EXPECT_THROW(model.Step(LstmState::Zero(5), Eigen::VectorXd::Zero(7), &next, &pred), std::invalid_argument);
  EXPECT_THROW(model.PredictSequence(StepMatrix::Zero(3, 8)), std::invalid_argument);
}

TEST(ModelFile, AMissingFileIsNamed) {
  const std::string error = LoadError("/nonexistent/dir/x.model");
  EXPECT_NE(error.find("/nonexistent/dir/x.model"), std::string::npos) << error;
}

}  // namespace
}  // namespace assistopt::core
