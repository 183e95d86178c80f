// libFuzzer target: the semantic body's level of detail in TOML (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedLevelOfDetail({data, size});
  return 0;
}
