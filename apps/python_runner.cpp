#include "python_runner.hpp"

#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "child_process.hpp"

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
  std::vector<std::string> argv{python, "-m", module};
  argv.insert(argv.end(), args.begin(), args.end());
  SpawnOptions options;
  options.environment = child_environment(python_dir);
  options.search_path = true;  // a bare interpreter name ("python3") is looked up in PATH
  try {
    return wait_process(spawn_process(argv, options));
  } catch (const std::exception& e) {
    std::cerr << "granshear: " << e.what() << " (the Python interpreter, for " << module << ")\n";
    return 127;
  }
}

int run_python_module(const std::string& module, const std::vector<std::string>& args) {
  return run_python_module(GRANSHEAR_PYTHON_EXECUTABLE, GRANSHEAR_PYTHON_PATH, module, args);
}

}  // namespace granshear::apps
