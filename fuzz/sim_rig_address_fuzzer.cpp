// libFuzzer target: the simulated rig's address (sim:PATH?faults) (fuzz/targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scanstation::fuzz::feedSimRigAddress({data, size});
  return 0;
}
