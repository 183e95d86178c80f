#include "scanstation/drivers/usb/usb_head_controller.hpp"

#include <utility>

#include "scanstation/drivers/usb/head_controller_protocol.hpp"

namespace scanstation {

UsbHeadController::UsbHeadController(std::string serial) : serial_(std::move(serial)) {}

bool UsbHeadController::connected() const {
  std::lock_guard lock(mutex_);
  return transport_ != nullptr;
}

std::string UsbHeadController::describe(const ControlSetup& setup) const {
  return "head controller " + serial_ + ": " + head_protocol::requestName(setup.request) + " (wValue " +
         std::to_string(setup.value) + ", wIndex " + std::to_string(setup.index) + ")";
}

Result<std::vector<std::uint8_t>> UsbHeadController::transfer(const ControlSetup& setup) {
  if (!transport_)
    return fail(ErrorCode::Disconnected, describe(setup) + ": the controller is not connected (" +
                                             disconnectedBecause_ + ")");
  for (int attempt = 1;; ++attempt) {
    TransferResult<std::vector<std::uint8_t>> reply = std::vector<std::uint8_t>{};
    if (setup.isIn()) {
      reply = transport_->controlIn(setup, kRequestTimeout);
    } else if (auto sent = transport_->controlOut(setup, kRequestTimeout); !sent) {
      reply = std::unexpected(sent.error());
    }
    if (reply) return std::move(*reply);
    const TransferFailure& failure = reply.error();
    switch (failure.kind) {
      case TransferFailure::Kind::Timeout:
        // Every request sets a state, so sending it again is safe (the protocol's design rule).
        if (attempt < kTries) continue;
        return fail(ErrorCode::Timeout, describe(setup) + ": no answer in " + std::to_string(kTries) + " tries of " +
                                            std::to_string(kRequestTimeout.count()) + " ms");
      case TransferFailure::Kind::Stall:
        return fail(ErrorCode::Device, describe(setup) + ": the controller refused the request (STALL)");
      case TransferFailure::Kind::NoDevice:
        transport_.reset();
        disconnectedBecause_ = "it left the bus during " + head_protocol::requestName(setup.request);
        return fail(ErrorCode::Disconnected, describe(setup) + ": the controller left the bus");
      case TransferFailure::Kind::Other:
        return fail(ErrorCode::Io, describe(setup) + ": " + failure.detail);
    }
  }
}

Status UsbHeadController::send(const Result<ControlSetup>& setup) {
  if (!setup) return fail(setup.error().context("head controller " + serial_));
  if (auto reply = transfer(*setup); !reply) return fail(reply.error());
  return {};
}

Result<ControllerIdentity> UsbHeadController::identifyLocked() {
  const ControlSetup setup = head_protocol::identify();
  auto bytes = transfer(setup);
  if (!bytes) return fail(bytes.error());
  auto identity = head_protocol::decodeIdentity(*bytes);
  if (!identity) return fail(identity.error().context(describe(setup)));
  if (identity->serial != serial_)
    return fail(ErrorCode::Corrupt, describe(setup) + ": the identity names serial \"" + identity->serial +
                                        "\", the USB serial string \"" + serial_ + "\"");
  return identity;
}

Result<ControllerIdentity> UsbHeadController::identify() {
  std::lock_guard lock(mutex_);
  return identifyLocked();
}

Status UsbHeadController::selectPattern(int index) {
  std::lock_guard lock(mutex_);
  return send(head_protocol::selectPattern(index));
}

Status UsbHeadController::setProjector(int intensityPerMille) {
  std::lock_guard lock(mutex_);
  return send(head_protocol::projector(intensityPerMille));
}

Status UsbHeadController::setExposureSync(int exposureUs, int strobeDelayUs) {
  std::lock_guard lock(mutex_);
  auto sent = send(head_protocol::exposureSync(exposureUs, strobeDelayUs));
  if (sent) exposureSync_ = ExposureSync{exposureUs, strobeDelayUs};
  return sent;
}

Result<ControllerStatus> UsbHeadController::status() {
  std::lock_guard lock(mutex_);
  const ControlSetup setup = head_protocol::getStatus();
  auto bytes = transfer(setup);
  if (!bytes) return fail(bytes.error());
  auto report = head_protocol::decodeStatusReport(*bytes);
  if (!report) return fail(report.error().context(describe(setup)));
  return report;
}

Status UsbHeadController::clearFaults(std::uint16_t faults) {
  std::lock_guard lock(mutex_);
  return send(head_protocol::clearFaults(faults));
}

Status UsbHeadController::restoreConfiguration() {
  if (auto identity = identifyLocked(); !identity) return fail(identity.error());
  if (exposureSync_) {
    if (auto sent = send(head_protocol::exposureSync(exposureSync_->exposureUs, exposureSync_->strobeDelayUs)); !sent)
      return sent;
  }
  // A returning controller's projector is taken to be off (the protocol's Hotplug section).
  return send(head_protocol::projector(0));
}

Status UsbHeadController::attach(std::shared_ptr<UsbTransport> transport) {
  std::lock_guard lock(mutex_);
  transport_ = std::move(transport);
  const bool returning = std::exchange(seenBefore_, true);
  if (!returning) return {};
  if (auto restored = restoreConfiguration(); !restored) {
    transport_.reset();
    disconnectedBecause_ = "it came back but its configuration could not be sent again: " + restored.error().message;
    return fail(restored.error().code, "head controller " + serial_ + " came back, but: " + restored.error().message);
  }
  return {};
}

void UsbHeadController::detach(const std::string& reason) {
  std::lock_guard lock(mutex_);
  transport_.reset();
  disconnectedBecause_ = reason;
}

}  // namespace scanstation
