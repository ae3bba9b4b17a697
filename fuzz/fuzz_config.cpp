// The config loader on arbitrary bytes: it must either return a Config or throw ConfigError
// (with a message), never crash, hang or throw anything else.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const granseg::Config c = granseg::load_config_string(text);
    // What was accepted must also write out and read back.
    (void)granseg::load_config_string(granseg::config_to_string(c));
  } catch (const granseg::ConfigError& e) {
    if (std::string_view(e.what()).empty()) __builtin_trap();  // an error must say something
  }
  return 0;
}
