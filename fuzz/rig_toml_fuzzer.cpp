// libFuzzer target: a rig definition in TOML (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedRigToml({data, size});
  return 0;
}
