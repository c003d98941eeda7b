#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "io/csv.hpp"
#include "io_test_support.hpp"

namespace granshear::io {
namespace {

using test::slurp;
using test::spit;
using test::TempDir;

const std::vector<std::string> kCols = {"collisions", "time", "stage", "T"};

void write_rows(CsvWriter& w, int from, int to) {
  for (int i = from; i < to; ++i) {
    w.write_row({std::uint64_t(1000) * i, 0.1 * i, std::string(i < 3 ? "equilibrate" : "prod"),
                 1.0 / (i + 1)});
  }
}

TEST(IoCsv, WritesHeaderAndExactDoubles) {
  TempDir dir;
  const auto p = dir / "ts.csv";
  const std::vector<double> values = {0.1,           1.0 / 3, -0.0, 1e-310, 1.7976931348623157e308,
                                      6.02214076e23, 5e7};
  {
    CsvWriter w(p, {"i", "x"});
    for (std::size_t i = 0; i < values.size(); ++i) w.write_row({std::int64_t(i), values[i]});
    EXPECT_EQ(w.rows(), values.size());
  }
  const std::string text = slurp(p);
  EXPECT_EQ(text.substr(0, 4), "i,x\n");
  EXPECT_NE(text.find("0,0.10000000000000001\n"), std::string::npos) << text;
  EXPECT_NE(text.find("6,50000000\n"), std::string::npos) << text;
  const auto t = read_csv(p);
  ASSERT_EQ(t.columns, (std::vector<std::string>{"i", "x"}));
  const auto xs = t.column_as_double("x");
  ASSERT_EQ(xs.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(std::memcmp(&xs[i], &values[i], sizeof(double)), 0) << i;  // bit for bit
  }
}

TEST(IoCsv, QuotesOnlyWhenNeeded) {
  TempDir dir;
  const auto p = dir / "q.csv";
  {
    CsvWriter w(p, {"name", "v"});
    w.write_row({std::string("a,b"), 1.0});
    w.write_row({std::string("say \"hi\""), 2.0});
    w.write_row({std::string("plain"), std::numeric_limits<double>::quiet_NaN()});
  }
  EXPECT_EQ(slurp(p), "name,v\n\"a,b\",1\n\"say \"\"hi\"\"\",2\nplain,nan\n");
  const auto t = read_csv(p);
  EXPECT_EQ(t.rows[0][0], "a,b");
  EXPECT_EQ(t.rows[1][0], "say \"hi\"");
  EXPECT_TRUE(std::isnan(t.column_as_double("v")[2]));
}

TEST(IoCsv, AppendContinuesTheFile) {
  TempDir dir;
  const auto straight = dir / "straight.csv";
  const auto resumed = dir / "resumed.csv";
  {
    CsvWriter w(straight, kCols);
    write_rows(w, 0, 10);
  }
  {
    CsvWriter w(resumed, kCols);
    write_rows(w, 0, 4);
  }
  {
    auto w = CsvWriter::open_append(resumed, kCols);
    EXPECT_EQ(w.rows(), 4u);
    write_rows(w, 4, 10);
    EXPECT_EQ(w.rows(), 10u);
  }
  EXPECT_EQ(slurp(straight), slurp(resumed));
}

TEST(IoCsv, ResumeTruncatesToTheCheckpointRowCount) {
  TempDir dir;
  const auto straight = dir / "straight.csv";
  const auto resumed = dir / "resumed.csv";
  {
    CsvWriter w(straight, kCols);
    write_rows(w, 0, 10);
  }
  {
    CsvWriter w(resumed, kCols);
    write_rows(w, 0, 7);  // rows 5 and 6 were written after the checkpoint at 5 rows
    w.flush();
  }
  // And the process was killed in the middle of a row.
  spit(resumed, slurp(resumed) + "7000,0.7000000000000");
  {
    auto w = CsvWriter::resume(resumed, kCols, 5);
    EXPECT_EQ(w.rows(), 5u);
    write_rows(w, 5, 10);
  }
  EXPECT_EQ(slurp(straight), slurp(resumed));
}

TEST(IoCsv, TruncateByStepColumn) {
  TempDir dir;
  const auto p = dir / "t.csv";
  {
    CsvWriter w(p, kCols);
    write_rows(w, 0, 10);
  }
  EXPECT_EQ(csv_truncate_after(p, "collisions", 4500), 5u);  // rows 0..4000
  const auto t = read_csv(p);
  ASSERT_EQ(t.rows.size(), 5u);
  EXPECT_EQ(t.rows.back()[0], "4000");
  EXPECT_EQ(csv_truncate_after(p, "collisions", 1e9), 5u);  // nothing to drop
  EXPECT_THROW(csv_truncate_after(p, "nope", 1), CsvError);
}

TEST(IoCsv, OpenAppendDropsAnIncompleteLastLine) {
  TempDir dir;
  const auto p = dir / "t.csv";
  {
    CsvWriter w(p, kCols);
    write_rows(w, 0, 3);
  }
  const std::string complete = slurp(p);
  spit(p, complete + "3000,0.30000");
  auto w = CsvWriter::open_append(p, kCols);
  EXPECT_EQ(w.rows(), 3u);
  w.close();
  EXPECT_EQ(slurp(p), complete);
}

TEST(IoCsv, RefusesMismatchedHeaderOrTooFewRows) {
  TempDir dir;
  const auto p = dir / "t.csv";
  {
    CsvWriter w(p, kCols);
    write_rows(w, 0, 3);
  }
  try {
    CsvWriter::open_append(p, {"collisions", "time"});
    FAIL();
  } catch (const CsvError& e) {
    EXPECT_NE(std::string(e.what()).find("has columns collisions,time,stage,T"), std::string::npos)
        << e.what();
  }
  try {
    csv_truncate_rows(p, 4);
    FAIL();
  } catch (const CsvError& e) {
    EXPECT_NE(std::string(e.what()).find("has 3 complete rows, expected at least 4"),
              std::string::npos)
        << e.what();
  }
  CsvWriter w(dir / "u.csv", {"a", "b"});
  EXPECT_THROW(w.write_row({1.0}), CsvError);
}

TEST(IoCsv, NumberTableIsWrittenWholeWithEmptyFieldsForNaN) {
  TempDir dir;
  const auto p = dir / "table.csv";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  write_csv_atomic(p, {{"N = 13500"}, {"a", "b", "c"}, {{0.1, nan, inf}, {13500, -inf, -0.0}}});
  EXPECT_EQ(slurp(p), "# N = 13500\na,b,c\n0.10000000000000001,,inf\n13500,-inf,-0\n");
  EXPECT_FALSE(std::filesystem::exists(p.string() + ".tmp"));
  EXPECT_THROW(write_csv_atomic(p, {{}, {"a", "b"}, {{1.0}}}), CsvError);
  EXPECT_EQ(slurp(p), "# N = 13500\na,b,c\n0.10000000000000001,,inf\n13500,-inf,-0\n")
      << "a failed write leaves the old file";
}

}  // namespace
}  // namespace granshear::io
