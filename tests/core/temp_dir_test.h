// A GoogleTest fixture with a fresh folder per test (mkdtemp under the
// system's temporary folder), removed after it.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace oss_test {

class TempDirTest : public ::testing::Test {
 protected:
  // prefix: the folder's name before mkdtemp's six random characters.
  explicit TempDirTest(const char* prefix) : prefix_(prefix) {}

  void SetUp() override {
    std::string templ = (std::filesystem::temp_directory_path() / (prefix_ + "XXXXXX")).string();
    ASSERT_NE(::mkdtemp(templ.data()), nullptr) << templ;
    dir_ = templ;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Writes the file `name` of the folder (bytes as they are); its path.
  std::string write_file(const std::string& name, const std::string& bytes) const {
    const std::string p = path(name);
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace oss_test
