#include "scanstation/server/event_bus.hpp"

namespace scanstation::server {

std::string toServerSentEvent(const StationEvent& event) {
  // dump() escapes newlines inside strings, so the data is one line, as SSE needs; bytes that are
  // not UTF-8 (a USB serial string, a path) become U+FFFD instead of an exception.
  return "id: " + std::to_string(event.id) + "\nevent: " + event.type +
         "\ndata: " + event.data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
}

void EventBus::publish(std::string type, nlohmann::json data, std::string scanId) {
  {
    std::lock_guard lock(mutex_);
    events_.push_back({++lastId_, std::move(type), std::move(data), std::move(scanId)});
    if (events_.size() > kRetained) events_.pop_front();
  }
  changed_.notify_all();
}

std::vector<StationEvent> EventBus::waitAfter(std::uint64_t lastId, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return closed_ || lastId_ > lastId; });
  std::vector<StationEvent> newer;
  if (closed_) return newer;
  for (const StationEvent& event : events_)
    if (event.id > lastId) newer.push_back(event);
  return newer;
}

std::uint64_t EventBus::lastId() const {
  std::lock_guard lock(mutex_);
  return lastId_;
}

void EventBus::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

bool EventBus::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

}  // namespace scanstation::server
