#include "scanstation/server/scan_vault.hpp"

#include <sodium.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "scanstation/common/files.hpp"

namespace scanstation::server {
namespace fs = std::filesystem;

namespace {

// The wrapped scan key: version | nonce | ciphertext of the key | tag.
constexpr std::byte kWrapVersion{1};
constexpr std::size_t kWrapNonceBytes = crypto_aead_xchacha20poly1305_ietf_NPUBBYTES;
constexpr std::size_t kWrappedBytes =
    1 + kWrapNonceBytes + SecretKey::kSize + crypto_aead_xchacha20poly1305_ietf_ABYTES;
// Scan keys are wrapped by a subkey of the station key, not the station key itself, so that the
// same credential can key other things later without one key serving two constructions.
constexpr char kKdfContext[crypto_kdf_CONTEXTBYTES] = {'s', 'c', 'a', 'n', 'k', 'e', 'y', 's'};
constexpr std::uint64_t kWrappingSubkeyId = 1;

// The sealed file: magic and version | secretstream header | (length | message)...
constexpr std::string_view kMagic = "SSENC1";
constexpr std::size_t kStreamHeaderBytes = crypto_secretstream_xchacha20poly1305_HEADERBYTES;
constexpr std::size_t kFileHeaderBytes = kMagic.size() + kStreamHeaderBytes;
constexpr std::size_t kLengthBytes = 4;
constexpr std::size_t kChunkOverhead = crypto_secretstream_xchacha20poly1305_ABYTES;
constexpr std::size_t kMaxMessageBytes = kSealedChunkBytes + kChunkOverhead;
constexpr unsigned char kTagMessage = crypto_secretstream_xchacha20poly1305_TAG_MESSAGE;
constexpr unsigned char kTagFinal = crypto_secretstream_xchacha20poly1305_TAG_FINAL;

static_assert(SecretKey::kSize == crypto_aead_xchacha20poly1305_ietf_KEYBYTES);
static_assert(SecretKey::kSize == crypto_secretstream_xchacha20poly1305_KEYBYTES);
static_assert(SecretKey::kSize == crypto_kdf_KEYBYTES);

unsigned char* uc(std::byte* p) { return reinterpret_cast<unsigned char*>(p); }
const unsigned char* uc(const std::byte* p) { return reinterpret_cast<const unsigned char*>(p); }
const unsigned char* uc(const char* p) { return reinterpret_cast<const unsigned char*>(p); }

Status sodiumReady() {
  static const int rc = sodium_init();  // thread-safe once; later calls see the first result
  if (rc < 0) return fail(ErrorCode::Unsupported, "libsodium could not start (sodium_init failed: no random source?)");
  return {};
}

// Memory from sodium_malloc (guarded, locked, wiped by sodium_free) for libsodium's stream states,
// which hold a key of their own.
struct SodiumFree {
  void operator()(void* p) const { sodium_free(p); }
};
using StreamState = std::unique_ptr<crypto_secretstream_xchacha20poly1305_state, SodiumFree>;

Result<StreamState> lockedStreamState() {
  if (auto ready = sodiumReady(); !ready) return fail(ready.error());
  auto* state = static_cast<crypto_secretstream_xchacha20poly1305_state*>(
      sodium_malloc(sizeof(crypto_secretstream_xchacha20poly1305_state)));
  if (state == nullptr) return fail(ErrorCode::Io, "cannot allocate locked memory for a stream's key (sodium_malloc)");
  return StreamState(state);
}

// Plain bytes of one chunk in ordinary memory, wiped when done with.
struct ChunkBuffer {
  std::vector<std::byte> bytes = std::vector<std::byte>(kSealedChunkBytes);
  ~ChunkBuffer() { sodium_memzero(bytes.data(), bytes.size()); }
};

void storeLength(std::byte* at, std::size_t value) {
  for (std::size_t i = 0; i < kLengthBytes; ++i) at[i] = std::byte((value >> (8 * i)) & 0xff);
}

std::size_t loadLength(const std::byte* at) {
  std::size_t value = 0;
  for (std::size_t i = 0; i < kLengthBytes; ++i) value |= std::size_t(at[i]) << (8 * i);
  return value;
}

std::string wrappedLabel(std::string_view scanId) { return "wrapped key of scan " + std::string(scanId); }

Status checkScanId(std::string_view scanId, std::string_view what) {
  if (scanId.empty()) return fail(ErrorCode::InvalidInput, std::string(what) + ": the scan id is empty");
  return {};
}

Result<SecretKey> wrappingKey(const SecretKey& station) {
  return SecretKey::filledBy([&](std::span<std::byte, SecretKey::kSize> out) -> Status {
    if (crypto_kdf_derive_from_key(uc(out.data()), out.size(), kWrappingSubkeyId, kKdfContext,
                                   uc(station.bytes().data())) != 0)
      return fail(ErrorCode::InvalidState, "cannot derive the wrapping key from the station key (crypto_kdf)");
    return {};
  });
}

// The associated data of a wrapped key: its version and the scan's id.
std::string wrapAssociatedData(std::string_view scanId) {
  std::string ad(1, char(kWrapVersion));
  ad += scanId;
  return ad;
}

// The associated data of every chunk of a sealed file: the format and what the file is.
std::string fileAssociatedData(std::string_view context) {
  std::string ad(kMagic);
  ad += context;
  return ad;
}

std::string chunkLabel(std::size_t index, std::size_t offset) {
  return "chunk " + std::to_string(index) + " (at byte " + std::to_string(offset) + ")";
}

// Which of the causes an authentication failure can have are left, by where it happened.
std::string chunkRefusal(std::size_t index, const std::string& chunk) {
  if (index == 0)
    return chunk + " does not authenticate: a wrong key, a file of another scan or name, or altered bytes";
  return chunk + " does not authenticate: altered, reordered or replaced (the chunks before it opened)";
}

}  // namespace

// ---- SecretKey ----

Result<SecretKey> SecretKey::random() {
  return filledBy([](std::span<std::byte, kSize> out) -> Status {
    randombytes_buf(out.data(), out.size());
    return {};
  });
}

Result<SecretKey> SecretKey::filledBy(const Fill& fill) {
  if (auto ready = sodiumReady(); !ready) return fail(ready.error());
  auto* bytes = static_cast<std::byte*>(sodium_malloc(kSize));
  if (bytes == nullptr) return fail(ErrorCode::Io, "cannot allocate locked memory for a key (sodium_malloc)");
  SecretKey key(bytes);  // freed, and so wiped, on a failed fill
  if (auto filled = fill(std::span<std::byte, kSize>(bytes, kSize)); !filled) return fail(filled.error());
  return key;
}

SecretKey::SecretKey(SecretKey&& other) noexcept : bytes_(std::exchange(other.bytes_, nullptr)) {}

SecretKey& SecretKey::operator=(SecretKey&& other) noexcept {
  if (this != &other) {
    sodium_free(bytes_);
    bytes_ = std::exchange(other.bytes_, nullptr);
  }
  return *this;
}

SecretKey::~SecretKey() { sodium_free(bytes_); }  // wipes, then unmaps; null is a no-op

bool SecretKey::operator==(const SecretKey& other) const { return sodium_memcmp(bytes_, other.bytes_, kSize) == 0; }

// ---- wrapped scan keys ----

Result<std::vector<std::byte>> wrapScanKey(const SecretKey& station, const SecretKey& scan, std::string_view scanId) {
  if (auto ok = checkScanId(scanId, "wrapping a scan key"); !ok) return fail(ok.error());
  auto wrapping = wrappingKey(station);
  if (!wrapping) return fail(wrapping.error().context("wrapping the key of scan " + std::string(scanId)));
  std::vector<std::byte> wrapped(kWrappedBytes);
  wrapped[0] = kWrapVersion;
  std::byte* nonce = wrapped.data() + 1;
  randombytes_buf(nonce, kWrapNonceBytes);  // 24 random bytes: no nonce is ever used twice in practice
  const std::string ad = wrapAssociatedData(scanId);
  unsigned long long written = 0;
  crypto_aead_xchacha20poly1305_ietf_encrypt(uc(nonce + kWrapNonceBytes), &written, uc(scan.bytes().data()),
                                             scan.bytes().size(), uc(ad.data()), ad.size(), nullptr, uc(nonce),
                                             uc(wrapping->bytes().data()));
  return wrapped;
}

Result<SecretKey> unwrapScanKey(const SecretKey& station, std::span<const std::byte> wrapped, std::string_view scanId) {
  if (auto ok = checkScanId(scanId, "unwrapping a scan key"); !ok) return fail(ok.error());
  const std::string label = wrappedLabel(scanId);
  if (wrapped.empty()) return fail(ErrorCode::Corrupt, label + ": it is empty");
  if (wrapped[0] != kWrapVersion)
    return fail(ErrorCode::Unsupported, label + ": version " + std::to_string(int(wrapped[0])) +
                                            "; this build reads version " + std::to_string(int(kWrapVersion)));
  if (wrapped.size() != kWrappedBytes)
    return fail(ErrorCode::Corrupt, label + ": " + std::to_string(wrapped.size()) +
                                        " bytes; a version 1 wrapped key is " + std::to_string(kWrappedBytes));
  auto wrapping = wrappingKey(station);
  if (!wrapping) return fail(wrapping.error().context(label));
  const std::byte* nonce = wrapped.data() + 1;
  const std::byte* sealed = nonce + kWrapNonceBytes;
  const std::size_t sealedBytes = wrapped.size() - 1 - kWrapNonceBytes;
  const std::string ad = wrapAssociatedData(scanId);
  return SecretKey::filledBy([&](std::span<std::byte, SecretKey::kSize> out) -> Status {
    unsigned long long opened = 0;
    if (crypto_aead_xchacha20poly1305_ietf_decrypt(uc(out.data()), &opened, nullptr, uc(sealed), sealedBytes,
                                                   uc(ad.data()), ad.size(), uc(nonce),
                                                   uc(wrapping->bytes().data())) != 0)
      return fail(ErrorCode::Corrupt, label +
                                          ": does not open: sealed by another station key, moved from another scan's "
                                          "row, or altered");
    return {};
  });
}

// ---- sealed files ----

Result<std::string> fileContext(std::string_view scanId, const fs::path& relative) {
  const auto refuse = [&](std::string_view why) {
    return fail(ErrorCode::InvalidInput, "cannot name the sealed file '" + relative.string() + "' of scan '" +
                                             std::string(scanId) + "': " + std::string(why));
  };
  if (scanId.empty()) return refuse("the scan id is empty");
  if (scanId.find_first_of(std::string_view("/\0", 2)) != std::string_view::npos)
    return refuse("a scan id has no '/' or NUL (it would make two files' names alike)");
  const fs::path normal = relative.lexically_normal();
  if (relative.empty() || normal == ".") return refuse("the path is empty");
  if (normal.filename().empty()) return refuse("the path names a folder, not a file");
  if (relative.is_absolute()) return refuse("the path must be relative to the scan's folder");
  if (*normal.begin() == "..") return refuse("the path leaves the scan's folder");
  return std::string(scanId) + "/" + normal.generic_string();
}

std::size_t sealedSize(std::size_t plainSize) {
  const std::size_t chunks = std::max<std::size_t>(1, (plainSize + kSealedChunkBytes - 1) / kSealedChunkBytes);
  return kFileHeaderBytes + chunks * (kLengthBytes + kChunkOverhead) + plainSize;
}

struct SealWriter::Stream {
  StreamState state;
  std::string context;
  std::string ad;
  ChunkBuffer pending;  // plain bytes not sealed yet: the last chunk may be the final one
  std::size_t pendingSize = 0;
  std::vector<std::byte> sealed;
  bool done = false;

  Status push(std::span<const std::byte> plain, unsigned char tag) {
    const std::size_t at = sealed.size();
    sealed.resize(at + kLengthBytes + plain.size() + kChunkOverhead);
    storeLength(sealed.data() + at, plain.size() + kChunkOverhead);
    unsigned long long written = 0;
    if (crypto_secretstream_xchacha20poly1305_push(state.get(), uc(sealed.data() + at + kLengthBytes), &written,
                                                   uc(plain.data()), plain.size(), uc(ad.data()), ad.size(),
                                                   tag) != 0) {
      done = true;
      return fail(ErrorCode::InvalidState, "sealing " + context + ": libsodium refused a chunk");
    }
    return {};
  }
};

SealWriter::SealWriter(std::unique_ptr<Stream> stream) : stream_(std::move(stream)) {}
SealWriter::SealWriter(SealWriter&&) noexcept = default;
SealWriter& SealWriter::operator=(SealWriter&&) noexcept = default;
SealWriter::~SealWriter() = default;

Result<SealWriter> SealWriter::start(const SecretKey& key, std::string_view context, std::size_t expectedPlainSize) {
  auto state = lockedStreamState();
  if (!state) return fail(state.error().context("sealing " + std::string(context)));
  auto stream = std::make_unique<Stream>();
  stream->state = std::move(*state);
  stream->context = context;
  stream->ad = fileAssociatedData(context);
  stream->sealed.reserve(sealedSize(expectedPlainSize));
  stream->sealed.resize(kFileHeaderBytes);
  std::memcpy(stream->sealed.data(), kMagic.data(), kMagic.size());
  crypto_secretstream_xchacha20poly1305_init_push(stream->state.get(), uc(stream->sealed.data() + kMagic.size()),
                                                  uc(key.bytes().data()));
  return SealWriter(std::move(stream));
}

Status SealWriter::append(std::span<const std::byte> plain) {
  if (!stream_ || stream_->done)
    return fail(ErrorCode::InvalidState, "sealing " + (stream_ ? stream_->context : std::string("a file")) +
                                             ": bytes appended after the file was finished");
  Stream& s = *stream_;
  while (!plain.empty()) {
    if (s.pendingSize == kSealedChunkBytes) {
      if (auto ok = s.push(s.pending.bytes, kTagMessage); !ok) return ok;
      s.pendingSize = 0;
    }
    // Whole chunks straight from the caller's bytes; the last piece waits, it may be the final chunk.
    if (s.pendingSize == 0 && plain.size() > kSealedChunkBytes) {
      if (auto ok = s.push(plain.first(kSealedChunkBytes), kTagMessage); !ok) return ok;
      plain = plain.subspan(kSealedChunkBytes);
      continue;
    }
    const std::size_t take = std::min(kSealedChunkBytes - s.pendingSize, plain.size());
    std::memcpy(s.pending.bytes.data() + s.pendingSize, plain.data(), take);
    s.pendingSize += take;
    plain = plain.subspan(take);
  }
  return {};
}

Result<std::vector<std::byte>> SealWriter::finish() {
  if (!stream_ || stream_->done)
    return fail(ErrorCode::InvalidState,
                "sealing " + (stream_ ? stream_->context : std::string("a file")) + ": finished twice");
  Stream& s = *stream_;
  if (auto ok = s.push(std::span(s.pending.bytes).first(s.pendingSize), kTagFinal); !ok) return fail(ok.error());
  s.done = true;
  return std::move(s.sealed);
}

Result<std::vector<std::byte>> seal(const SecretKey& key, std::string_view context, std::span<const std::byte> plain) {
  auto writer = SealWriter::start(key, context, plain.size());
  if (!writer) return fail(writer.error());
  if (auto ok = writer->append(plain); !ok) return fail(ok.error());
  return writer->finish();
}

Status openStream(const SecretKey& key, std::string_view context, std::span<const std::byte> sealed,
                  const PlainConsumer& consume) {
  const std::string where = "sealed file " + std::string(context);
  const auto corrupt = [&](const std::string& what) { return fail(ErrorCode::Corrupt, where + ": " + what); };
  const std::string_view begins(reinterpret_cast<const char*>(sealed.data()), std::min(sealed.size(), kMagic.size()));
  if (begins.size() < kMagic.size() || !kMagic.starts_with(begins.substr(0, kMagic.size() - 1)))
    return corrupt("not a sealed file (it does not begin with " + std::string(kMagic) + ")");
  if (begins != kMagic)
    return fail(ErrorCode::Unsupported, where + ": format version byte " +
                                            std::to_string(int(sealed[kMagic.size() - 1])) + "; this build reads " +
                                            std::string(kMagic));
  if (sealed.size() < kFileHeaderBytes)
    return corrupt("cut short inside its header (" + std::to_string(sealed.size()) + " of " +
                   std::to_string(kFileHeaderBytes) + " bytes)");
  auto state = lockedStreamState();
  if (!state) return fail(state.error().context(where));
  if (crypto_secretstream_xchacha20poly1305_init_pull(state->get(), uc(sealed.data() + kMagic.size()),
                                                      uc(key.bytes().data())) != 0)
    return corrupt("its stream header is invalid");

  const std::string ad = fileAssociatedData(context);
  ChunkBuffer plain;
  std::size_t offset = kFileHeaderBytes;
  for (std::size_t index = 0;; ++index) {
    const std::string chunk = chunkLabel(index, offset);
    const std::size_t left = sealed.size() - offset;
    if (left == 0)
      return corrupt(index == 0
                         ? std::string("cut short: no chunk after its header")
                         : "cut short: it ends after chunk " + std::to_string(index - 1) + ", without the final chunk");
    if (left < kLengthBytes) return corrupt("cut short inside the length of " + chunk);
    const std::size_t length = loadLength(sealed.data() + offset);
    if (length < kChunkOverhead || length > kMaxMessageBytes)
      return corrupt(chunk + " declares " + std::to_string(length) + " bytes; a chunk is " +
                     std::to_string(kChunkOverhead) + " to " + std::to_string(kMaxMessageBytes));
    if (left - kLengthBytes < length)
      return corrupt("cut short inside " + chunk + " (" + std::to_string(left - kLengthBytes) + " of its " +
                     std::to_string(length) + " bytes)");
    unsigned long long opened = 0;
    unsigned char tag = 0;
    if (crypto_secretstream_xchacha20poly1305_pull(state->get(), uc(plain.bytes.data()), &opened, &tag,
                                                   uc(sealed.data() + offset + kLengthBytes), length, uc(ad.data()),
                                                   ad.size()) != 0)
      return corrupt(chunkRefusal(index, chunk));
    if (tag != kTagMessage && tag != kTagFinal)
      return corrupt(chunk + " has tag " + std::to_string(int(tag)) +
                     "; a sealed file has only message and final chunks");
    offset += kLengthBytes + length;
    if (const std::size_t after = sealed.size() - offset; tag == kTagFinal && after != 0)
      return corrupt(chunk + " is the final chunk, but " +
                     (after == 1 ? "1 byte follows" : std::to_string(after) + " bytes follow") + " it");
    if (auto ok = consume(std::span(plain.bytes).first(std::size_t(opened))); !ok) return ok;
    if (tag == kTagFinal) return {};
  }
}

Result<std::vector<std::byte>> open(const SecretKey& key, std::string_view context, std::span<const std::byte> sealed) {
  std::vector<std::byte> plain;
  plain.reserve(sealed.size());  // more than enough: the plain bytes never move, so no copy is left behind
  const Status opened = openStream(key, context, sealed, [&](std::span<const std::byte> chunk) -> Status {
    plain.insert(plain.end(), chunk.begin(), chunk.end());
    return {};
  });
  if (!opened) {
    sodium_memzero(plain.data(), plain.size());  // an unfinished file's plain bytes go nowhere
    return fail(opened.error());
  }
  return plain;
}

Status sealFileAtomically(const fs::path& path, const SecretKey& key, std::string_view context,
                          std::span<const std::byte> plain) {
  auto writer = SealWriter::start(key, context, plain.size());
  if (!writer) return fail(writer.error().context(path.string()));
  if (auto ok = writer->append(plain); !ok) return fail(ok.error().context(path.string()));
  return sealFileAtomically(path, std::move(*writer));
}

Status sealFileAtomically(const fs::path& path, SealWriter&& writer) {
  auto sealed = writer.finish();
  if (!sealed) return fail(sealed.error().context(path.string()));
  return writeFileAtomically(path, *sealed);
}

Result<std::vector<std::byte>> openFile(const fs::path& path, const SecretKey& key, std::string_view context) {
  auto sealed = readFile(path);
  if (!sealed) return fail(sealed.error());
  auto plain = open(key, context, std::as_bytes(std::span(*sealed)));
  if (!plain) return fail(plain.error().context(path.string()));
  return plain;
}

Status openFileStream(const fs::path& path, const SecretKey& key, std::string_view context,
                      const PlainConsumer& consume) {
  auto sealed = readFile(path);
  if (!sealed) return fail(sealed.error());
  if (auto ok = openStream(key, context, std::as_bytes(std::span(*sealed)), consume); !ok)
    return fail(ok.error().context(path.string()));
  return {};
}

}  // namespace scanstation::server
