#include "omniplan/dynamics/file_io.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "omniplan/dynamics/error.hpp"

namespace omniplan {

namespace fs = std::filesystem;

void checkOutputPath(const std::string& path, const InputField& field) {
  if (path.empty()) return;
  auto refuse = [&](const std::string& why) {
    throw InputError(field, "cannot write '" + path + "': " + why);
  };
  std::error_code ec;
  const fs::path target = fs::absolute(path, ec);
  if (ec) refuse(ec.message());
  if (fs::is_directory(target, ec)) refuse("it is a folder");
  fs::path folder = target.parent_path();
  while (!fs::exists(folder, ec)) {
    if (ec || folder == folder.parent_path()) refuse("no existing folder on its way");
    folder = folder.parent_path();
  }
  if (!fs::is_directory(folder, ec)) refuse("'" + folder.string() + "' is not a folder");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    refuse("'" + folder.string() + "' is not writable");
}

void writeFileAtomically(const std::string& path, const std::string& content,
                         const InputField& field) {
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
