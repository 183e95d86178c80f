// libFuzzer target: the strokes document of a sketch from the touch screen (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedSketch({data, size});
  return 0;
}
