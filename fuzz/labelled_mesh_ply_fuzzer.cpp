// libFuzzer target: a body's or a garment's labelled mesh (body.ply, garment.ply) (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedLabelledMeshPly({data, size});
  return 0;
}
