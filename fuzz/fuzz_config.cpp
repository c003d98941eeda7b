// libFuzzer target: the run configuration parser, io::parse_config (TOML text -> validated
// RunConfig). Contract (src/io/config.hpp): any input either parses or throws io::ConfigError
// (an io::Error); never a crash, a hang, a sanitizer report or another exception. An accepted
// configuration must round-trip: parse_config(to_toml(c)) == c.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "io/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  granshear::io::RunConfig c;
  try {
    c = granshear::io::parse_config(text, {}, "fuzz.toml");
  } catch (const granshear::io::Error&) {
    return 0;
  }
  // Round trip of an accepted configuration (config.toml of every run is written this way).
  const std::string again = granshear::io::to_toml(c);
  granshear::io::RunConfig d;
  try {
    d = granshear::io::parse_config(again, {}, "fuzz-roundtrip.toml");
  } catch (const granshear::io::Error&) {
    std::abort();  // what we write must be readable
  }
  if (!(c == d)) std::abort();
  return 0;
}
