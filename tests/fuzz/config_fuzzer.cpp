// libFuzzer target: earshotd's configuration file (TOML) and its cross-key checks.
#include "earshot/daemon/config.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace earshot;
  fuzz::parse_input<daemon::ConfigError>(data, size, ".toml",
                                         [](const std::filesystem::path& path) {
                                           daemon::DaemonConfig config;
                                           daemon::load_config_file(path, config);
                                           daemon::validate(config);
                                           (void)daemon::ignored_settings(config);
                                         });
  return 0;
}
