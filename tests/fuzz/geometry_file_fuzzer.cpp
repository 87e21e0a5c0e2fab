// libFuzzer target: array geometry files (TOML), as `--array FILE` reads them.
#include "earshot/io/geometry_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  earshot::fuzz::parse_input(data, size, ".toml", [](const std::filesystem::path& path) {
    (void)earshot::io::load_geometry_file(path);
  });
  return 0;
}
