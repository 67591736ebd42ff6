// oss/input_file.h: whole input files, read up to a limit.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "oss/input_file.h"

namespace oss {
namespace {

namespace fs = std::filesystem;

class InputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string templ = (fs::temp_directory_path() / "oss-input-test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(templ.data()), nullptr);
    dir_ = templ;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name, const std::string& bytes) const {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  // The message of a refused read.
  static std::string error_of(const std::string& path, std::size_t limit = kMaxInputFileBytes) {
    try {
      read_input_file(path, "list 'L'", "a list", limit);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(read)";
  }
  fs::path dir_;
};

TEST_F(InputFileTest, TheLimitIs64MiB) { EXPECT_EQ(kMaxInputFileBytes, 67108864u); }

TEST_F(InputFileTest, AFileAtTheLimitIsRead) {
  EXPECT_EQ(read_input_file(file("a", "0123456789"), "list 'L'", "a list", 10), "0123456789");
  EXPECT_EQ(read_input_file(file("e", ""), "list 'L'", "a list", 10), "");
}

TEST_F(InputFileTest, ALargerFileIsRefusedByItsSize) {
  EXPECT_EQ(error_of(file("b", "0123456789A"), 10), "list 'L': is 11 bytes: expected a list of at most 10 bytes");
  // 64 MiB + 1, sparse: refused before a byte is read.
  const std::string big = (dir_ / "big").string();
  fs::resize_file(file("big", ""), kMaxInputFileBytes + 1);
  EXPECT_EQ(error_of(big), "list 'L': is 67108865 bytes: expected a list of at most 67108864 bytes (64 MiB)");
}

TEST_F(InputFileTest, AnEndlessFileIsRefusedAtTheLimit) {
  if (::access("/dev/zero", R_OK) != 0) GTEST_SKIP() << "no /dev/zero";
  EXPECT_EQ(error_of("/dev/zero"),
            "list 'L': gives more than 67108864 bytes (64 MiB): expected a list of at most "
            "67108864 bytes (64 MiB)");
  EXPECT_EQ(error_of("/dev/zero", 10), "list 'L': gives more than 10 bytes: expected a list of at most 10 bytes");
}

TEST_F(InputFileTest, MissingFilesAndFoldersAreNamed) {
  EXPECT_EQ(error_of((dir_ / "none").string()), "list 'L': cannot be read: No such file or directory");
  EXPECT_EQ(error_of(dir_.string()), "list 'L': cannot be read: it is a directory, not a list");
}

}  // namespace
}  // namespace oss
