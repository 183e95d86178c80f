#pragma once
// The station's events, for the Server-Sent Events streams: state changes of scans, progress
// per stage, rig faults and interlock changes. Each event has a sequence number (the SSE id);
// the last kRetained are kept, so a client that was away briefly catches up. An event of one scan
// carries that scan's id, and only that scan's stream sends it: a customer's screen never learns
// of another customer's scan; station events (the rig, busy or idle) have none and go to every stream.
//
// Threads: publish from any thread; each stream waits on its own thread.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace scanstation::server {

struct StationEvent {
  std::uint64_t id = 0;
  std::string type;  // "scan", "progress", "garment" (a scan's); "rig", "station" (the station's)
  nlohmann::json data;
  std::string scanId;  // the scan it belongs to; empty for the station's
};

// "id: N\nevent: TYPE\ndata: JSON\n\n"
std::string toServerSentEvent(const StationEvent& event);

class EventBus {
 public:
  static constexpr std::size_t kRetained = 1024;

  void publish(std::string type, nlohmann::json data, std::string scanId = {});
  // The events after `lastId`; waits up to `timeout` for one when there is none yet. Empty
  // after the timeout, or at once when the bus is closed.
  std::vector<StationEvent> waitAfter(std::uint64_t lastId, std::chrono::milliseconds timeout);
  std::uint64_t lastId() const;
  // Wakes every waiting stream for good (the daemon is stopping).
  void close();
  bool closed() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<StationEvent> events_;
  std::uint64_t lastId_ = 0;
  bool closed_ = false;
};

}  // namespace scanstation::server
