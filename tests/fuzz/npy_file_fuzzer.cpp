// libFuzzer target: .npy arrays (features, goldens, fbank weights).
#include "earshot/io/npy_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  earshot::fuzz::parse_input(data, size, ".npy", [](const std::filesystem::path& path) {
    (void)earshot::io::read_npy(path);
  });
  return 0;
}
