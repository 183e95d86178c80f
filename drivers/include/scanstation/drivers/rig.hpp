#pragma once
// The one hardware interface that the real rig (V4L2 cameras, USB head controllers, GPIO
// lines) and the simulated rig both implement.
//
// The state machine lives here, once: the public calls check the state, time and log the
// call, and validate what the backend delivers; a backend implements only the protected
// hooks. States: Closed -open-> Open -configure-> Configured -capture-> (Capturing) ->
// Configured; close() from any state. An illegal call returns ErrorCode::InvalidState.
//
// Threads: open, heads, configure, capture and close are called from one controlling thread;
// abort() may be called from any thread and makes a running capture return
// ErrorCode::Aborted promptly. Frames and events are delivered on the capturing thread
// (events may also come from a backend's own thread: the handler must be thread-safe).

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "scanstation/common/clock.hpp"
#include "scanstation/common/error.hpp"
#include "scanstation/common/gray_image.hpp"
#include "scanstation/drivers/rig_event.hpp"
#include "scanstation/rig/rig_definition.hpp"

namespace scanstation {

struct HeadInfo {
  std::string id;
  std::string serial;
  bool connected = false;
  std::string status;  // a person-readable line: "ok", "absent from recording", "42 C"...
};

struct RigConfiguration {
  std::map<std::string, int> exposureUs;  // per head id; heads not named keep the rig's exposure
  Microseconds frameTimeout{500'000};     // longest wait for any one frame
};

struct Frame {
  std::string headId;
  std::size_t index = 0;  // position in the rig's pattern set
  PatternFrame pattern;
  int exposureUs = 0;
  Microseconds timestamp{0};  // from the start of the scan
  GrayImage image;
};

// Receives each frame as it arrives; an error it returns stops the capture with that error.
using FrameSink = std::function<Status(Frame&&)>;

struct CaptureReport {
  std::size_t group = 0;
  std::vector<std::string> headsCaptured;
  std::vector<std::string> headsMissing;  // in the group, but not connected when it fired
  std::size_t frames = 0;
  Microseconds duration{0};  // on the rig's clock
};

class Rig {
 public:
  enum class State { Closed, Open, Configured, Capturing };

  virtual ~Rig();
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  Status open();
  Result<std::vector<HeadInfo>> heads();
  Status configure(const RigConfiguration& configuration);
  // Fires one group of the schedule: every connected head of the group projects each pattern
  // and captures each frame. Fails (naming the head) when a head disconnects, times out or
  // delivers a corrupt frame, when the interlock opens, or when abort() is called.
  Result<CaptureReport> capture(std::size_t group, const FrameSink& sink);
  void abort();
  void close();

  State state() const;
  bool interlockOpen() const { return interlockOpen_.load(); }
  const RigDefinition& definition() const { return definition_; }
  // Called for every event; set before open().
  void setEventHandler(std::function<void(const RigEvent&)> handler);

 protected:
  Rig(RigDefinition definition, std::shared_ptr<Clock> clock);

  virtual Status doOpen() = 0;
  virtual Result<std::vector<HeadInfo>> doHeads() = 0;
  virtual Status doConfigure(const RigConfiguration& configuration) = 0;
  // Delivers the frames of `heads` (the group's connected heads) through `deliver`, in time
  // order, and returns when all are delivered or something failed. Must stop soon after
  // abortRequested() becomes true (doAbort() is called then, to wake any wait).
  virtual Status doCapture(std::size_t group, const std::vector<std::string>& heads, const FrameSink& deliver) = 0;
  virtual void doAbort() {}
  virtual void doClose() = 0;

  // For backends: report an event (updates connectivity and interlock state, then the handler).
  void emit(RigEvent event);
  bool abortRequested() const { return abortRequested_.load(); }
  Clock& clock() { return *clock_; }
  const RigConfiguration& configuration() const { return configuration_; }

 private:
  Status checkState(std::string_view operation, std::initializer_list<State> allowed) const;
  Status checkFrame(const Frame& frame, std::map<std::string, std::size_t>& nextIndex) const;

  RigDefinition definition_;
  std::vector<PatternFrame> patterns_;  // the definition's pattern set, in order
  std::shared_ptr<Clock> clock_;
  RigConfiguration configuration_;
  mutable std::mutex mutex_;
  State state_ = State::Closed;
  std::set<std::string> disconnected_;
  std::function<void(const RigEvent&)> eventHandler_;
  std::atomic<bool> abortRequested_{false};
  std::atomic<bool> interlockOpen_{false};
};

std::string_view toString(Rig::State state);

}  // namespace scanstation
