// Encryption at rest: scan keys wrapped by the station key open only with that key and for their
// own scan; sealed files round-trip at every chunk boundary, whole or piece by piece, and every
// way of tampering with one (cut short, bytes added, chunks altered, reordered, dropped or
// spliced in from another file, a wrong key or context, another version) is refused with a
// message naming the file and what is wrong. Keys live in guarded memory that is gone once the
// key is. Prints seal/open throughput on 100 MB for the notes (nothing timed is asserted).

#include <gtest/gtest.h>

#include <time.h>

#include <chrono>
#include <cstring>
#include <iostream>
#include <random>

#include "scanstation/server/scan_vault.hpp"
#include "test_recording.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
using test::failsWith;
using test::PrintTo;

constexpr std::string_view kScanA = "0123456789abcdef0123456789abcdef";
constexpr std::string_view kScanB = "fedcba9876543210fedcba9876543210";
constexpr std::string_view kContext = "0123456789abcdef0123456789abcdef/body.glb";
constexpr std::size_t kChunk = kSealedChunkBytes;
constexpr std::size_t kFileHeader = 30;        // "SSENC1" + the secretstream header
constexpr std::size_t kChunkFraming = 4 + 17;  // length + secretstream's tag and MAC

SecretKey newKey() {
  auto key = SecretKey::random();
  if (!key) throw std::runtime_error(key.error().message);
  return std::move(*key);
}

// Bytes that no chunk of another test's file shares by accident.
std::vector<std::byte> plainBytes(std::size_t size, unsigned seed = 1) {
  std::mt19937 random(seed);
  std::vector<std::byte> bytes(size);
  for (std::byte& b : bytes) b = std::byte(random() & 0xff);
  return bytes;
}

std::vector<std::byte> sealOrThrow(const SecretKey& key, std::string_view context, std::span<const std::byte> plain) {
  auto sealed = seal(key, context, plain);
  if (!sealed) throw std::runtime_error(sealed.error().message);
  return std::move(*sealed);
}

// Where chunk `index` (its length field) begins in a file of full chunks.
std::size_t chunkOffset(std::size_t index) { return kFileHeader + index * (kChunkFraming + kChunk); }

// ---- keys ----

TEST(SecretKey, RandomKeysDifferAndCompareEqualOnlyToThemselves) {
  const SecretKey a = newKey();
  const SecretKey b = newKey();
  EXPECT_TRUE(a == a);
  EXPECT_FALSE(a == b);
}

TEST(SecretKey, AMovedKeyIsTheSameKey) {
  const SecretKey station = newKey();
  SecretKey scan = newKey();
  const auto wrapped = wrapScanKey(station, scan, kScanA);
  ASSERT_TRUE(wrapped);
  SecretKey moved(std::move(scan));
  SecretKey assigned = newKey();
  assigned = std::move(moved);
  const auto unwrapped = unwrapScanKey(station, *wrapped, kScanA);
  ASSERT_TRUE(unwrapped) << unwrapped.error().message;
  EXPECT_TRUE(*unwrapped == assigned);
}

TEST(SecretKey, IsFilledInPlaceOrNotMadeAtAll) {
  const auto filled = SecretKey::filledBy([](std::span<std::byte, SecretKey::kSize> out) -> Status {
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::byte(i);
    return {};
  });
  ASSERT_TRUE(filled);
  EXPECT_EQ(filled->bytes()[31], std::byte{31});
  EXPECT_TRUE(failsWith(SecretKey::filledBy([](std::span<std::byte, SecretKey::kSize>) -> Status {
                          return fail(ErrorCode::InvalidInput, "station-key: not 64 hex digits");
                        }),
                        ErrorCode::InvalidInput, {"station-key: not 64 hex digits"}));
}

// sodium_malloc puts a key at the end of its page, before a guard page, and sodium_free wipes
// and unmaps it: the bytes cannot be read past the key, nor after it is gone (the strongest
// "wiped" a test can see without reading freed memory that might be reused).
TEST(SecretKeyDeathTest, LivesInGuardedMemoryThatIsGoneWithTheKey) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const auto readByte = [](const std::byte* p) {
    const volatile std::byte* v = p;
    return *v;
  };
  {
    const SecretKey key = newKey();
    const std::byte* p = key.bytes().data();
    EXPECT_EQ(readByte(p + SecretKey::kSize - 1), key.bytes()[SecretKey::kSize - 1]) << "readable while it lives";
    EXPECT_DEATH(readByte(p + SecretKey::kSize), "") << "a guard page right after the key";
  }
  EXPECT_DEATH(
      {
        const std::byte* p = nullptr;
        {
          const SecretKey key = newKey();
          p = key.bytes().data();
        }
        readByte(p);
      },
      "");
  EXPECT_DEATH(
      {
        SecretKey key = newKey();
        const std::byte* old = key.bytes().data();
        key = newKey();  // the old key goes when it is replaced
        readByte(old);
      },
      "");
}

// ---- wrapped scan keys ----

TEST(WrappedScanKey, OpensWithItsStationKeyForItsScan) {
  const SecretKey station = newKey();
  const SecretKey scan = newKey();
  const auto wrapped = wrapScanKey(station, scan, kScanA);
  ASSERT_TRUE(wrapped) << wrapped.error().message;
  EXPECT_EQ(wrapped->size(), 73u);
  EXPECT_EQ((*wrapped)[0], std::byte{1}) << "version first";
  const auto again = wrapScanKey(station, scan, kScanA);
  EXPECT_NE(*wrapped, *again) << "a fresh nonce every time";

  const auto unwrapped = unwrapScanKey(station, *wrapped, kScanA);
  ASSERT_TRUE(unwrapped) << unwrapped.error().message;
  EXPECT_TRUE(*unwrapped == scan);
  EXPECT_FALSE(*unwrapped == station);
}

TEST(WrappedScanKey, ARefusedKeyNamesItsScanAndWhy) {
  const SecretKey station = newKey();
  const auto wrapped = wrapScanKey(station, newKey(), kScanA);
  ASSERT_TRUE(wrapped);
  EXPECT_TRUE(failsWith(unwrapScanKey(newKey(), *wrapped, kScanA), ErrorCode::Corrupt,
                        {std::string(kScanA), "does not open", "another station key"}));
  EXPECT_TRUE(failsWith(unwrapScanKey(station, *wrapped, kScanB), ErrorCode::Corrupt,
                        {std::string(kScanB), "another scan's row"}))
      << "a wrapped key moved to another scan's row";
  EXPECT_TRUE(failsWith(unwrapScanKey(station, *wrapped, kScanA.substr(1)), ErrorCode::Corrupt, {"does not open"}));
  EXPECT_TRUE(failsWith(wrapScanKey(station, newKey(), ""), ErrorCode::InvalidInput, {"scan id is empty"}));
  EXPECT_TRUE(failsWith(unwrapScanKey(station, *wrapped, ""), ErrorCode::InvalidInput, {"scan id is empty"}));
}

TEST(WrappedScanKey, EveryChangedByteAndEveryCutIsRefused) {
  const SecretKey station = newKey();
  const auto wrapped = wrapScanKey(station, newKey(), kScanA);
  ASSERT_TRUE(wrapped);
  for (std::size_t i = 0; i < wrapped->size(); ++i) {
    auto changed = *wrapped;
    changed[i] ^= std::byte{0x01};
    EXPECT_TRUE(failsWith(unwrapScanKey(station, changed, kScanA), i == 0 ? ErrorCode::Unsupported : ErrorCode::Corrupt,
                          {std::string(kScanA)}))
        << "byte " << i;
  }
  for (std::size_t size = 0; size < wrapped->size(); ++size)
    EXPECT_TRUE(failsWith(unwrapScanKey(station, std::span(*wrapped).first(size), kScanA), ErrorCode::Corrupt,
                          {std::string(kScanA)}))
        << size << " bytes";
  auto longer = *wrapped;
  longer.push_back(std::byte{0});
  EXPECT_TRUE(failsWith(unwrapScanKey(station, longer, kScanA), ErrorCode::Corrupt, {"74 bytes", "is 73"}));
  auto later = *wrapped;
  later[0] = std::byte{2};
  EXPECT_TRUE(
      failsWith(unwrapScanKey(station, later, kScanA), ErrorCode::Unsupported, {"version 2", "reads version 1"}));
}

// ---- file contexts ----

TEST(FileContext, NamesTheScanAndTheFileInItsFolder) {
  EXPECT_EQ(fileContext(kScanA, "body.glb").value(), std::string(kScanA) + "/body.glb");
  EXPECT_EQ(fileContext("s", "garments/00000000000000aa.2/garment.glb").value(),
            "s/garments/00000000000000aa.2/garment.glb");
  EXPECT_EQ(fileContext("s", "./body//x/../measurements.json").value(), "s/body/measurements.json")
      << "one name per file";

  for (const auto& [scan, path, why] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"", "body.glb", "scan id is empty"},
           {"s/a", "b", "no '/'"},
           {std::string("s\0a", 3), "b", "NUL"},
           {"s", "", "path is empty"},
           {"s", ".", "path is empty"},
           {"s", "/etc/passwd", "relative"},
           {"s", "../other/body.glb", "leaves the scan's folder"},
           {"s", "a/../../b", "leaves the scan's folder"},
           {"s", "garments/", "names a folder"}})
    EXPECT_TRUE(failsWith(fileContext(scan, path), ErrorCode::InvalidInput, {why})) << "'" << path << "'";
}

// ---- sealed files: round trips ----

struct SizeCase {
  const char* name;
  std::size_t size;
  std::size_t chunks;
};

class SealedRoundTrip : public ::testing::TestWithParam<SizeCase> {};

TEST_P(SealedRoundTrip, OpensToThePlainBytesInChunksOfAtMost64KiB) {
  const SizeCase& c = GetParam();
  const SecretKey key = newKey();
  const auto plain = plainBytes(c.size);
  const auto sealed = seal(key, kContext, plain);
  ASSERT_TRUE(sealed) << sealed.error().message;
  EXPECT_EQ(sealed->size(), sealedSize(c.size));
  EXPECT_EQ(sealed->size(), kFileHeader + c.chunks * kChunkFraming + c.size);
  EXPECT_EQ(std::memcmp(sealed->data(), "SSENC1", 6), 0);

  const auto opened = open(key, kContext, *sealed);
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_TRUE(*opened == plain);

  std::vector<std::size_t> chunkSizes;
  ASSERT_TRUE(openStream(key, kContext, *sealed, [&](std::span<const std::byte> chunk) -> Status {
    chunkSizes.push_back(chunk.size());
    return {};
  }));
  EXPECT_EQ(chunkSizes.size(), c.chunks);
  for (std::size_t i = 0; i + 1 < chunkSizes.size(); ++i) EXPECT_EQ(chunkSizes[i], kChunk) << "chunk " << i;
}

TEST_P(SealedRoundTrip, AWriterFedInPiecesOfAnySizeSealsTheSameFile) {
  const SizeCase& c = GetParam();
  const SecretKey key = newKey();
  const auto plain = plainBytes(c.size);
  auto writer = SealWriter::start(key, kContext);
  ASSERT_TRUE(writer) << writer.error().message;
  const std::size_t pieces[] = {1, 7, kChunk, kChunk + 3, 100'000, 3 * kChunk};
  std::span<const std::byte> left(plain);
  for (std::size_t i = 0; !left.empty(); ++i) {
    const std::size_t take = std::min(left.size(), pieces[i % std::size(pieces)]);
    ASSERT_TRUE(writer->append(left.first(take)));
    left = left.subspan(take);
  }
  ASSERT_TRUE(writer->append({})) << "an empty piece is no chunk";
  const auto sealed = writer->finish();
  ASSERT_TRUE(sealed) << sealed.error().message;
  EXPECT_EQ(sealed->size(), sealedSize(c.size)) << "the same chunks as sealing it whole";
  const auto opened = open(key, kContext, *sealed);
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_TRUE(*opened == plain);
}

INSTANTIATE_TEST_SUITE_P(Sizes, SealedRoundTrip,
                         ::testing::Values(SizeCase{"Empty", 0, 1}, SizeCase{"OneByte", 1, 1},
                                           SizeCase{"ExactlyOneChunk", kChunk, 1},
                                           SizeCase{"OneChunkAndOneByte", kChunk + 1, 2},
                                           SizeCase{"FiveMegabytes", 5'000'000, 77}),
                         test::CaseName());

TEST(SealWriter, RefusesBytesAfterItFinished) {
  const SecretKey key = newKey();
  auto writer = SealWriter::start(key, kContext);
  ASSERT_TRUE(writer);
  ASSERT_TRUE(writer->finish());
  EXPECT_TRUE(failsWith(writer->append(plainBytes(1)), ErrorCode::InvalidState, {std::string(kContext), "after"}));
  EXPECT_TRUE(failsWith(writer->finish(), ErrorCode::InvalidState, {std::string(kContext), "finished twice"}));
}

// ---- sealed files: tampering ----

class SealedTampering : public ::testing::Test {
 protected:
  // Four chunks: three full ones and a final one of 100 bytes.
  const SecretKey key = newKey();
  const std::vector<std::byte> plain = plainBytes(3 * kChunk + 100);
  const std::vector<std::byte> sealed = sealOrThrow(key, kContext, plain);

  ::testing::AssertionResult refused(std::span<const std::byte> bytes, ErrorCode code, std::vector<std::string> parts,
                                     std::string_view context = kContext) const {
    parts.insert(parts.begin(), "sealed file " + std::string(context));
    return failsWith(open(key, context, bytes), code, parts);
  }
};

TEST_F(SealedTampering, AFileCutShortAnywhereIsRefused) {
  const auto cut = [&](std::size_t size) { return std::span(sealed).first(size); };
  EXPECT_TRUE(refused(cut(0), ErrorCode::Corrupt, {"not a sealed file"}));
  EXPECT_TRUE(refused(cut(5), ErrorCode::Corrupt, {"not a sealed file"}));
  EXPECT_TRUE(refused(cut(20), ErrorCode::Corrupt, {"inside its header", "20 of 30 bytes"}));
  EXPECT_TRUE(refused(cut(kFileHeader), ErrorCode::Corrupt, {"no chunk after its header"}));
  EXPECT_TRUE(refused(cut(kFileHeader + 2), ErrorCode::Corrupt, {"inside the length of chunk 0"}));
  EXPECT_TRUE(refused(cut(chunkOffset(1) - 1), ErrorCode::Corrupt, {"inside chunk 0", "65552 of its 65553 bytes"}));
  for (std::size_t chunks = 1; chunks <= 3; ++chunks)
    EXPECT_TRUE(refused(cut(chunkOffset(chunks)), ErrorCode::Corrupt,
                        {"ends after chunk " + std::to_string(chunks - 1), "without the final chunk"}))
        << "cut after " << chunks << " whole chunks";
  EXPECT_TRUE(refused(cut(sealed.size() - 1), ErrorCode::Corrupt, {"inside chunk 3"}));
}

TEST_F(SealedTampering, BytesAfterTheFinalChunkAreRefused) {
  auto longer = sealed;
  longer.push_back(std::byte{0});
  EXPECT_TRUE(refused(longer, ErrorCode::Corrupt, {"chunk 3", "is the final chunk, but 1 byte follows it"}));
  auto twice = sealed;
  twice.insert(twice.end(), sealed.begin() + long(chunkOffset(3)), sealed.end());  // the final chunk again
  EXPECT_TRUE(refused(twice, ErrorCode::Corrupt,
                      {"but " + std::to_string(sealed.size() - chunkOffset(3)) + " bytes follow it"}));
}

TEST_F(SealedTampering, ReorderedDroppedOrSplicedChunksAreRefused) {
  const auto chunk = [&](const std::vector<std::byte>& file, std::size_t index) {
    return std::vector<std::byte>(file.begin() + long(chunkOffset(index)), file.begin() + long(chunkOffset(index + 1)));
  };
  const auto replaceChunk = [&](std::vector<std::byte> file, std::size_t index, const std::vector<std::byte>& with) {
    std::copy(with.begin(), with.end(), file.begin() + long(chunkOffset(index)));
    return file;
  };
  const auto swapped = replaceChunk(replaceChunk(sealed, 1, chunk(sealed, 2)), 2, chunk(sealed, 1));
  EXPECT_TRUE(refused(swapped, ErrorCode::Corrupt, {"chunk 1", "does not authenticate", "reordered"}));

  auto dropped = sealed;
  dropped.erase(dropped.begin() + long(chunkOffset(1)), dropped.begin() + long(chunkOffset(2)));
  EXPECT_TRUE(refused(dropped, ErrorCode::Corrupt, {"chunk 1", "does not authenticate"}));

  // The same chunk of another file of the same key and context.
  const auto other = sealOrThrow(key, kContext, plainBytes(plain.size(), 2));
  EXPECT_TRUE(
      refused(replaceChunk(sealed, 2, chunk(other, 2)), ErrorCode::Corrupt, {"chunk 2", "does not authenticate"}));
  auto otherHeader = sealed;
  std::copy(other.begin(), other.begin() + long(kFileHeader), otherHeader.begin());
  EXPECT_TRUE(refused(otherHeader, ErrorCode::Corrupt, {"chunk 0", "does not authenticate"}));
}

TEST_F(SealedTampering, AnAlteredByteAnywhereIsRefused) {
  // Every byte of a small file, and bytes in each chunk (its length, first, middle and last byte) of the large one.
  const auto small = sealOrThrow(key, kContext, plainBytes(100));
  for (std::size_t i = 0; i < small.size(); ++i) {
    auto altered = small;
    altered[i] ^= std::byte{0x20};
    EXPECT_FALSE(open(key, kContext, altered)) << "byte " << i << " of " << small.size();
  }
  for (std::size_t index = 0; index < 4; ++index) {
    const std::size_t at = chunkOffset(index);
    const std::size_t end = std::min(chunkOffset(index + 1), sealed.size());
    for (const std::size_t i : {at, at + 4, (at + 4 + end) / 2, end - 1}) {
      auto altered = sealed;
      altered[i] ^= std::byte{0x01};
      EXPECT_TRUE(refused(altered, ErrorCode::Corrupt, {"chunk " + std::to_string(index)})) << "byte " << i;
    }
  }
}

TEST_F(SealedTampering, AWrongKeyOrContextOpensNothing) {
  EXPECT_TRUE(failsWith(open(newKey(), kContext, sealed), ErrorCode::Corrupt,
                        {"sealed file " + std::string(kContext), "chunk 0", "a wrong key"}));
  for (const std::string& context : {fileContext(kScanB, "body.glb").value(), fileContext(kScanA, "cloud.ply").value()})
    EXPECT_TRUE(refused(sealed, ErrorCode::Corrupt, {"chunk 0", "another scan or name"}, context)) << context;
}

TEST_F(SealedTampering, AnotherFormatIsNamed) {
  auto later = sealed;
  later[5] = std::byte{'2'};
  EXPECT_TRUE(refused(later, ErrorCode::Unsupported, {"format version byte 50", "reads SSENC1"}));
  const std::string text = "{\"not\": \"sealed\"}";
  EXPECT_TRUE(refused(std::as_bytes(std::span(text)), ErrorCode::Corrupt, {"not a sealed file"}));
}

TEST_F(SealedTampering, NoPlainBytesComeOutOfAChunkThatDoesNotAuthenticate) {
  auto altered = sealed;
  altered[chunkOffset(2) + 100] ^= std::byte{0x01};
  std::size_t handed = 0;
  const Status opened = openStream(key, kContext, altered, [&](std::span<const std::byte> chunk) -> Status {
    handed += chunk.size();
    return {};
  });
  EXPECT_TRUE(failsWith(opened, ErrorCode::Corrupt, {"chunk 2"}));
  EXPECT_EQ(handed, 2 * kChunk) << "the chunks before it, and nothing of it";
}

TEST_F(SealedTampering, AConsumersErrorStopsTheStream) {
  std::size_t calls = 0;
  const Status opened = openStream(key, kContext, sealed, [&](std::span<const std::byte>) -> Status {
    if (++calls == 2) return fail(ErrorCode::Io, "the client went away");
    return {};
  });
  EXPECT_TRUE(failsWith(opened, ErrorCode::Io, {"the client went away"}));
  EXPECT_EQ(calls, 2u);
}

// ---- sealed files on disk ----

TEST(SealedFile, IsWrittenAtomicallyAndReadBackWholeOrInChunks) {
  test::TempFolder folder;
  const SecretKey key = newKey();
  const fs::path path = folder.path() / "body.glb";
  const auto plain = plainBytes(2 * kChunk + 5);
  ASSERT_TRUE(sealFileAtomically(path, key, kContext, plain));
  EXPECT_EQ(std::distance(fs::directory_iterator(folder.path()), fs::directory_iterator()), 1)
      << "no staging file left";
  EXPECT_EQ(fs::file_size(path), sealedSize(plain.size()));

  const auto opened = openFile(path, key, kContext);
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_TRUE(*opened == plain);
  std::vector<std::byte> streamed;
  ASSERT_TRUE(openFileStream(path, key, kContext, [&](std::span<const std::byte> chunk) -> Status {
    streamed.insert(streamed.end(), chunk.begin(), chunk.end());
    return {};
  }));
  EXPECT_TRUE(streamed == plain);

  const std::string other = fileContext(kScanA, "cloud.ply").value();
  EXPECT_TRUE(
      failsWith(openFile(path, key, other), ErrorCode::Corrupt, {path.string(), "sealed file " + other, "chunk 0"}));
  EXPECT_TRUE(failsWith(openFileStream(path, key, other, [](std::span<const std::byte>) -> Status { return {}; }),
                        ErrorCode::Corrupt, {path.string(), "chunk 0"}));
  EXPECT_TRUE(failsWith(openFile(folder.path() / "missing.glb", key, kContext), ErrorCode::NotFound, {"missing.glb"}));
}

TEST(SealedFile, AWriterFinishesIntoItsFile) {
  test::TempFolder folder;
  const SecretKey key = newKey();
  const fs::path path = folder.path() / "cloud.ply";
  const auto plain = plainBytes(kChunk + 9);
  auto writer = SealWriter::start(key, kContext, plain.size());
  ASSERT_TRUE(writer);
  ASSERT_TRUE(writer->append(std::span(plain).first(10)));
  ASSERT_TRUE(writer->append(std::span(plain).subspan(10)));
  ASSERT_TRUE(sealFileAtomically(path, std::move(*writer)));
  const auto opened = openFile(path, key, kContext);
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_TRUE(*opened == plain);
}

// ---- throughput, for the notes ----

double threadCpuSeconds() {
  timespec now{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return double(now.tv_sec) + double(now.tv_nsec) * 1e-9;
}

TEST(SealedThroughput, SealsAndOpens100MB) {
  const SecretKey key = newKey();
  const auto plain = plainBytes(100'000'000);
  // Wall clock and this thread's CPU time: on a shared machine the first says how busy it was.
  struct Rates {
    double wall = 0;
    double cpu = 0;
  };
  const auto time = [&](const auto& run) {
    const auto wallStart = std::chrono::steady_clock::now();
    const double cpuStart = threadCpuSeconds();
    run();
    const double megabytes = double(plain.size()) / 1e6;
    return Rates{megabytes / std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count(),
                 megabytes / (threadCpuSeconds() - cpuStart)};
  };
  Result<std::vector<std::byte>> sealed, opened;
  const Rates sealRate = time([&] { sealed = seal(key, kContext, plain); });
  ASSERT_TRUE(sealed) << sealed.error().message;
  const Rates openRate = time([&] { opened = open(key, kContext, *sealed); });
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_TRUE(*opened == plain);
  std::cout << "100 MB, one thread: seal " << sealRate.wall << " MB/s wall, " << sealRate.cpu << " MB/s of CPU; open "
            << openRate.wall << " MB/s wall, " << openRate.cpu << " MB/s of CPU\n";
  RecordProperty("seal_mb_per_cpu_s", std::to_string(sealRate.cpu));
  RecordProperty("open_mb_per_cpu_s", std::to_string(openRate.cpu));
}

}  // namespace
}  // namespace scanstation::server
