// libFuzzer target: model files (.eshm), as `--model` reads them.
#include "earshot/io/model_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  earshot::fuzz::parse_input(data, size, ".eshm", [](const std::filesystem::path& path) {
    (void)earshot::io::read_model_file(path);
  });
  return 0;
}
