#pragma once
// Encryption at rest of a scan's files (docs/encryption-at-rest.md): every scan has a key of its
// own, kept only wrapped by the station key (the daemon's systemd credential), and every file of
// the scan is sealed with the scan key and bound to its scan and name. Deleting the wrapped key
// makes the scan's files unreadable even to someone who has the station key (crypto-shredding).
//
// The formats (each with its version, each read back here and refused with a message that says
// which file or scan and what is wrong):
//   wrapped scan key: version 0x01 | 24-byte nonce | XChaCha20-Poly1305 of the 32-byte key + tag
//                     (73 bytes), under a subkey of the station key (crypto_kdf), the version and
//                     the scan id as associated data;
//   sealed file:      "SSENC1" | secretstream header | chunks, each a 4-byte little-endian length
//                     and a secretstream message of at most 64 KiB of plain bytes, the last one
//                     tagged FINAL and nothing after it; "SSENC1" + the file's context (its scan
//                     and name, fileContext()) as associated data of every chunk.
//
// libsodium stays inside scan_vault.cpp.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "scanstation/common/error.hpp"

namespace scanstation::server {

// 32 secret bytes in memory of their own (libsodium's sodium_malloc): a guard page on each side (an
// overrun faults), locked against swapping where RLIMIT_MEMLOCK allows, left out of core dumps,
// wiped and unmapped on destruction. Move-only, and nothing prints it. A moved-from key may only
// be destroyed or assigned to.
class SecretKey {
 public:
  static constexpr std::size_t kSize = 32;
  using Fill = std::function<Status(std::span<std::byte, kSize>)>;

  // A new key from the system's random source.
  static Result<SecretKey> random();
  // A key whose bytes `fill` writes straight into the locked memory (unwrapping, derivation,
  // decoding the station key's credential), so that they never pass through ordinary memory.
  static Result<SecretKey> filledBy(const Fill& fill);

  SecretKey(SecretKey&& other) noexcept;
  SecretKey& operator=(SecretKey&& other) noexcept;
  SecretKey(const SecretKey&) = delete;
  SecretKey& operator=(const SecretKey&) = delete;
  ~SecretKey();

  // The key's bytes, for libsodium's calls: never to be logged, printed or copied elsewhere.
  std::span<const std::byte, kSize> bytes() const { return std::span<const std::byte, kSize>(bytes_, kSize); }
  // In constant time.
  bool operator==(const SecretKey& other) const;

 private:
  explicit SecretKey(std::byte* bytes) : bytes_(bytes) {}
  std::byte* bytes_;  // sodium_malloc'd; null once moved from
};

// The scan key sealed for the scans table's row of `scanId`; it opens only with the same
// station key and the same scan id.
Result<std::vector<std::byte>> wrapScanKey(const SecretKey& station, const SecretKey& scan, std::string_view scanId);
// Corrupt when the blob is cut short, altered, of another scan, or sealed by another station key;
// Unsupported when it is of a later version.
Result<SecretKey> unwrapScanKey(const SecretKey& station, std::span<const std::byte> wrapped, std::string_view scanId);

// What a sealed file is bound to: its scan and its path relative to the scan's folder
// ("<scanId>/<relative path>", as error messages show it). InvalidInput for an empty scan id or
// one with '/', or a path that is absolute, empty or climbs out of the folder.
Result<std::string> fileContext(std::string_view scanId, const std::filesystem::path& relative);

// The plain bytes of one chunk of a sealed file, at most.
inline constexpr std::size_t kSealedChunkBytes = 64 * 1024;
// The size of the sealed file of `plainSize` plain bytes.
std::size_t sealedSize(std::size_t plainSize);

// Seals a file piece by piece, so that a large file's plain bytes are never held whole: append
// them in pieces of any size, then finish() for the sealed file. Holds the sealed bytes so far
// and at most one chunk of plain bytes (wiped when it is done).
class SealWriter {
 public:
  // `expectedPlainSize`, if known, lets the writer reserve the sealed file's size at once.
  static Result<SealWriter> start(const SecretKey& key, std::string_view context, std::size_t expectedPlainSize = 0);

  SealWriter(SealWriter&&) noexcept;
  SealWriter& operator=(SealWriter&&) noexcept;
  ~SealWriter();

  Status append(std::span<const std::byte> plain);
  // The sealed file; InvalidState once finished (or after a failed append).
  Result<std::vector<std::byte>> finish();

 private:
  struct Stream;
  explicit SealWriter(std::unique_ptr<Stream> stream);
  std::unique_ptr<Stream> stream_;
};

Result<std::vector<std::byte>> seal(const SecretKey& key, std::string_view context, std::span<const std::byte> plain);

// Takes each chunk's plain bytes once that chunk is authenticated, in order.
using PlainConsumer = std::function<Status(std::span<const std::byte>)>;
// Opens a sealed file chunk by chunk, handing each to `consume` (its bytes are wiped after), so
// that the plain file is never held whole. Each chunk is authentic, but the file is whole and
// in order only once openStream succeeds: a file cut short fails only at its end, so the
// consumer must not act on what it was given (serve it, keep it) before then. Corrupt, naming
// the context and the chunk, for a wrong key or context, an altered, reordered, missing or
// extra chunk, and bytes after the final one; Unsupported for a later format version; a
// consumer's error is passed on.
Status openStream(const SecretKey& key, std::string_view context, std::span<const std::byte> sealed,
                  const PlainConsumer& consume);
Result<std::vector<std::byte>> open(const SecretKey& key, std::string_view context, std::span<const std::byte> sealed);

// Seals `plain` into `path` with writeFileAtomically (files.hpp): a reader sees the old file or
// the whole new one. The second form finishes `writer` into `path`.
Status sealFileAtomically(const std::filesystem::path& path, const SecretKey& key, std::string_view context,
                          std::span<const std::byte> plain);
Status sealFileAtomically(const std::filesystem::path& path, SealWriter&& writer);
// Reads a sealed file (its sealed bytes once) and opens it whole, or chunk by chunk into `consume`;
// errors are prefixed with the file's path.
Result<std::vector<std::byte>> openFile(const std::filesystem::path& path, const SecretKey& key,
                                        std::string_view context);
Status openFileStream(const std::filesystem::path& path, const SecretKey& key, std::string_view context,
                      const PlainConsumer& consume);

}  // namespace scanstation::server
