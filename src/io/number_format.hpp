#pragma once
// Locale-independent number formatting and parsing shared by the text formats.
// Doubles are written with 17 significant digits (the printf "%.17g" format), which reads back
// to the identical bit pattern; integers exactly.
#include <charconv>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace granshear::io {

// Append x as "%.17g" (e.g. 0.10000000000000001, -0, 1.0000000000000001e+300, nan, inf).
inline void append_g17(std::string& out, double x) {
  char buf[40];
  const auto res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
  out.append(buf, res.ptr);
}

inline std::string format_g17(double x) {
  std::string s;
  append_g17(s, x);
  return s;
}

// Shortest representation that reads back exactly (e.g. 0.1, 5e+07).
inline std::string format_shortest(double x) {
  char buf[40];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

template <class Int>
inline void append_int(std::string& out, Int v) {
  char buf[24];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

// Parse a whole token as a double (accepts a leading '+', "nan", "inf"). nullopt if the token
// is not entirely a number.
inline std::optional<double> parse_double(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

template <class Int>
inline std::optional<Int> parse_int(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  Int v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace granshear::io
