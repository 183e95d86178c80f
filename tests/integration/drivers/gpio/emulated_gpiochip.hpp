#pragma once
// An emulated GPIO chip for tests under umockdev (docs: hardware-and-test-facts §3), for any
// test that needs the station's GPIO board: the real libgpiod 1.6 code path runs against it,
// in this process (its fds are this process's own, so a spawned program cannot use them).
//
// It answers the v1 GPIO character-device ioctls: chip info, line info (names, consumers,
// direction), line handles (their values read and set; every set is recorded with a
// CLOCK_MONOTONIC timestamp, so a test sees pulses) and line events (the fd is the read end of
// a real socket pair, so waits and timeouts behave as with the kernel; the test "hardware"
// drives an input and the edge event is written into it). What the kernel answers and this
// does not: a value read on an event fd (ENOTTY, the fd is not the chip's), and the v2 ioctls.
//
// Threads: umockdev calls the handler on its own thread; every call here may come from any
// thread. Destroy whatever holds the chip's lines (libgpiod's chip) before the chip.

#include <umockdev.h>

#include <memory>
#include <string>
#include <vector>

#include "scanstation/common/clock.hpp"
#include "scanstation/common/error.hpp"

namespace scanstation::testing {

struct LevelChange {
  bool high = false;
  Microseconds at{0};  // CLOCK_MONOTONIC
};

class EmulatedGpioChip {
 public:
  // Adds /dev/<name> and its sysfs device to `testbed`: line i is named lineNames[i] (an empty
  // name leaves it unnamed). Every line reads HIGH until it is driven or set. Chips added to
  // one testbed need distinct names.
  EmulatedGpioChip(UMockdevTestbed* testbed, std::string name, std::string label, std::vector<std::string> lineNames);
  ~EmulatedGpioChip();
  EmulatedGpioChip(const EmulatedGpioChip&) = delete;
  EmulatedGpioChip& operator=(const EmulatedGpioChip&) = delete;

  std::string path() const;  // "/dev/gpiochip0"

  // The hardware drives an input line to `high`: the edge's CLOCK_MONOTONIC time, which an
  // edge-event request on the line reports. Fails for an unknown line, a line a program drives
  // (an output), and a level the line already has (no edge).
  Result<Microseconds> drive(const std::string& line, bool high);
  // Every value programs set on the line, the output request's initial value first.
  std::vector<LevelChange> history(const std::string& line) const;
  // Another program holds the line (as an output) under `consumer`.
  Status hold(const std::string& line, std::string consumer);

  struct State;  // the emulation, shared with umockdev's thread

 private:
  UMockdevTestbed* testbed_;
  std::unique_ptr<State> state_;
  UMockdevIoctlBase* handler_ = nullptr;
};

}  // namespace scanstation::testing
