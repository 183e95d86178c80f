#include <cstdio>

#include "commands.hpp"

namespace scanstation::cli {

int reportError(std::string_view command, std::string_view message) {
  std::fprintf(stderr, "scanstation %.*s: %.*s\n", int(command.size()), command.data(), int(message.size()), message.data());
  return 1;
}

}  // namespace scanstation::cli
