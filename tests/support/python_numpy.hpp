#pragma once
// Python with NumPy for tests that need an independent writer and reader of .npz files: the first
// python3 on this machine that can import numpy (a pyenv python3 may shadow Debian's), and a runner for
// a script text with arguments.

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace declash::test {

inline int run_shell(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline const std::string& python_with_numpy() {
  static const std::string found = [] {
    for (const char* candidate : {"python3", "/usr/bin/python3"}) {
      std::string ignored;
      if (run_shell(std::string(candidate) + " -c 'import numpy' 2>/dev/null", ignored) == 0) return std::string(candidate);
    }
    return std::string();
  }();
  return found;
}

// Writes `script` to `script_path` and runs it with args; returns the exit code, output in *output.
inline int run_python(const std::string& script_path, const std::string& script, const std::vector<std::string>& args,
                      std::string* output) {
  {
    std::ofstream(script_path) << script;
  }
  std::string command = python_with_numpy() + " '" + script_path + "'";
  for (const std::string& a : args) command += " '" + a + "'";
  std::string out;
  const int code = run_shell(command, out);
  if (output != nullptr) *output = out;
  return code;
}

}  // namespace declash::test
