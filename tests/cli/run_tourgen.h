#pragma once
// Runs the real tourgen executable and captures its exit status, stdout and stderr.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_paths.h"  // slurp

namespace tourgen::test {

struct RunResult {
  bool exited = false;  ///< false when killed by a signal (a crash)
  int status = -1;      ///< exit status when exited
  std::string out, err;
};

inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// args: already separate words; each is quoted for the shell. shell_prefix: run first
/// in the same shell (e.g. "ulimit -f 64; ").
inline RunResult runTourgen(const std::vector<std::string>& args, const std::string& shell_prefix = "") {
  static int counter = 0;
  std::filesystem::path dir;  // made new here (never one that was there), removed below
  do {
    dir = std::filesystem::temp_directory_path() / ("tourgen_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  } while (!std::filesystem::create_directory(dir));
  std::string cmd = shell_prefix + shellQuote(TOURGEN_EXE);
  for (const std::string& a : args) cmd += " " + shellQuote(a);
  cmd += " >" + shellQuote((dir / "out").string()) + " 2>" + shellQuote((dir / "err").string()) + " </dev/null";
  const int raw = std::system(cmd.c_str());
  RunResult r;
  r.exited = raw != -1 && WIFEXITED(raw);
  r.status = r.exited ? WEXITSTATUS(raw) : -1;
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  std::filesystem::remove_all(dir);
  return r;
}

}  // namespace tourgen::test
