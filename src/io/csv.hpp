#pragma once
// CSV time series: a header line of column names, then one row per sample. Doubles are written
// with 17 significant digits ("%.17g"), so numpy.loadtxt / pandas read back exactly what the
// simulation computed; integers exactly; strings quoted only when needed (RFC 4180).
//
// Resuming a run: cut the file back to what it held at the checkpoint (by row count, which is
// exact even when two rows share a step, or by the value of a column such as "collisions"), then
// open it for appending. An incomplete last line (a process killed mid-row) is always dropped.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/number_table.hpp"
#include "io/error.hpp"

namespace granshear::io {

class CsvError : public Error {
 public:
  using Error::Error;
};

using CsvCell = std::variant<double, std::int64_t, std::uint64_t, std::string>;

class CsvWriter {
 public:
  // Create `path` (replacing any existing file) and write the header.
  CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns);
  // Open an existing file for appending. Its header must equal `columns`; an incomplete last
  // line is removed. rows() is the number of complete rows found.
  static CsvWriter open_append(const std::filesystem::path& path, std::vector<std::string> columns);
  // csv_truncate_rows(path, keep_rows) followed by open_append.
  static CsvWriter resume(const std::filesystem::path& path, std::vector<std::string> columns,
                          std::uint64_t keep_rows);

  CsvWriter(CsvWriter&& other) noexcept;
  CsvWriter& operator=(CsvWriter&& other) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  ~CsvWriter();

  // One row; the number of cells must equal the number of columns.
  void write_row(std::span<const CsvCell> cells);
  void write_row(std::initializer_list<CsvCell> cells) {
    write_row(std::span<const CsvCell>(cells.begin(), cells.size()));
  }
  // Hand buffered rows to the operating system (enough to survive the process being killed).
  void flush();
  // flush() and fsync (survives a power failure).
  void sync();
  void close();

  std::uint64_t rows() const { return rows_; }
  const std::vector<std::string>& columns() const { return columns_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  CsvWriter() = default;
  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
  std::uint64_t rows_ = 0;
  std::string line_;
};

// Keep the header and the first `keep_rows` complete rows; drop the rest. Throws CsvError if
// the file holds fewer complete rows. Returns keep_rows.
std::uint64_t csv_truncate_rows(const std::filesystem::path& path, std::uint64_t keep_rows);

// Keep the leading rows whose `column` is <= max_value (the first row above it and everything
// after are dropped, as is an incomplete last line). Returns the number of rows kept.
std::uint64_t csv_truncate_after(const std::filesystem::path& path, std::string_view column,
                                 double max_value);

// A whole table written at once and atomically (write_file_atomic): the comment lines ("# ..."),
// the header, the rows. Numbers at round-trip precision as above; NaN (no value) as an empty
// field, infinities as inf and -inf. Throws CsvError on a row whose length is not the header's.
void write_csv_atomic(const std::filesystem::path& path, const NumberTable& table);

// A tiny reader (tests, tools): every cell as text.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;

  // Index of a column; throws CsvError naming the column if absent.
  std::size_t column_index(std::string_view name) const;
  // A column parsed as doubles; throws CsvError on a cell that is not a number.
  std::vector<double> column_as_double(std::string_view name) const;
};

CsvTable read_csv(const std::filesystem::path& path);
CsvTable parse_csv(std::string_view text, std::string_view source);

}  // namespace granshear::io
