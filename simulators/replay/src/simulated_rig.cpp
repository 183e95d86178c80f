#include "scanstation/simulators/simulated_rig.hpp"

#include <algorithm>
#include <optional>

#include "scanstation/common/parallel.hpp"

namespace scanstation {
namespace {

constexpr Microseconds kWaitStep{10'000};

std::string millisecondsText(Microseconds t) { return std::to_string(t.count() / 1000) + " ms"; }

}  // namespace

Result<std::unique_ptr<SimulatedRig>> SimulatedRig::create(SimulatedRigOptions options, std::shared_ptr<Clock> clock) {
  auto recording = Recording::open(options.recording);
  if (!recording) return fail(recording.error());
  const RigDefinition& rig = recording->manifest().rig;
  const auto frameCount = std::size_t(rig.patterns.frameCount());
  for (const auto& [key, faults] : {std::pair{"disconnect", &options.disconnects},
                                    {"timeout", &options.timeouts},
                                    {"corrupt", &options.corruptions}}) {
    for (const auto& fault : *faults) {
      if (rig.findHead(fault.headId) == nullptr)
        return fail(ErrorCode::InvalidInput, "simulated rig: a fault names head '" + fault.headId + "', which rig " +
                                                 rig.name + " does not have");
      // A fault past the last frame would never fire, and a test relying on it would pass unseen.
      if (fault.frame >= frameCount)
        return fail(ErrorCode::InvalidInput, "simulated rig: " + std::string(key) + "=" + fault.headId + ":" +
                                                 std::to_string(fault.frame) + ": a head of rig " + rig.name + " has " +
                                                 std::to_string(frameCount) + " frames, numbered from 0");
    }
  }
  return std::unique_ptr<SimulatedRig>(new SimulatedRig(std::move(*recording), std::move(options), std::move(clock)));
}

SimulatedRig::SimulatedRig(Recording recording, SimulatedRigOptions options, std::shared_ptr<Clock> clock)
    : Rig(recording.manifest().rig, std::move(clock)), recording_(std::move(recording)), options_(std::move(options)) {}

Status SimulatedRig::doOpen() {
  disconnectedByFault_.clear();
  return {};
}

Result<std::vector<HeadInfo>> SimulatedRig::doHeads() {
  std::vector<HeadInfo> heads;
  for (const Head& head : definition().heads) {
    HeadInfo info{head.id, head.serial, true, "ok"};
    if (recording_.manifest().findHead(head.id) == nullptr) {
      info.connected = false;
      info.status = "absent from the recording";
    } else if (disconnectedByFault_.contains(head.id)) {
      info.connected = false;
      info.status = "disconnected (injected fault)";
    }
    heads.push_back(std::move(info));
  }
  return heads;
}

Status SimulatedRig::doConfigure(const RigConfiguration&) { return {}; }

bool SimulatedRig::waitUntil(Microseconds deadline) {
  while (clock().now() < deadline) {
    if (abortRequested()) return false;
    clock().sleepUntil(std::min(deadline, clock().now() + kWaitStep));
  }
  return !abortRequested();
}

const SimulatedRigOptions::FrameFault* SimulatedRig::findFault(const std::vector<SimulatedRigOptions::FrameFault>& faults,
                                                               const std::string& head, std::size_t frame) const {
  const auto it = std::ranges::find_if(faults, [&](const auto& f) { return f.headId == head && f.frame == frame; });
  return it == faults.end() ? nullptr : &*it;
}

Status SimulatedRig::doCapture(std::size_t, const std::vector<std::string>& heads, const FrameSink& deliver) {
  // All heads of a group expose frame k together, as the trigger line fires them: replay
  // in recorded time order, heads in schedule order within one instant.
  struct Pending {
    Microseconds timestamp;
    std::size_t order;
    const HeadRecording* head;
    std::size_t index;
  };
  std::vector<Pending> pending;
  for (std::size_t h = 0; h < heads.size(); ++h) {
    const HeadRecording* recorded = recording_.manifest().findHead(heads[h]);
    for (std::size_t i = 0; i < recorded->frames.size(); ++i)
      pending.push_back({Microseconds(recorded->frames[i].timestampUs), h, recorded, i});
  }
  std::ranges::sort(pending, [](const Pending& a, const Pending& b) {
    return std::tie(a.timestamp, a.index, a.order) < std::tie(b.timestamp, b.index, b.order);
  });
  if (pending.empty()) return {};

  // Read and check the group's frames up front, on all cores: a paced replay then keeps the
  // rig's real frame rate, which decoding PNG one frame at a time cannot. A frame that fails
  // to load fails the capture when it is due, as a real head would.
  std::vector<std::optional<Result<GrayImage>>> loaded(pending.size());
  (void)parallelFor(pending.size(), 0, [&](std::size_t k) -> Status {
    loaded[k] = recording_.loadFrame(*pending[k].head, pending[k].index);
    return {};
  });

  const Microseconds clockStart = clock().now();
  const Microseconds sceneStart = pending.front().timestamp;
  const auto frameTimeout = configuration().frameTimeout;
  for (std::size_t k = 0; k < pending.size(); ++k) {
    const Pending& p = pending[k];
    const std::string& id = p.head->headId;
    const FrameRecord& record = p.head->frames[p.index];
    const std::string where = "head " + id + " (serial " + p.head->serial + ")";
    // Paced, the interlock opens when its time comes: wait for the earlier of it and the frame.
    const bool interlockDue = options_.interlockOpensAt && p.timestamp >= *options_.interlockOpensAt;
    const Microseconds due = interlockDue ? std::max(*options_.interlockOpensAt, sceneStart) : p.timestamp;
    if (options_.realTimePacing && !waitUntil(clockStart + (due - sceneStart)))
      return fail(ErrorCode::Aborted, "capture aborted");
    if (interlockDue) {
      emit({RigEventKind::InterlockOpened, clock().now(), "",
            "door interlock opened " + millisecondsText(*options_.interlockOpensAt) + " into the scan"});
      return fail(ErrorCode::Interlock, "the door interlock opened " + millisecondsText(*options_.interlockOpensAt) +
                                            " into the scan: projectors off, capture stopped");
    }
    if (findFault(options_.disconnects, id, p.index) != nullptr) {
      disconnectedByFault_.insert(id);
      emit({RigEventKind::HeadDisconnected, clock().now(), id, where + " disconnected after " + std::to_string(p.index) + " frames"});
      return fail(ErrorCode::Disconnected, where + ": disconnected after " + std::to_string(p.index) + " frames");
    }
    if (findFault(options_.timeouts, id, p.index) != nullptr) {
      if (!waitUntil(clock().now() + frameTimeout)) return fail(ErrorCode::Aborted, "capture aborted");
      const std::string message = where + ": no frame within " + millisecondsText(frameTimeout) + " (frame " +
                                  std::to_string(p.index) + ", " + record.pattern.name() + ")";
      emit({RigEventKind::HeadTimeout, clock().now(), id, message});
      return fail(ErrorCode::Timeout, message);
    }
    auto& image = *loaded[k];
    if (!image) return fail(image.error());
    if (findFault(options_.corruptions, id, p.index) != nullptr) image->pixels.resize(image->pixels.size() / 2);
    Frame frame{id, p.index, record.pattern, record.exposureUs, p.timestamp, std::move(*image)};
    if (auto ok = deliver(std::move(frame)); !ok) return ok;
  }
  return {};
}

}  // namespace scanstation
