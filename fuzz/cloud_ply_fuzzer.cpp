// libFuzzer target: a point cloud in PLY (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedCloudPly({data, size});
  return 0;
}
