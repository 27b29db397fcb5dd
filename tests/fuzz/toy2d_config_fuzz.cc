// libFuzzer target: the strict YAML config loader of the toy2d experiment (all of its
// sections, the solver registry's option parsing and every range rule).
#include <exception>
#include <string>

#include "experiments/toy2d_experiment.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace assistopt;
  try {
    const experiments::Toy2dExperimentConfig config =
        experiments::ParseToy2dConfig(std::string(fuzz::AsText(data, size)), "fuzz.yaml");
    // What loads is valid by the loader's own rules, and writes back.
    std::string why;
    if (!config.IsValid(&why)) __builtin_trap();
    (void)experiments::ToJson(config).dump();
  } catch (const std::exception&) {
  }
  return 0;
}
