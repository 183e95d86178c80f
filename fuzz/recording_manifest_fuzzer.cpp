// libFuzzer target: a recording's manifest.json (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedRecordingManifest({data, size});
  return 0;
}
