#include "omniplan/dynamics/file_io.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "omniplan/dynamics/error.hpp"

namespace omniplan {

namespace fs = std::filesystem;

void writeFileAtomically(const std::string& path, const std::string& content,
                         const std::string& field) {
  const fs::path target(path);
  std::error_code ec;
  if (!target.parent_path().empty()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw InputError(field, "cannot write '" + path + "': " + ec.message());
  }
  // Same folder as the target, so that the rename does not cross file systems.
  const fs::path temporary = target.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (out) {
      out << content;
      out.flush();
    }
    if (!out) {
      out.close();
      fs::remove(temporary, ec);
      throw InputError(field, "cannot write '" + path + "'");
    }
  }
  fs::rename(temporary, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw InputError(field, "cannot write '" + path + "': " + ec.message());
  }
}

}  // namespace omniplan
