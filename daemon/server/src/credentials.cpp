#include "scanstation/server/credentials.hpp"

#include <fcntl.h>
#include <pwd.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bitset>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <system_error>
#include <vector>

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMinOperatorTokenLength = 32;
constexpr std::size_t kMinDistinctTokenCharacters = 10;
// 32 random bytes hold about 30 different values; fewer than 16 is a pattern typed by a person.
constexpr std::size_t kMinDistinctKeyBytes = 16;
// Words of the example tokens that the docs and the default config ship, which anyone can read.
constexpr std::string_view kExampleTokenWords[] = {"operator-token", "replace-me", "change-me"};

constexpr std::string_view kTokenHowTo =
    "; make one with `head -c 32 /dev/urandom | base64` and store it with `systemd-creds encrypt "
    "--name=operator-token - /etc/credstore.encrypted/operator-token` (docs/security.md)";
constexpr std::string_view kKeyHowTo =
    "; make one with `head -c 32 /dev/urandom | base64` and store it with `systemd-creds encrypt "
    "--name=station-key - /etc/credstore.encrypted/station-key` (docs/security.md)";

// Where a credential came from decides which checks its file gets.
enum class Source { Systemd, File };

// Closes the descriptor on every way out.
class OpenFile {
 public:
  explicit OpenFile(int fd) : fd_(fd) {}
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  ~OpenFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  int fd() const { return fd_; }

 private:
  int fd_;
};

// Holds a secret's bytes while it is read, and wipes them however the read ends.
class WipedBuffer {
 public:
  explicit WipedBuffer(std::size_t size) : bytes_(size) {}
  WipedBuffer(const WipedBuffer&) = delete;
  WipedBuffer& operator=(const WipedBuffer&) = delete;
  ~WipedBuffer() { sodium_memzero(bytes_.data(), bytes_.size()); }
  char* data() { return bytes_.data(); }
  std::size_t size() const { return bytes_.size(); }

 private:
  std::vector<char> bytes_;
};

std::string errorText(int error) { return std::generic_category().message(error); }

// The account's name, where the user database knows it.
std::optional<std::string> accountName(uid_t uid) {
  passwd entry{};
  passwd* found = nullptr;
  std::array<char, 1024> text{};
  if (::getpwuid_r(uid, &entry, text.data(), text.size(), &found) != 0 || found == nullptr) return std::nullopt;
  return std::string(found->pw_name);
}

// For a person: "scanstation (uid 998)".
std::string userName(uid_t uid) {
  const auto name = accountName(uid);
  return name ? *name + " (uid " + std::to_string(uid) + ")" : "uid " + std::to_string(uid);
}

// For a command the person types: "scanstation", or the number where there is no name.
std::string userNameForCommands(uid_t uid) { return accountName(uid).value_or(std::to_string(uid)); }

Error refused(ErrorCode code, const fs::path& file, const std::string& why) {
  return Error{code, file.string() + ": " + why};
}

Result<int> openSecretFile(const fs::path& file) {
  // O_NOFOLLOW: a link could be re-pointed by whoever owns it. O_NONBLOCK: a FIFO put in the
  // file's place must not hang the start (fstat refuses it next).
  const int fd = ::open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd >= 0) return fd;
  const int error = errno;
  const std::string user = userNameForCommands(::geteuid());
  switch (error) {
    case ELOOP:
      return fail(
          refused(ErrorCode::InvalidInput, file,
                  "is a symbolic link, which is not followed for a secret; name the file itself, or replace the "
                  "link by the file (install -m 600 -o " +
                      user + " TARGET " + file.string() + ")"));
    case ENOENT:
      return fail(refused(ErrorCode::NotFound, file, "does not exist"));
    case EACCES:
      return fail(refused(ErrorCode::Io, file,
                          "this daemon's user, " + userName(::geteuid()) + ", may not read it: chown " + user + " " +
                              file.string() + " && chmod 600 " + file.string()));
    default:
      return fail(refused(ErrorCode::Io, file, "cannot be opened: " + errorText(error)));
  }
}

// A file of our own must be kept from every other user. systemd's credentials are not held to
// this: systemd writes them 0400, owned by root, with an ACL entry for the service's user, whose
// mask stat reports as a group bit (0440), in a read-only folder only that user may enter.
Status checkPrivate(const struct stat& info, const fs::path& file) {
  const uid_t self = ::geteuid();
  if (info.st_uid != self && info.st_uid != 0)
    return fail(refused(ErrorCode::InvalidInput, file,
                        "is owned by " + userName(info.st_uid) + ", not by this daemon's user, " + userName(self) +
                            ", or root; whoever owns it may change it: chown " + userNameForCommands(self) + " " +
                            file.string()));
  if ((info.st_mode & 077) != 0) {
    std::array<char, 8> mode{};
    std::snprintf(mode.data(), mode.size(), "%04o", static_cast<unsigned>(info.st_mode & 07777));
    return fail(refused(
        ErrorCode::InvalidInput, file,
        std::string("may be read or changed by other users (mode ") + mode.data() + "): chmod 600 " + file.string()));
  }
  return {};
}

// The checks are made on the open descriptor, so the file checked is the file read.
Status checkSecretFile(int fd, const fs::path& file, Source source) {
  struct stat info {};
  if (::fstat(fd, &info) != 0) return fail(refused(ErrorCode::Io, file, "cannot be examined: " + errorText(errno)));
  if (S_ISDIR(info.st_mode))
    return fail(refused(ErrorCode::InvalidInput, file, "is a folder; name the file that holds the secret"));
  if (!S_ISREG(info.st_mode))
    return fail(refused(ErrorCode::InvalidInput, file,
                        "is not a regular file (a device, FIFO or socket); name the file that holds the secret"));
  if (source == Source::File) {
    if (auto ok = checkPrivate(info, file); !ok) return ok;
  }
  if (static_cast<std::uintmax_t>(info.st_size) > kMaxCredentialBytes)
    return fail(refused(ErrorCode::InvalidInput, file,
                        std::to_string(info.st_size) + " bytes; a secret is at most " +
                            std::to_string(kMaxCredentialBytes) + " bytes, so this is not the right file"));
  return {};
}

// Reads at most one byte more than allowed, so a file that grew after fstat is still refused.
Result<std::string> readSecret(int fd, const fs::path& file) {
  WipedBuffer buffer(kMaxCredentialBytes + 1);
  std::size_t length = 0;
  while (length < buffer.size()) {
    const ssize_t got = ::read(fd, buffer.data() + length, buffer.size() - length);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return fail(refused(ErrorCode::Io, file, "cannot be read: " + errorText(errno)));
    if (got == 0) break;
    length += static_cast<std::size_t>(got);
  }
  if (length > kMaxCredentialBytes)
    return fail(
        refused(ErrorCode::InvalidInput, file,
                "holds more than " + std::to_string(kMaxCredentialBytes) + " bytes, so it is not the right file"));
  // echo, base64 and editors end the line; systemd-creds keeps whatever it was given.
  if (length > 0 && buffer.data()[length - 1] == '\n') --length;
  if (length > 0 && buffer.data()[length - 1] == '\r') --length;
  if (length == 0) return fail(refused(ErrorCode::InvalidInput, file, "is empty; write the secret into it"));
  return std::string(buffer.data(), length);
}

Result<std::string> readSecretFile(const fs::path& file, Source source) {
  auto fd = openSecretFile(file);
  if (!fd) return fail(fd.error());
  const OpenFile open(*fd);
  if (auto ok = checkSecretFile(open.fd(), file, source); !ok) return fail(ok.error());
  return readSecret(open.fd(), file);
}

// A credential's name becomes a file name inside $CREDENTIALS_DIRECTORY: nothing that leaves it.
Status checkCredentialName(std::string_view name) {
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string_view::npos)
    return fail(ErrorCode::InvalidInput,
                "credential '" + std::string(name) + "': not a credential name (a file name, without '/')");
  return {};
}

char lowerAscii(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

}  // namespace

Result<std::string> loadCredential(std::string_view name, const std::optional<fs::path>& fallback) {
  if (auto ok = checkCredentialName(name); !ok) return fail(ok.error());
  const std::string where = "credential '" + std::string(name) + "'";
  const char* directory = std::getenv("CREDENTIALS_DIRECTORY");
  const bool underSystemd = directory != nullptr && *directory != '\0';
  if (underSystemd) {
    auto secret = readSecretFile(fs::path(directory) / name, Source::Systemd);
    if (secret) return secret;
    // systemd passes over a credential missing from its credstore: a file of our own may stand in.
    if (secret.error().code != ErrorCode::NotFound) return fail(secret.error().context(where));
  }
  if (!fallback)
    return fail(
        ErrorCode::NotFound,
        where + ": " + (underSystemd ? "systemd passed none" : "not running under systemd") +
            ", and no file outside systemd is configured for it; create it with `systemd-creds encrypt --name=" +
            std::string(name) + " - /etc/credstore.encrypted/" + std::string(name) +
            "` (the unit's LoadCredentialEncrypted=" + std::string(name) + ", docs/security.md)");
  auto secret = readSecretFile(*fallback, Source::File);
  if (!secret) return fail(secret.error().context(where));
  return secret;
}

Status checkOperatorToken(std::string_view token) {
  auto refuse = [](const std::string& why) {
    return fail(ErrorCode::InvalidInput, "the operator token " + why + std::string(kTokenHowTo));
  };
  if (token.size() < kMinOperatorTokenLength)
    return refuse("is " + std::to_string(token.size()) + " characters long; it needs at least " +
                  std::to_string(kMinOperatorTokenLength));
  // The message names the position only: the token itself stays out of logs.
  for (std::size_t i = 0; i < token.size(); ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c < 0x21 || c > 0x7e)
      return refuse("has a space, a control character or a non-ASCII byte at character " + std::to_string(i + 1) +
                    "; it may hold printable ASCII only");
  }
  for (const std::string_view words : kExampleTokenWords) {
    if (!std::ranges::search(token, words, {}, lowerAscii).empty())
      return refuse("contains '" + std::string(words) +
                    "', words of the example shipped in the docs, which anyone can read");
  }
  std::bitset<128> seen;
  for (const char c : token) seen.set(static_cast<unsigned char>(c));
  if (seen.count() < kMinDistinctTokenCharacters)
    return refuse("uses only " + std::to_string(seen.count()) +
                  " different characters, too easy to guess; it needs at least " +
                  std::to_string(kMinDistinctTokenCharacters));
  return {};
}

Result<StationKey> parseStationKey(std::string_view text) {
  StationKey key{};
  auto refuse = [&key](const std::string& why) {
    sodium_memzero(key.data(), key.size());
    return fail(ErrorCode::InvalidInput, "the station key " + why + std::string(kKeyHowTo));
  };
  std::size_t length = 0;
  const char* end = nullptr;
  const char* textEnd = text.data() + text.size();
  if (text.size() == 2 * key.size()) {
    if (sodium_hex2bin(key.data(), key.size(), text.data(), text.size(), nullptr, &length, &end) != 0 ||
        end != textEnd || length != key.size())
      return refuse("is 64 characters long but not 64 hex digits");
  } else if (text.size() == sodium_base64_ENCODED_LEN(key.size(), sodium_base64_VARIANT_ORIGINAL) - 1) {
    if (sodium_base642bin(key.data(), key.size(), text.data(), text.size(), nullptr, &length, &end,
                          sodium_base64_VARIANT_ORIGINAL) != 0 ||
        end != textEnd || length != key.size())
      return refuse("is 44 characters long but not the base64 of 32 bytes");
  } else {
    return refuse("is " + std::to_string(text.size()) +
                  " characters long; it must be 32 bytes written as 64 hex digits or as 44 characters of base64");
  }
  std::bitset<256> seen;
  for (const unsigned char byte : key) seen.set(byte);
  if (seen.count() < kMinDistinctKeyBytes)
    return refuse("has only " + std::to_string(seen.count()) + " different bytes of 32, so it was not drawn at random");
  return key;
}

Result<std::string> loadOperatorToken(const std::optional<fs::path>& fallback) {
  auto token = loadCredential(kOperatorTokenCredential, fallback);
  if (!token) return token;
  if (auto ok = checkOperatorToken(*token); !ok) {
    sodium_memzero(token->data(), token->size());
    return fail(ok.error().context("credential '" + std::string(kOperatorTokenCredential) + "'"));
  }
  return token;
}

Result<StationKey> loadStationKey(const std::optional<fs::path>& fallback) {
  auto text = loadCredential(kStationKeyCredential, fallback);
  if (!text) return fail(text.error());
  auto key = parseStationKey(*text);
  sodium_memzero(text->data(), text->size());
  if (!key) return fail(key.error().context("credential '" + std::string(kStationKeyCredential) + "'"));
  return key;
}

}  // namespace scanstation::server
