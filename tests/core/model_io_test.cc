#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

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

// The file's parts, to change one and seal it again with a valid checksum (so the loader's
// own checks, not the checksum, must catch what is wrong).
struct ModelParts {
  std::string header;     // JSON text
  long long weights = 0;  // count line
  std::string weight_bytes;
  static ModelParts Of(const std::string& bytes) {
    ModelParts p;
    const size_t h = bytes.find("header ");
    const size_t h_end = bytes.find('\n', h);
    const size_t n = std::stoull(bytes.substr(h + 7, h_end - h - 7));
    p.header = bytes.substr(h_end + 1, n);
    const size_t w = h_end + 1 + n;
    const size_t w_end = bytes.find('\n', w);
    p.weights = std::stoll(bytes.substr(w + 8, w_end - w - 8));
    p.weight_bytes = bytes.substr(w_end + 1, static_cast<size_t>(p.weights) * sizeof(double));
    return p;
  }
  std::string Seal() const {
    std::string out = "assistopt-model\nversion 1\nheader " + std::to_string(header.size()) + "\n" +
                      header + "weights " + std::to_string(weights) + "\n" + weight_bytes;
    uint64_t hash = 1469598103934665603ULL;
    for (unsigned char c : out) {
      hash ^= c;
      hash *= 1099511628211ULL;
    }
    char sum[40];
    std::snprintf(sum, sizeof(sum), "checksum %016llx\n", static_cast<unsigned long long>(hash));
    return out + sum;
  }
};

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from << " not in " << text;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST_F(CorruptModelFile, TheResealedOriginalLoads) {  // the helper itself is right
  EXPECT_EQ(LoadError(Write("resealed.model", ModelParts::Of(bytes_).Seal())), "");
}

// Hostile input (2026-12-24): valid JSON that is not an object failed as a bare
// "cannot use value() with array".
TEST_F(CorruptModelFile, AHeaderThatIsNotAJsonObjectIsNamed) {
  for (const std::string header : {"[1,2,3]", "42", "\"lstm\""}) {
    ModelParts p = ModelParts::Of(bytes_);
    p.header = header;
    const std::string error = LoadError(Write("array.model", p.Seal()));
    EXPECT_NE(error.find("array.model': header is not a JSON object"), std::string::npos)
        << header << ": " << error;
  }
}

// Hostile input (2026-12-24): a header with a repeated key (the last one won) or a NUL byte
// loaded without a word.
TEST_F(CorruptModelFile, AHeaderWithARepeatedKeyOrANulByteIsRefused) {
  ModelParts p = ModelParts::Of(bytes_);
  p.header = Replaced(p.header, "{\"cell\"", "{\"hidden\":4,\"cell\"");
  EXPECT_NE(LoadError(Write("twice.model", p.Seal()))
                .find("twice.model': header: key 'hidden' appears twice in (top level)"),
            std::string::npos)
      << LoadError(Write("twice.model", p.Seal()));
  p = ModelParts::Of(bytes_);
  p.header += std::string(1, '\0');
  EXPECT_NE(LoadError(Write("nul.model", p.Seal())).find("header: a NUL byte at offset"),
            std::string::npos)
      << LoadError(Write("nul.model", p.Seal()));
}

TEST_F(CorruptModelFile, AbsurdWeightsScalesAndUnknownHeaderKeysAreRejected) {  // hostile input
  ModelParts p = ModelParts::Of(bytes_);
  const double huge = 1e300;
  std::memcpy(p.weight_bytes.data() + 2 * sizeof(double), &huge, sizeof(double));
  EXPECT_NE(LoadError(Write("huge.model", p.Seal())).find("weight 2 is beyond 1e6"),
            std::string::npos);
  p = ModelParts::Of(bytes_);
  p.header = Replaced(p.header, "{\"cell\"", "{\"extra\":1,\"cell\"");
  EXPECT_NE(LoadError(Write("extra.model", p.Seal())).find("field 'extra' is not a model header"),
            std::string::npos);
  p = ModelParts::Of(bytes_);
  nlohmann::json header = nlohmann::json::parse(p.header);
  header["normalizer"]["scale"][0] = 1e-308;
  p.header = header.dump();
  EXPECT_NE(LoadError(Write("scale.model", p.Seal())).find("has a scale outside [1e-12, 1e12]"),
            std::string::npos);
}

TEST_F(CorruptModelFile, NonFiniteWeightsAreRejectedAndNeverWritten) {  // issue 15 D2
  ModelParts p = ModelParts::Of(bytes_);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(p.weight_bytes.data() + 3 * sizeof(double), &nan, sizeof(double));
  const std::string error = LoadError(Write("nan.model", p.Seal()));
  EXPECT_NE(error.find("weight 3 is not finite"), std::string::npos) << error;
  AutoregressiveModel m = testing::RandomModel(Layout::Toy2d(), 4, 6);
  m.mutable_weights().flat()[5] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SaveModel(m, TempPath("inf.model")), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(TempPath("inf.model")));
}

TEST_F(CorruptModelFile, AClaimedHiddenSizeIsCheckedBeforeAllocating) {  // issue 15 D7, D11
  const ModelParts good = ModelParts::Of(bytes_);
  for (const auto& [hidden, why] :
       std::vector<std::pair<std::string, std::string>>{{"5000", "is outside [1, 4096]"},
                                                        {"536870912", "is outside [1, 4096]"},
                                                        {"16.7", "must be an integer"},
                                                        {"\"4\"", "must be an integer"},
                                                        {"0", "is outside"},
                                                        // 2^63 was shown wrapped negative
                                                        {"9223372036854775808",
                                                         "'hidden' = 9223372036854775808 is "
                                                         "outside"},
                                                        {"-5", "'hidden' = -5 is outside"}}) {
    ModelParts p = good;
    p.header = Replaced(p.header, "\"hidden\":4", "\"hidden\":" + hidden);
    const auto t0 = std::chrono::steady_clock::now();
    const std::string error = LoadError(Write("hidden.model", p.Seal()));
    EXPECT_NE(error.find(why), std::string::npos) << hidden << ": " << error;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
  }
  // A hidden size in range that does not match the weight count: named, nothing allocated.
  ModelParts p = good;
  p.header = Replaced(p.header, "\"hidden\":4", "\"hidden\":4000");
  EXPECT_NE(LoadError(Write("hidden.model", p.Seal())).find("values, hidden 4000"),
            std::string::npos);
  // The cell: only "lstm".
  for (const std::string& cell : {std::string("\"gru\""), std::string("42")}) {
    ModelParts q = good;
    q.header = Replaced(q.header, "\"cell\":\"lstm\"", "\"cell\":" + cell);
    EXPECT_NE(LoadError(Write("cell.model", q.Seal())).find("field 'cell' must be"),
              std::string::npos);
  }
}

TEST_F(CorruptModelFile, MessagesStayShortAndCountRight) {  // issue 15 D12
  auto error_of = [&](const std::string& bytes) {
    try {
      LoadModel(Write("bad.model", bytes), Layout::Toy2d());
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // A 5 MB version line is quoted in a few dozen characters.
  std::string e = error_of("assistopt-model\nversion " + std::string(5 << 20, '7') + "\n");
  EXPECT_NE(e.find("field 'version' has invalid value"), std::string::npos) << e.substr(0, 200);
  EXPECT_LT(e.size(), 300u);
  // A huge non-lstm cell value, the same.
  ModelParts parts = ModelParts::Of(bytes_);
  parts.header =
      Replaced(parts.header, "\"cell\":\"lstm\"", "\"cell\":\"" + std::string(100000, 'g') + "\"");
  e = error_of(parts.Seal());
  EXPECT_NE(e.find("field 'cell' must be"), std::string::npos) << e.substr(0, 200);
  EXPECT_LT(e.size(), 400u);
  // Offsets and scales of different lengths are both counted (was "has 7 dimensions, layout has
  // 7").
  parts = ModelParts::Of(bytes_);
  const size_t scale = parts.header.find("\"scale\":[");
  ASSERT_NE(scale, std::string::npos);
  parts.header.insert(scale + 9, "1.0,");
  e = error_of(parts.Seal());
  EXPECT_NE(e.find("7 offsets and 8 scales, the layout has 7 dimensions"), std::string::npos) << e;
}

TEST(ModelFile, NotARegularFileIsRefusedBeforeReading) {  // issue 15 D13
  EXPECT_NE(LoadError("/dev/zero").find("not a regular file"), std::string::npos);
  EXPECT_NE(LoadError(std::filesystem::temp_directory_path().string()).find("a folder"),
            std::string::npos);
}

TEST(Model, RejectsInputsOfTheWrongSize) {
  const AutoregressiveModel model = testing::RandomModel(Layout::Toy2d(), 4, 8);
  LstmState next;
  Eigen::VectorXd pred;
  EXPECT_THROW(model.Step(model.InitialState(), Eigen::VectorXd::Zero(6), &next, &pred),
               std::invalid_argument);
  EXPECT_THROW(model.Step(LstmState::Zero(5), Eigen::VectorXd::Zero(7), &next, &pred),
               std::invalid_argument);
  EXPECT_THROW(model.PredictSequence(StepMatrix::Zero(3, 8)), std::invalid_argument);
}

TEST(ModelFile, AMissingFileIsNamed) {
  const std::string error = LoadError("/nonexistent/dir/x.model");
  EXPECT_NE(error.find("/nonexistent/dir/x.model"), std::string::npos) << error;
}

}  // namespace
}  // namespace assistopt::core
