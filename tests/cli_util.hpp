// Helpers shared by the command-line tests (test_cli, test_world_cli, test_flights,
// test_trajectory_cli): a private temporary directory, shell quoting, reading a file, and running
// morpheus-sim with its output captured.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace morpheus::test {

namespace fs = std::filesystem;

// A fresh directory under /tmp, removed with everything in it at scope exit.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "morpheus_test") {
    std::string tmpl = "/tmp/" + prefix + "_XXXXXX";
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliResult {
  int code = -1;       // exit status, or -1 if the process did not exit normally
  std::string output;  // stdout and stderr together
};

// Run `exe` with `args` (each shell-quoted), stdin from /dev/null, stdout+stderr captured in a
// file inside `tmp` (removed afterwards).
inline CliResult runCommand(const std::string& exe, const std::vector<std::string>& args, const TempDir& tmp) {
  const fs::path log = tmp.path() / "cli_output.txt";
  std::string cmd = shellQuote(exe);
  for (const auto& a : args) cmd += " " + shellQuote(a);
  cmd += " >" + shellQuote(log.string()) + " 2>&1 </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  r.output = readFile(log);
  std::error_code ec;
  fs::remove(log, ec);
  return r;
}

inline bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

}  // namespace morpheus::test
