// libFuzzer target: a Wavefront OBJ mesh (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedObj({data, size});
  return 0;
}
