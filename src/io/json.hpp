#pragma once
// JSON files (summary.json and friends), written atomically with a stable key order.
//
// nlohmann::json keeps object keys sorted; nlohmann::ordered_json keeps insertion order. Either
// way the same data give the same bytes. Doubles are written so that they read back exactly
// (up to 17 significant digits); NaN and infinities, which JSON cannot represent, become null.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "io/error.hpp"

namespace granshear::io {

class JsonError : public Error {
 public:
  using Error::Error;
};

// Pretty-printed text with a trailing newline.
std::string dump_json(const nlohmann::json& j, int indent = 2);
std::string dump_json(const nlohmann::ordered_json& j, int indent = 2);

// write_file_atomic(path, dump_json(j)).
void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& j, int indent = 2);
void write_json_atomic(const std::filesystem::path& path, const nlohmann::ordered_json& j,
                       int indent = 2);

// Parse a JSON file; errors name the file.
nlohmann::ordered_json read_json(const std::filesystem::path& path);

}  // namespace granshear::io
