#pragma once
// The project's one error style (docs/errors.md): expected failures are values.
// A function that can fail returns Result<T>; its Error says what went wrong and where,
// in words an operator or a developer can act on. Nothing here throws.

#include <expected>
#include <string>
#include <string_view>

namespace scanstation {

enum class ErrorCode {
  InvalidInput,   // a file, option or request that is malformed or out of range
  NotFound,       // a file, head or item that does not exist
  Io,             // the operating system refused a read or write
  Corrupt,        // data that fails its own checks (checksum, truncation, size)
  Unsupported,    // a version or feature this build does not know
  InvalidState,   // an operation called in a state that does not allow it
  Timeout,        // a device did not answer in time
  Disconnected,   // a device went away
  Interlock,      // the booth's door interlock or emergency stop opened
  Aborted,        // the caller asked to stop
  Device,         // a device reported a fault of its own
};

std::string_view toString(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::InvalidInput;
  std::string message;

  // Prefixes the message with the context the caller has ("recording /x/manifest.json: ...").
  [[nodiscard]] Error context(std::string_view where) const;
};

template <typename T>
using Result = std::expected<T, Error>;
using Status = std::expected<void, Error>;

inline std::unexpected<Error> fail(ErrorCode code, std::string message) {
  return std::unexpected(Error{code, std::move(message)});
}

inline std::unexpected<Error> fail(Error error) { return std::unexpected(std::move(error)); }

}  // namespace scanstation
