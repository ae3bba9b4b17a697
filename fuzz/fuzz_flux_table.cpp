// The flux.csv reader on arbitrary bytes: a table or FluxTableError, nothing else.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flux/flux_table.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto t = granseg::parse_flux_csv(std::string(reinterpret_cast<const char*>(data), size), "fuzz.csv");
    for (const auto& w : t.windows) {
      for (const auto& p : t.of(w)) {
        if (!(p.n >= 0) || !(p.rate >= 0) || !(p.rate_stderr >= 0) || !std::isfinite(p.rate)) __builtin_trap();
        if (p.n == 0 && p.rate != 0) __builtin_trap();
      }
    }
  } catch (const granseg::FluxTableError&) {
  }
  return 0;
}
