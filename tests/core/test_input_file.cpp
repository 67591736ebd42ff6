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
#include "temp_dir_test.h"

namespace oss {
namespace {

namespace fs = std::filesystem;

class InputFileTest : public oss_test::TempDirTest {
 protected:
  InputFileTest() : TempDirTest("oss-input-test-") {}
  // The message of a refused read.
  static std::string error_of(const std::string& path, std::size_t limit = kMaxInputFileBytes) {
    try {
      read_input_file(path, "list 'L'", "a list", limit);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(read)";
  }
};

TEST_F(InputFileTest, TheLimitIs64MiB) { EXPECT_EQ(kMaxInputFileBytes, 67108864u); }

TEST_F(InputFileTest, AFileAtTheLimitIsRead) {
  EXPECT_EQ(read_input_file(write_file("a", "0123456789"), "list 'L'", "a list", 10), "0123456789");
  EXPECT_EQ(read_input_file(write_file("e", ""), "list 'L'", "a list", 10), "");
}

TEST_F(InputFileTest, ALargerFileIsRefusedByItsSize) {
  EXPECT_EQ(error_of(write_file("b", "0123456789A"), 10), "list 'L': is 11 bytes: expected a list of at most 10 bytes");
  // 64 MiB + 1, sparse: refused before a byte is read.
  const std::string big = (dir_ / "big").string();
  fs::resize_file(write_file("big", ""), kMaxInputFileBytes + 1);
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
