// libFuzzer target: a recorded frame in PNG (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedPng({data, size});
  return 0;
}
