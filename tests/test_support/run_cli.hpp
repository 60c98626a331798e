#pragma once
// Runs the omniplan command-line program (OMNIPLAN_CLI) with its output captured (header-only).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace omniplan::test {

struct CliResult {
  int exit_code = -1;  // the program's exit status; 128 + signal if it was killed
  std::string out, err;
};

inline std::string readText(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh path in the temporary directory, unique per process and call.
inline std::filesystem::path temporaryPath(const std::string& stem, const std::string& ext) {
  static int counter = 0;
  return std::filesystem::temp_directory_path() /
         (stem + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ext);
}

inline std::filesystem::path writeTemporaryFile(const std::string& contents,
                                                const std::string& stem = "omniplan_test",
                                                const std::string& ext = ".json") {
  const auto path = temporaryPath(stem, ext);
  std::ofstream(path) << contents;
  return path;
}

// `arguments` is appended to the program path as is (quote what needs quoting).
inline CliResult runCli(const std::string& arguments) {
  const auto out = temporaryPath("omniplan_cli", ".out");
  const auto err = temporaryPath("omniplan_cli", ".err");
  const std::string command = std::string("'") + OMNIPLAN_CLI + "' " + arguments + " >'" +
                              out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  CliResult r;
  if (WIFEXITED(status))
    r.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status))
    r.exit_code = 128 + WTERMSIG(status);
  r.out = readText(out);
  r.err = readText(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace omniplan::test
