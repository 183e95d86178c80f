// The inputs of the fuzzers (fuzz/), fed to their parsers through the fuzzers' own feed functions:
// every file of fuzz/regressions/<target>/ (each once crashed its fuzzer; docs/fuzzing.md) and of
// fuzz/corpus/<target>/ must come back as a value or an error. A crash, a sanitizer report or an
// exception escaping a parser fails the case of its target.

#include <gtest/gtest.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "scanstation/common/files.hpp"
#include "targets.hpp"

namespace scanstation::fuzz {

// Names the target in gtest's messages.
void PrintTo(const Target& target, std::ostream* out) { *out << target.name; }

namespace {

namespace fs = std::filesystem;

const fs::path kFuzz = fs::path(SCANSTATION_SOURCE_DIR) / "fuzz";

// The files of `folder`, in name order (none if it does not exist).
std::vector<fs::path> filesIn(const fs::path& folder) {
  std::vector<fs::path> files;
  if (fs::is_directory(folder))
    for (const auto& entry : fs::directory_iterator(folder))
      if (entry.is_regular_file()) files.push_back(entry.path());
  std::ranges::sort(files);
  return files;
}

struct Replayed {
  std::size_t files = 0;
  std::size_t accepted = 0;
};

Replayed replay(const Target& target, const fs::path& folder) {
  Replayed replayed;
  for (const fs::path& file : filesIn(folder)) {
    SCOPED_TRACE(file.string());
    auto bytes = readFile(file);
    EXPECT_TRUE(bytes) << bytes.error().message;
    if (!bytes) continue;
    const auto* data = reinterpret_cast<const std::uint8_t*>(bytes->data());
    ++replayed.files;
    // Caught here only to name the file and go on; the fuzzer reports an escaping exception as a crash.
    try {
      if (target.feed({data, bytes->size()})) ++replayed.accepted;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "an exception escaped the " << target.name << " parser: " << e.what();
    }
  }
  return replayed;
}

class FuzzTarget : public testing::TestWithParam<Target> {};

TEST_P(FuzzTarget, RegressionInputsComeBackAsValueOrError) {
  replay(GetParam(), kFuzz / "regressions" / GetParam().name);
}

// A corpus that the parser refuses all of would start the fuzzer at the first check.
TEST_P(FuzzTarget, SeedsComeBackAsValueOrErrorAndSomeAreAccepted) {
  const Replayed replayed = replay(GetParam(), kFuzz / "corpus" / GetParam().name);
  EXPECT_GT(replayed.files, 0u) << "no seeds in fuzz/corpus/" << GetParam().name;
  EXPECT_GT(replayed.accepted, 0u) << "the parser accepts none of the seeds in fuzz/corpus/" << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(Parsers, FuzzTarget, testing::ValuesIn(targets().begin(), targets().end()),
                         [](const testing::TestParamInfo<Target>& target) { return std::string(target.param.name); });

bool isTarget(const std::string& name) {
  return std::ranges::any_of(targets(), [&](const Target& t) { return t.name == name; });
}

// Inputs without a target of that name would never be replayed, nor fuzzed.
TEST(FuzzInputs, EveryCorpusRegressionAndDictionaryIsNamedAfterATarget) {
  for (const char* kind : {"corpus", "regressions"})
    for (const auto& entry : fs::directory_iterator(kFuzz / kind)) {
      if (entry.is_directory()) {
        EXPECT_TRUE(isTarget(entry.path().filename().string()))
            << entry.path() << " is not a target of fuzz/targets.cpp";
      }
    }
  for (const auto& entry : fs::directory_iterator(kFuzz / "dict"))
    EXPECT_TRUE(entry.path().extension() == ".dict" && isTarget(entry.path().stem().string()))
        << entry.path() << " is not a target's dictionary (NAME.dict)";
}

}  // namespace
}  // namespace scanstation::fuzz
