// libFuzzer target: data-set specs (TOML) of `earshot sim`. Speech files named by a spec
// are looked up beside it: in /dev/shm there are none, so those keys are refused.
#include "earshot/sim/dataset_spec.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  earshot::fuzz::parse_input(data, size, ".toml", [](const std::filesystem::path& path) {
    (void)earshot::sim::read_dataset_spec(path);
  });
  return 0;
}
