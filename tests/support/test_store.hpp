#pragma once
// A store's options for unit tests: one fixed station key (so that a store opened again reads what
// it wrote) and its work on /dev/shm (tmpfs), as the daemon's would be.

#include <algorithm>

#include "scanstation/server/store.hpp"

namespace scanstation::test {

// The station key of every test store: `fill` (the same byte 32 times); another byte is another station.
inline server::SecretKey testStationKey(std::byte fill = std::byte{0x5c}) {
  return server::SecretKey::filledBy([fill](std::span<std::byte, server::SecretKey::kSize> out) -> Status {
           std::ranges::fill(out, fill);
           return {};
         })
      .value();
}

inline server::StoreOptions storeOptions(std::byte fill = std::byte{0x5c}) { return {testStationKey(fill), "/dev/shm"}; }

}  // namespace scanstation::test
