#pragma once
// A folder made with mkdtemp and removed with everything in it when it goes out of scope: the
// benchmark's trajectory files, generate's maps until the whole set is made. Private to the
// bench library.
#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace omniplan::bench {

class TemporaryFolder {
 public:
  // <parent>/<prefix>XXXXXX, the parent created if need be.
  TemporaryFolder(const std::filesystem::path& parent, const std::string& prefix) {
    std::filesystem::create_directories(parent);
    std::string pattern = (parent / (prefix + "XXXXXX")).string();
    if (!::mkdtemp(pattern.data()))
      throw std::runtime_error("cannot create a temporary folder in " + parent.string());
    path_ = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace omniplan::bench
