// libFuzzer target: the dataset loader (core::LoadDataset: manifest.json + episode CSVs).
// The input is the manifest, a line "----", then the CSV of episode_0000.csv (a second
// "----" starts episode_0001.csv), so the fuzzer mutates both files and their relation.
#include <exception>
#include <filesystem>

#include "core/dataset_io.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace assistopt;
  const std::string dir = fuzz::ScratchDir("dataset") + "/data";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string_view text = fuzz::AsText(data, size);
  const std::string_view kSplit = "\n----\n";
  size_t begin = 0;
  for (int part = 0; part < 3; ++part) {
    const size_t end = text.find(kSplit, begin);
    const std::string_view piece =
        text.substr(begin, end == std::string_view::npos ? std::string_view::npos : end - begin);
    const std::string name =
        part == 0 ? "manifest.json" : "episode_000" + std::to_string(part - 1) + ".csv";
    core::WriteFileAtomically(dir + "/" + name, piece);
    if (end == std::string_view::npos) break;
    begin = end + kSplit.size();
  }
  try {
    const core::Dataset loaded = core::LoadDataset(dir);
    loaded.Validate();
  } catch (const std::exception&) {
  }
  return 0;
}
