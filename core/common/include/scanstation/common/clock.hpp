#pragma once
// An injectable clock: replay and timeouts are written against it, so tests run on a
// fake clock at full speed and deterministically, and the station on the steady clock.

#include <chrono>
#include <cstdint>
#include <mutex>

namespace scanstation {

using Microseconds = std::chrono::microseconds;

class Clock {
 public:
  virtual ~Clock() = default;
  // Time since an arbitrary fixed origin.
  virtual Microseconds now() const = 0;
  // Blocks the calling thread until now() >= t (returns at once if it already is).
  virtual void sleepUntil(Microseconds t) = 0;
};

class SteadyClock final : public Clock {
 public:
  Microseconds now() const override;
  void sleepUntil(Microseconds t) override;
};

// Time moves only when someone sleeps: sleepUntil jumps straight to the deadline.
class FakeClock final : public Clock {
 public:
  Microseconds now() const override;
  void sleepUntil(Microseconds t) override;
  void advance(Microseconds dt);

 private:
  mutable std::mutex mutex_;
  Microseconds now_{0};
};

}  // namespace scanstation
