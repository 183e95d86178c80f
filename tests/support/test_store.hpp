#pragma once
// A store for unit tests: one fixed station key (so that a store opened again reads what it wrote),
// its work on /dev/shm (tmpfs), as the daemon's would be, in a temporary data folder; and a ready
// scan to put in it.

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "scanstation/server/store.hpp"
#include "test_recording.hpp"

namespace scanstation::test {

// The station key of every test store: `fill` (the same byte 32 times); another byte is another station.
inline server::SecretKey testStationKey(std::byte fill = std::byte{0x5c}) {
  return server::SecretKey::filledBy([fill](std::span<std::byte, server::SecretKey::kSize> out) -> Status {
           std::ranges::fill(out, fill);
           return {};
         })
      .value();
}

inline server::StoreOptions storeOptions(std::byte fill = std::byte{0x5c}) {
  return {testStationKey(fill), "/dev/shm"};
}

// A ready customer scan `id`, with its consent, created now.
inline server::ScanRecord readyScan(const std::string& id) {
  server::ScanRecord scan;
  scan.id = id;
  scan.state = server::ScanState::Ready;
  scan.createdAtMs = scan.updatedAtMs = server::unixMillisecondsNow();
  scan.consent = {"2026-12", 86400, scan.createdAtMs, false};
  return scan;
}

// A store in a data folder of its own, opened at set-up; open() again is the daemon's next start.
class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override { open(); }
  void open() {
    store_.reset();
    auto opened = server::Store::open(data(), storeOptions());
    ASSERT_TRUE(opened) << opened.error().message;
    store_ = std::move(*opened);
  }
  std::filesystem::path data() const { return temp_.path() / "data"; }

  TempFolder temp_;
  std::unique_ptr<server::Store> store_;
};

}  // namespace scanstation::test
