// libFuzzer target: a head controller's identity and status report over USB (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedHeadControllerReply({data, size});
  return 0;
}
