#pragma once
// Runs the real gridlight executable (GRIDLIGHT_BINARY) through the shell,
// capturing stdout and stderr in files under a private temp directory.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace gridlight::test {

struct CliResult {
  int code = -1;  // the exit status; -1 when the process did not exit normally
  std::string out, err;
  std::string command;
  // For EXPECT_* messages: what ran and what it said.
  std::string describe() const { return "command: " + command + "\nstdout:\n" + out + "\nstderr:\n" + err; }
};

// Single-quotes a word for /bin/sh.
inline std::string sh_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs `gridlight ARGS...` with the environment assignments `env`
// ("NAME=VALUE", applied through env(1)) in directory `cwd` (empty: the
// current one).
inline CliResult run_gridlight(const std::vector<std::string>& args, const std::vector<std::string>& env = {},
                               const std::string& cwd = "") {
  static const std::string io_dir = temp_dir();
  static int counter = 0;
  const std::string stem = io_dir + "/run" + std::to_string(counter++);
  std::string cmd;
  if (!cwd.empty()) cmd += "cd " + sh_quote(cwd) + " && ";
  if (!env.empty()) {
    cmd += "env";
    for (auto& e : env) cmd += " " + sh_quote(e);
    cmd += " ";
  }
  cmd += sh_quote(GRIDLIGHT_BINARY);
  for (auto& a : args) cmd += " " + sh_quote(a);
  CliResult r;
  r.command = cmd;
  const int status = std::system((cmd + " >" + sh_quote(stem + ".out") + " 2>" + sh_quote(stem + ".err")).c_str());
  r.code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  r.out = read_file(stem + ".out");
  r.err = read_file(stem + ".err");
  return r;
}

// Names of the entries of a directory (not recursive).
inline std::set<std::string> dir_entries(const std::string& dir) {
  std::set<std::string> names;
  for (auto& e : std::filesystem::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

inline std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

}  // namespace gridlight::test
