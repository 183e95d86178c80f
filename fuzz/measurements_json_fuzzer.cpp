// libFuzzer target: a body folder's measurements.json (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedMeasurementsJson({data, size});
  return 0;
}
