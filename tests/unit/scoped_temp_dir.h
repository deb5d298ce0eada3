// A fresh directory under the system temp folder for one test's files, removed with all it
// holds when the object goes out of scope (an ASSERT that returns early included), so a unit
// test leaves nothing behind in the temp folder.
//
//   ssc::test_util::ScopedTempDir tmp;
//   const std::string path = tmp.File("metrics.jsonl");
#pragma once

#include <gtest/gtest.h>

#include <stdlib.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace ssc::test_util {

class ScopedTempDir {
 public:
  explicit ScopedTempDir(const std::string& prefix = "ssc_test") {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      ADD_FAILURE() << "mkdtemp(" << pattern << ") failed";
      return;
    }
    path_ = pattern;
  }
  ~ScopedTempDir() {
    std::error_code ec;  // best effort: a destructor does not throw
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace ssc::test_util
