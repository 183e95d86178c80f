#pragma once
// The seam beneath the station's lines: one opened GPIO chip, the few requests the station
// makes of it, and nothing else. The libgpiod implementation is the one choke point for the
// OS calls; the tests put an in-memory chip here. Failures are the OS's errno, which the
// station-lines logic turns into messages (it knows which line plays which part).

#include <expected>
#include <memory>
#include <string>
#include <vector>

#include "scanstation/common/clock.hpp"
#include "scanstation/common/error.hpp"
#include "scanstation/drivers/gpio/gpio_station_lines.hpp"

namespace scanstation::gpio {

using Errno = int;
template <typename T>
using SysResult = std::expected<T, Errno>;
using SysStatus = std::expected<void, Errno>;

enum class EdgeKind { Rising, Falling };
enum class EdgeRequest { Both, Rising };

struct Edge {
  unsigned offset = 0;
  EdgeKind kind = EdgeKind::Rising;
  Microseconds timestamp{0};  // the kernel's, CLOCK_MONOTONIC
};

class GpioChip {
 public:
  virtual ~GpioChip() = default;
  virtual std::string name() const = 0;   // "gpiochip0"
  virtual std::string label() const = 0;  // "scanstation-io"
  // ENOENT where no line has the name.
  virtual SysResult<unsigned> findLine(const std::string& lineName) = 0;
  // As the kernel reports it now (consumer of a line someone holds).
  virtual SysResult<GpioLineInfo> lineInfo(unsigned offset) = 0;
  virtual SysStatus requestOutput(unsigned offset, const std::string& consumer, bool high) = 0;
  // Requests the line as an input, reads it and releases it again.
  virtual SysResult<bool> readInput(unsigned offset, const std::string& consumer) = 0;
  virtual SysStatus requestEdges(unsigned offset, const std::string& consumer, EdgeRequest edges) = 0;
  virtual SysStatus setValue(unsigned offset, bool high) = 0;
  // Of a line this chip has requested.
  virtual SysResult<bool> getValue(unsigned offset) = 0;
  // One wait on all of `offsets` (lines requested for edges): those with edges pending, or
  // none when `timeout` passed first.
  virtual SysResult<std::vector<unsigned>> waitEdges(const std::vector<unsigned>& offsets, Microseconds timeout) = 0;
  // The edges pending on one line, oldest first (at least one after waitEdges named it).
  virtual SysResult<std::vector<Edge>> readEdges(unsigned offset) = 0;
};

// The libgpiod chip, looked up as gpiod_chip_open_lookup does: a path, a name, a number or a label.
SysResult<std::unique_ptr<GpioChip>> openGpiodChip(const std::string& chip);

// The station's lines on any chip: the logic the libgpiod backend and the tests share.
Result<std::unique_ptr<StationLines>> openStationLines(std::unique_ptr<GpioChip> chip, const StationLineNames& names,
                                                       std::shared_ptr<Clock> clock);

}  // namespace scanstation::gpio
