#include "sweep_resources.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <vector>

#include "io/number_format.hpp"
#include "sweep_values.hpp"

namespace granshear::apps::sweep {

int cores_value(const toml::node& n, const std::string& key) {
  const std::int64_t c = integer_value(n, key);
  if (c < 1 || c > 4096) {
    fail(key + " = " + std::to_string(c) + " is out of range: must be in 1 .. 4096", &n);
  }
  return static_cast<int>(c);
}

std::int64_t memory_value(const toml::node& n, const std::string& key) {
  const std::string allowed =
      "give megabytes as an integer (4000) or a string with a unit K, M, G or T (\"500M\", "
      "\"4G\")";
  double mb = 0;
  if (auto s = n.value_exact<std::string>()) {
    std::string t = *s;
    t.erase(std::remove_if(t.begin(), t.end(),
                           [](char c) { return std::isspace(static_cast<unsigned char>(c)); }),
            t.end());
    std::string unit;
    while (!t.empty() && std::isalpha(static_cast<unsigned char>(t.back()))) {
      unit.insert(unit.begin(),
                  static_cast<char>(std::toupper(static_cast<unsigned char>(t.back()))));
      t.pop_back();
    }
    if (unit.size() > 1 && unit.back() == 'B') unit.pop_back();
    if (unit.size() > 1 && unit.back() == 'I') unit.pop_back();
    const auto v = io::parse_double(t);
    double scale = 0;
    if (unit.empty() || unit == "M")
      scale = 1;
    else if (unit == "K")
      scale = 1.0 / 1024;
    else if (unit == "G")
      scale = 1024;
    else if (unit == "T")
      scale = 1024.0 * 1024;
    if (!v || !std::isfinite(*v) || scale == 0)
      fail(key + " = '" + *s + "' is not a memory size: " + allowed, &n);
    mb = *v * scale;
  } else if (n.is_number()) {
    mb = number_value(n, key);
  } else {
    fail(key + " must be a memory size, got " + describe(n) + ": " + allowed, &n);
  }
  if (!(mb >= 1) || mb > 1.0e9) {
    fail(key + " = " + describe(n).substr(describe(n).find(' ') + 1) +
             " is out of range: must be at least 1 MB (and below 1 PB)",
         &n);
  }
  return static_cast<std::int64_t>(std::ceil(mb));
}

std::int64_t time_value(const toml::node& n, const std::string& key) {
  const std::string allowed =
      "give minutes as an integer (90) or a Slurm time string (\"01:30:00\", \"2-00:00:00\", "
      "\"45\")";
  double seconds = 0;
  if (auto s = n.value_exact<std::string>()) {
    const std::string& t = *s;
    auto bad = [&]() { fail(key + " = '" + t + "' is not a time: " + allowed, &n); };
    std::string rest = t;
    double days = 0;
    const std::size_t dash = rest.find('-');
    const bool has_days = dash != std::string::npos;
    if (has_days) {
      const auto d = io::parse_int<std::int64_t>(rest.substr(0, dash));
      if (!d || *d < 0) bad();
      days = static_cast<double>(*d);
      rest = rest.substr(dash + 1);
    }
    std::vector<double> f;
    for (std::size_t pos = 0;;) {
      const std::size_t c = rest.find(':', pos);
      const auto v = io::parse_int<std::int64_t>(
          rest.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
      if (!v || *v < 0) bad();
      f.push_back(static_cast<double>(*v));
      if (c == std::string::npos) break;
      pos = c + 1;
    }
    if (f.size() > 3) bad();
    if (has_days) {  // D-HH, D-HH:MM, D-HH:MM:SS
      seconds =
          days * 86400 + f[0] * 3600 + (f.size() > 1 ? f[1] * 60 : 0) + (f.size() > 2 ? f[2] : 0);
    } else if (f.size() == 1) {  // MM
      seconds = f[0] * 60;
    } else if (f.size() == 2) {  // MM:SS
      seconds = f[0] * 60 + f[1];
    } else {  // HH:MM:SS
      seconds = f[0] * 3600 + f[1] * 60 + f[2];
    }
  } else if (n.is_number()) {
    seconds = 60 * number_value(n, key);
  } else {
    fail(key + " must be a time, got " + describe(n) + ": " + allowed, &n);
  }
  if (!(seconds >= 1)) fail(key + " is out of range: must be at least one second", &n);
  return static_cast<std::int64_t>(std::ceil(seconds / 60.0));
}

std::string slurm_time(std::int64_t minutes) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%lld-%02lld:%02lld:00", static_cast<long long>(minutes / 1440),
                static_cast<long long>(minutes % 1440 / 60), static_cast<long long>(minutes % 60));
  return buf;
}

std::string slurm_name_value(const toml::node& n, const std::string& key) {
  const auto s = n.value_exact<std::string>();
  if (!s) fail(key + " must be a string (a Slurm name), got " + describe(n), &n);
  const bool ok = !s->empty() && s->size() <= 64 && std::all_of(s->begin(), s->end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
  if (!ok) {
    fail(key + " = '" + *s +
             "' is not a Slurm name: give 1 .. 64 letters, digits, '_', '.' or '-' (e.g. "
             "\"compute\")",
         &n);
  }
  return *s;
}

ResourceOverride resource_keys(const toml::table& t, const std::string& section) {
  ResourceOverride o;
  if (const toml::node* n = t.get("cores")) o.cores = cores_value(*n, section + ".cores");
  if (const toml::node* n = t.get("memory")) o.mem_mb = memory_value(*n, section + ".memory");
  if (const toml::node* n = t.get("time")) o.runtime_min = time_value(*n, section + ".time");
  if (const toml::node* n = t.get("partition"))
    o.partition = slurm_name_value(*n, section + ".partition");
  if (const toml::node* n = t.get("account"))
    o.account = slurm_name_value(*n, section + ".account");
  return o;
}
}  // namespace granshear::apps::sweep
