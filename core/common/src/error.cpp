#include "scanstation/common/error.hpp"

namespace scanstation {

std::string_view toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidInput: return "invalid input";
    case ErrorCode::NotFound: return "not found";
    case ErrorCode::Io: return "i/o error";
    case ErrorCode::Corrupt: return "corrupt data";
    case ErrorCode::Unsupported: return "unsupported";
    case ErrorCode::InvalidState: return "invalid state";
    case ErrorCode::Timeout: return "timeout";
    case ErrorCode::Disconnected: return "disconnected";
    case ErrorCode::Interlock: return "interlock";
    case ErrorCode::Aborted: return "aborted";
    case ErrorCode::Device: return "device fault";
  }
  return "unknown error";
}

Error Error::context(std::string_view where) const {
  std::string prefixed;
  prefixed.reserve(where.size() + 2 + message.size());
  prefixed.append(where).append(": ").append(message);
  return Error{code, std::move(prefixed)};
}

}  // namespace scanstation
