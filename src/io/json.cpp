#include "io/json.hpp"

#include "io/atomic_file.hpp"

namespace granshear::io {

std::string dump_json(const nlohmann::json& j, int indent) {
  // Replace invalid UTF-8 instead of throwing half-way through a summary.
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string dump_json(const nlohmann::ordered_json& j, int indent) {
  return j.dump(indent, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& j, int indent) {
  write_file_atomic(path, dump_json(j, indent));
}

void write_json_atomic(const std::filesystem::path& path, const nlohmann::ordered_json& j,
                       int indent) {
  write_file_atomic(path, dump_json(j, indent));
}

nlohmann::ordered_json read_json(const std::filesystem::path& path) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const IoError& e) {
    throw JsonError(std::string("json: ") + e.what());
  }
  try {
    return nlohmann::ordered_json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw JsonError("json: " + path.string() + ": " + e.what());
  }
}

}  // namespace granshear::io
