#include "io/csv.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <utility>

#include "io/atomic_file.hpp"
#include "io/number_format.hpp"

namespace granshear::io {
namespace {

struct Record {
  std::vector<std::string> fields;
  std::size_t end = 0;    // byte offset just past the record's newline (or end of text)
  bool complete = false;  // ended with a newline
};

// Split `text` into records (RFC 4180: fields may be quoted, quotes doubled inside quotes,
// quoted fields may contain commas and newlines).
std::vector<Record> scan_records(std::string_view text) {
  std::vector<Record> out;
  std::size_t i = 0;
  const std::size_t n = text.size();
  while (i < n) {
    Record r;
    std::string field;
    bool in_quotes = false;
    bool done = false;
    while (i < n && !done) {
      const char c = text[i];
      if (in_quotes) {
        if (c == '"') {
          if (i + 1 < n && text[i + 1] == '"') {
            field.push_back('"');
            i += 2;
            continue;
          }
          in_quotes = false;
        } else {
          field.push_back(c);
        }
        ++i;
        continue;
      }
      if (c == '"') {
        in_quotes = true;
      } else if (c == ',') {
        r.fields.push_back(std::move(field));
        field.clear();
      } else if (c == '\n') {
        done = true;
        r.complete = true;
      } else if (c != '\r') {
        field.push_back(c);
      }
      ++i;
    }
    r.fields.push_back(std::move(field));
    r.end = i;
    out.push_back(std::move(r));
  }
  return out;
}

bool needs_quotes(std::string_view s) {
  if (s.empty()) return false;
  if (s.front() == ' ' || s.back() == ' ') return true;
  return s.find_first_of(",\"\n\r") != std::string_view::npos;
}

void append_field(std::string& out, std::string_view s) {
  if (!needs_quotes(s)) {
    out.append(s);
    return;
  }
  out.push_back('"');
  for (char c : s) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

std::string header_line(const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) line.push_back(',');
    append_field(line, columns[i]);
  }
  line.push_back('\n');
  return line;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ",";
    s += v[i];
  }
  return s;
}

void truncate_file(const std::filesystem::path& path, std::size_t size) {
  if (::truncate(path.c_str(), static_cast<off_t>(size)) != 0) {
    throw CsvError("csv: cannot truncate " + path.string() + ": " + std::strerror(errno));
  }
  fsync_file(path);
}

std::string read_for_csv(const std::filesystem::path& path) {
  try {
    return read_file(path);
  } catch (const IoError& e) {
    throw CsvError(std::string("csv: ") + e.what());
  }
}

// Header checks shared by the truncation functions and open_append.
std::vector<Record> records_with_header(const std::filesystem::path& path, std::string_view text) {
  auto recs = scan_records(text);
  if (recs.empty() || !recs.front().complete) {
    throw CsvError("csv: " + path.string() + " has no complete header line");
  }
  return recs;
}

std::uint64_t complete_rows(const std::vector<Record>& recs) {
  std::uint64_t n = 0;
  for (std::size_t i = 1; i < recs.size(); ++i) n += recs[i].complete ? 1 : 0;
  return n;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

CsvWriter::CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns)
    : path_(path), columns_(std::move(columns)) {
  if (columns_.empty()) throw CsvError("csv: " + path_.string() + ": no columns given");
  file_ = std::fopen(path_.c_str(), "wb");
  if (!file_) throw CsvError("csv: cannot create " + path_.string() + ": " + std::strerror(errno));
  const std::string h = header_line(columns_);
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) {
    const int err = errno;
    std::fclose(file_);
    file_ = nullptr;
    throw CsvError("csv: cannot write " + path_.string() + ": " + std::strerror(err));
  }
}

CsvWriter CsvWriter::open_append(const std::filesystem::path& path,
                                 std::vector<std::string> columns) {
  const std::string text = read_for_csv(path);
  const auto recs = records_with_header(path, text);
  if (recs.front().fields != columns) {
    throw CsvError("csv: " + path.string() + " has columns " + join(recs.front().fields) +
                   ", expected " + join(columns) + " (written by a different version?)");
  }
  std::size_t keep_bytes = text.size();
  if (!recs.back().complete) keep_bytes = recs.size() >= 2 ? recs[recs.size() - 2].end : 0;
  if (keep_bytes != text.size()) truncate_file(path, keep_bytes);

  CsvWriter w;
  w.path_ = path;
  w.columns_ = std::move(columns);
  w.rows_ = complete_rows(recs);
  w.file_ = std::fopen(path.c_str(), "ab");
  if (!w.file_) {
    throw CsvError("csv: cannot open " + path.string() + " for appending: " + std::strerror(errno));
  }
  return w;
}

CsvWriter CsvWriter::resume(const std::filesystem::path& path, std::vector<std::string> columns,
                            std::uint64_t keep_rows) {
  csv_truncate_rows(path, keep_rows);
  return open_append(path, std::move(columns));
}

CsvWriter::CsvWriter(CsvWriter&& o) noexcept
    : path_(std::move(o.path_)),
      columns_(std::move(o.columns_)),
      file_(std::exchange(o.file_, nullptr)),
      rows_(o.rows_),
      line_(std::move(o.line_)) {}

CsvWriter& CsvWriter::operator=(CsvWriter&& o) noexcept {
  if (this != &o) {
    if (file_) std::fclose(file_);
    path_ = std::move(o.path_);
    columns_ = std::move(o.columns_);
    file_ = std::exchange(o.file_, nullptr);
    rows_ = o.rows_;
    line_ = std::move(o.line_);
  }
  return *this;
}

void write_csv_atomic(const std::filesystem::path& path, const NumberTable& table) {
  std::string text;
  for (const std::string& c : table.comments) text += "# " + c + "\n";
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    if (i) text.push_back(',');
    append_field(text, table.columns[i]);
  }
  text.push_back('\n');
  for (const std::vector<double>& row : table.rows) {
    if (row.size() != table.columns.size()) {
      throw CsvError("csv: " + path.string() + ": row has " + std::to_string(row.size()) +
                     " cells, the header has " + std::to_string(table.columns.size()) + " columns");
    }
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) text.push_back(',');
      const double x = row[i];
      if (std::isinf(x)) {
        text += x > 0 ? "inf" : "-inf";
      } else if (!std::isnan(x)) {
        append_g17(text, x);
      }
    }
    text.push_back('\n');
  }
  write_file_atomic(path, text);
}

CsvWriter::~CsvWriter() {
  if (file_) std::fclose(file_);
}

void CsvWriter::write_row(std::span<const CsvCell> cells) {
  if (!file_) throw CsvError("csv: " + path_.string() + " is closed");
  if (cells.size() != columns_.size()) {
    throw CsvError("csv: " + path_.string() + ": row has " + std::to_string(cells.size()) +
                   " cells, the header has " + std::to_string(columns_.size()) + " columns");
  }
  line_.clear();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) line_.push_back(',');
    std::visit(
        [this](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, double>) {
            append_g17(line_, v);
          } else if constexpr (std::is_same_v<T, std::string>) {
            append_field(line_, v);
          } else {
            append_int(line_, v);
          }
        },
        cells[i]);
  }
  line_.push_back('\n');
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size()) {
    throw CsvError("csv: cannot write " + path_.string() + ": " + std::strerror(errno));
  }
  ++rows_;
}

void CsvWriter::flush() {
  if (file_ && std::fflush(file_) != 0) {
    throw CsvError("csv: cannot write " + path_.string() + ": " + std::strerror(errno));
  }
}

void CsvWriter::sync() {
  flush();
  if (file_ && ::fsync(::fileno(file_)) != 0 && errno != EINVAL) {
    throw CsvError("csv: cannot fsync " + path_.string() + ": " + std::strerror(errno));
  }
}

void CsvWriter::close() {
  if (!file_) return;
  std::FILE* f = std::exchange(file_, nullptr);
  if (std::fclose(f) != 0) {
    throw CsvError("csv: cannot write " + path_.string() + ": " + std::strerror(errno));
  }
}

// ---------------------------------------------------------------------------------------------

std::uint64_t csv_truncate_rows(const std::filesystem::path& path, std::uint64_t keep_rows) {
  const std::string text = read_for_csv(path);
  const auto recs = records_with_header(path, text);
  const std::uint64_t have = complete_rows(recs);
  if (have < keep_rows) {
    throw CsvError("csv: " + path.string() + " has " + std::to_string(have) +
                   " complete rows, expected at least " + std::to_string(keep_rows) +
                   " (the file is older than the checkpoint)");
  }
  const std::size_t keep_bytes = recs[keep_rows].end;  // recs[0] is the header
  if (keep_bytes != text.size()) truncate_file(path, keep_bytes);
  return keep_rows;
}

std::uint64_t csv_truncate_after(const std::filesystem::path& path, std::string_view column,
                                 double max_value) {
  const std::string text = read_for_csv(path);
  const auto recs = records_with_header(path, text);
  const auto& header = recs.front().fields;
  std::size_t col = header.size();
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == column) col = i;
  }
  if (col == header.size()) {
    throw CsvError("csv: " + path.string() + " has no column '" + std::string(column) + "'");
  }
  std::uint64_t kept = 0;
  for (std::size_t i = 1; i < recs.size(); ++i) {
    if (!recs[i].complete || recs[i].fields.size() <= col) break;
    const auto v = parse_double(recs[i].fields[col]);
    if (!v) {
      throw CsvError("csv: " + path.string() + ": row " + std::to_string(i) + ", column '" +
                     std::string(column) + "' is not a number: '" + recs[i].fields[col] + "'");
    }
    if (*v > max_value) break;
    ++kept;
  }
  const std::size_t keep_bytes = recs[kept].end;
  if (keep_bytes != text.size()) truncate_file(path, keep_bytes);
  return kept;
}

// ---------------------------------------------------------------------------------------------

std::size_t CsvTable::column_index(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  throw CsvError("csv: no column '" + std::string(name) + "'");
}

std::vector<double> CsvTable::column_as_double(std::string_view name) const {
  const std::size_t c = column_index(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto v = c < rows[r].size() ? parse_double(rows[r][c]) : std::nullopt;
    if (!v) {
      throw CsvError("csv: row " + std::to_string(r + 1) + ", column '" + std::string(name) +
                     "' is not a number");
    }
    out.push_back(*v);
  }
  return out;
}

CsvTable parse_csv(std::string_view text, std::string_view source) {
  auto recs = scan_records(text);
  if (recs.empty()) throw CsvError("csv: " + std::string(source) + " is empty");
  CsvTable t;
  t.columns = std::move(recs.front().fields);
  for (std::size_t i = 1; i < recs.size(); ++i) {
    if (recs[i].fields.size() == 1 && recs[i].fields[0].empty()) continue;  // blank line
    if (recs[i].fields.size() != t.columns.size()) {
      throw CsvError("csv: " + std::string(source) + ": line " + std::to_string(i + 1) + " has " +
                     std::to_string(recs[i].fields.size()) + " fields, expected " +
                     std::to_string(t.columns.size()));
    }
    t.rows.push_back(std::move(recs[i].fields));
  }
  return t;
}

CsvTable read_csv(const std::filesystem::path& path) {
  return parse_csv(read_for_csv(path), path.string());
}

}  // namespace granshear::io
