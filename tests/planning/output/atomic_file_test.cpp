// writeFileAtomic: the file is whole or absent (written through name.tmp and a rename), old files
// are replaced, missing folders are created, and failures name the file and leave no .tmp behind.
#include "planning/output/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// A fresh, empty directory per test, removed afterwards.
class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("flexplan_atomic_file_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string read(const fs::path& path) const {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  bool anyTmpLeft(const fs::path& dir) const {
    for (const auto& entry : fs::recursive_directory_iterator(dir))
      if (entry.path().extension() == ".tmp") return true;
    return false;
  }
  std::string error(const fs::path& dir, const std::string& name,
                    const std::string& content) const {
    try {
      writeFileAtomic(dir, name, content);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return {};
  }

  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesAreAtomicAndReplaceOldFiles) {
  writeFileAtomic(dir_, "a.txt", "old");
  writeFileAtomic(dir_, "a.txt", "new");
  EXPECT_EQ(read(dir_ / "a.txt"), "new");
  EXPECT_FALSE(anyTmpLeft(dir_));
  // A shorter content leaves nothing of the longer one.
  writeFileAtomic(dir_, "a.txt", "n");
  EXPECT_EQ(read(dir_ / "a.txt"), "n");
}

TEST_F(AtomicFileTest, WriteIntoAFileThrowsAndLeavesNoTmp) {
  writeFileAtomic(dir_, "plain", "x");
  const std::string what = error(dir_ / "plain", "a.txt", "y");
  EXPECT_THAT(what, HasSubstr("cannot create " + (dir_ / "plain").string()));
  EXPECT_FALSE(anyTmpLeft(dir_));
  EXPECT_EQ(read(dir_ / "plain"), "x");
}

TEST_F(AtomicFileTest, CreatesMissingFoldersAndKeepsBytesAsGiven) {
  const fs::path deep = dir_ / "run" / "plots";
  const char raw[] = "line 1\r\nline 2\n\0binary\xff";
  const std::string content(raw, sizeof raw - 1);
  writeFileAtomic(deep, "data.bin", content);
  EXPECT_EQ(read(deep / "data.bin"), content);
  writeFileAtomic(deep, "empty", "");
  EXPECT_TRUE(fs::exists(deep / "empty"));
  EXPECT_EQ(fs::file_size(deep / "empty"), 0u);
  EXPECT_FALSE(anyTmpLeft(dir_));
}

TEST_F(AtomicFileTest, ATargetThatIsAFolderIsNotReplacedAndNamesBothFiles) {
  fs::create_directories(dir_ / "a.txt" / "inside");
  const std::string what = error(dir_, "a.txt", "y");
  EXPECT_THAT(what, HasSubstr("cannot rename " + (dir_ / "a.txt.tmp").string() + " to " +
                              (dir_ / "a.txt").string()));
  EXPECT_TRUE(fs::is_directory(dir_ / "a.txt" / "inside"));
  EXPECT_FALSE(anyTmpLeft(dir_));
}

TEST_F(AtomicFileTest, AnUnwritableTmpNamesTheTmpFile) {
  // name.tmp is a folder that is not empty: the write fails and the folder is left alone.
  fs::create_directories(dir_ / "a.txt.tmp" / "keep");
  const std::string what = error(dir_, "a.txt", "y");
  EXPECT_THAT(what, HasSubstr("cannot write " + (dir_ / "a.txt.tmp").string() + ": "));
  EXPECT_FALSE(fs::exists(dir_ / "a.txt"));
  EXPECT_TRUE(fs::is_directory(dir_ / "a.txt.tmp" / "keep"));
}

}  // namespace
}  // namespace flexplan
