// libFuzzer target: a garment folder's garment.json (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedGarmentJson({data, size});
  return 0;
}
