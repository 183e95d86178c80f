#include "scanstation/common/clock.hpp"

#include <thread>

namespace scanstation {

Microseconds SteadyClock::now() const {
  return std::chrono::duration_cast<Microseconds>(std::chrono::steady_clock::now().time_since_epoch());
}

void SteadyClock::sleepUntil(Microseconds t) {
  const auto delay = t - now();
  if (delay > Microseconds::zero()) std::this_thread::sleep_for(delay);
}

Microseconds FakeClock::now() const {
  std::lock_guard lock(mutex_);
  return now_;
}

void FakeClock::sleepUntil(Microseconds t) {
  std::lock_guard lock(mutex_);
  if (t > now_) now_ = t;
}

void FakeClock::advance(Microseconds dt) {
  std::lock_guard lock(mutex_);
  now_ += dt;
}

}  // namespace scanstation
