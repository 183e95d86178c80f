#include <gtest/gtest.h>

#include <filesystem>

#include "scanstation/common/files.hpp"

namespace scanstation {
namespace fs = std::filesystem;

class FilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("scanstation-files-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(FilesTest, AtomicWriteReplacesContentAndLeavesNoTemporary) {
  const fs::path file = dir_ / "a.txt";
  ASSERT_TRUE(writeFileAtomically(file, std::string_view("first")));
  ASSERT_TRUE(writeFileAtomically(file, std::string_view("second")));
  EXPECT_EQ(readFile(file).value(), "second");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(FilesTest, ReadingAMissingFileSaysNotFound) {
  auto r = readFile(dir_ / "nope");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::NotFound);
  EXPECT_NE(r.error().message.find("nope"), std::string::npos);
}

TEST_F(FilesTest, StagingDirectoryAppearsOnlyOnCommit) {
  const fs::path target = dir_ / "rec";
  {
    auto staging = StagingDirectory::create(target);
    ASSERT_TRUE(staging);
    ASSERT_TRUE(writeFileAtomically(staging->path() / "x", std::string_view("1")));
    EXPECT_FALSE(fs::exists(target));
    ASSERT_TRUE(staging->commit());
  }
  EXPECT_TRUE(fs::exists(target / "x"));
}

TEST_F(FilesTest, AbandonedStagingDirectoryIsRemoved) {
  const fs::path target = dir_ / "rec";
  {
    auto staging = StagingDirectory::create(target);
    ASSERT_TRUE(staging);
    ASSERT_TRUE(writeFileAtomically(staging->path() / "x", std::string_view("1")));
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(FilesTest, StagingRefusesAnExistingFolder) {
  fs::create_directory(dir_ / "rec");
  auto staging = StagingDirectory::create(dir_ / "rec");
  ASSERT_FALSE(staging);
  EXPECT_NE(staging.error().message.find("already exists"), std::string::npos);
}

}  // namespace scanstation
