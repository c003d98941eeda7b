#pragma once
// Base of every exception thrown by granshear_io. Each message is complete on its own: it names
// the file (or configuration key), the value involved and what went wrong, so the caller can
// print e.what() and nothing else.
#include <stdexcept>
#include <string>

namespace granshear::io {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A system-level file operation failed (open, write, fsync, rename, ...). The message names the
// path and carries strerror(errno).
class IoError : public Error {
 public:
  using Error::Error;
};

}  // namespace granshear::io
