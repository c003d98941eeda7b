#pragma once
// Running the Python side of granshear (the plotting package in python/granshear) from a
// subcommand: `python -m <module> args...` with PYTHONPATH pointing at the package.
//
// The interpreter is GRANSHEAR_PYTHON_EXECUTABLE and the search path GRANSHEAR_PYTHON_PATH
// (both compile-time string literals of the apps target, set by apps/CMakeLists.txt). The child is
// started by spawn_process (child_process.hpp), no shell: arguments are passed as they are. Its
// environment is ours with PYTHONPATH = GRANSHEAR_PYTHON_PATH prepended to any PYTHONPATH already
// set, and MPLBACKEND=Agg (no display needed). stdout / stderr are inherited.
#include <string>
#include <vector>

namespace granshear::apps {

// Exit status of the module: its exit code; 128 + signal number if it was killed by a signal;
// 127 if the interpreter could not be started (a message naming it is printed to stderr).
int run_python_module(const std::string& module, const std::vector<std::string>& args);

// The same with an explicit interpreter and package directory (for tests and other callers).
int run_python_module(const std::string& python, const std::string& python_dir,
                      const std::string& module, const std::vector<std::string>& args);

}  // namespace granshear::apps
