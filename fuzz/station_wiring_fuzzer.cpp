// libFuzzer target: a station's wiring in TOML (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedStationWiring({data, size});
  return 0;
}
