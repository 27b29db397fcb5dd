// libFuzzer target: the model-file loader (core::LoadModel) on arbitrary bytes.
#include <exception>

#include "core/layout.h"
#include "core/model.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace assistopt;
  const std::string path = fuzz::ScratchDir("model") + "/input.model";
  core::WriteFileAtomically(path, fuzz::AsText(data, size));
  try {
    const core::AutoregressiveModel model = core::LoadModel(path, core::Layout::Toy2d());
    // A model that loads must be usable: one step from its initial state.
    (void)model.InitialState();
  } catch (const std::exception&) {
    // A clear error is the expected answer to bad input.
  }
  return 0;
}
