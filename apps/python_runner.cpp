#include "python_runner.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#ifndef GRANSHEAR_PYTHON_DIR
#define GRANSHEAR_PYTHON_DIR "python"
#endif
#ifndef GRANSHEAR_PYTHON_PATH
#define GRANSHEAR_PYTHON_PATH GRANSHEAR_PYTHON_DIR
#endif
#ifndef GRANSHEAR_PYTHON_EXECUTABLE
#define GRANSHEAR_PYTHON_EXECUTABLE "/usr/bin/python3"
#endif

extern char** environ;

namespace granshear::apps {
namespace {

// Our environment with PYTHONPATH and MPLBACKEND replaced.
std::vector<std::string> child_environment(const std::string& python_dir) {
  std::vector<std::string> env;
  std::string old_path;
  bool have_backend = false;
  for (char** e = environ; e && *e; ++e) {
    std::string_view kv(*e);
    if (kv.starts_with("PYTHONPATH=")) {
      old_path = std::string(kv.substr(11));
      continue;
    }
    if (kv.starts_with("MPLBACKEND=")) have_backend = true;
    env.emplace_back(kv);
  }
  std::string path = "PYTHONPATH=" + python_dir;
  if (!old_path.empty()) path += ":" + old_path;
  env.push_back(std::move(path));
  if (!have_backend) env.emplace_back("MPLBACKEND=Agg");
  return env;
}

}  // namespace

int run_python_module(const std::string& python, const std::string& python_dir,
                      const std::string& module, const std::vector<std::string>& args) {
  std::vector<std::string> argv_s{python, "-m", module};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(argv_s.size() + 1);
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  std::vector<std::string> env_s = child_environment(python_dir);
  std::vector<char*> envp;
  envp.reserve(env_s.size() + 1);
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);

  std::cout.flush();
  std::cerr.flush();
  pid_t pid = 0;
  // posix_spawnp: a bare interpreter name ("python3") is looked up in PATH; a path is used as is.
  const int rc = posix_spawnp(&pid, python.c_str(), nullptr, nullptr, argv.data(), envp.data());
  if (rc != 0) {
    std::cerr << "granshear: cannot start the Python interpreter '" << python
              << "': " << std::strerror(rc) << '\n';
    return 127;
  }
  int status = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &status, 0);
    if (w == pid) break;
    if (w < 0 && errno == EINTR) continue;
    std::cerr << "granshear: waiting for '" << python << " -m " << module
              << "' failed: " << std::strerror(errno) << '\n';
    return 127;
  }
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    // Exec failure inside the child is reported by posix_spawn implementations as exit 127.
    return code;
  }
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

int run_python_module(const std::string& module, const std::vector<std::string>& args) {
  return run_python_module(GRANSHEAR_PYTHON_EXECUTABLE, GRANSHEAR_PYTHON_PATH, module, args);
}

}  // namespace granshear::apps
