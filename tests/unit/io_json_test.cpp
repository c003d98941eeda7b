#include <gtest/gtest.h>

#include <cmath>

#include "io/json.hpp"
#include "io_test_support.hpp"

namespace granshear::io {
namespace {

using test::slurp;
using test::TempDir;

TEST(IoJson, AtomicWriteStableOrderExactDoubles) {
  TempDir dir;
  const auto p = dir / "summary.json";
  nlohmann::ordered_json j;
  j["stage"] = "production";
  j["T"] = 0.1 + 0.2;
  j["alpha"] = 0.7;
  j["nan"] = std::nan("");
  write_json_atomic(p, j);
  const std::string text = slurp(p);
  EXPECT_LT(text.find("\"stage\""), text.find("\"T\""));  // insertion order kept
  EXPECT_EQ(text.back(), '\n');
  const auto back = read_json(p);
  EXPECT_EQ(back["T"].get<double>(), 0.1 + 0.2);
  EXPECT_TRUE(back["nan"].is_null());

  nlohmann::json sorted = {{"b", 1}, {"a", 2}};
  write_json_atomic(dir / "s.json", sorted);
  EXPECT_EQ(slurp(dir / "s.json"), "{\n  \"a\": 2,\n  \"b\": 1\n}\n");
}

TEST(IoJson, ParseErrorNamesTheFile) {
  TempDir dir;
  const auto p = dir / "bad.json";
  test::spit(p, "{\"a\": ");
  try {
    read_json(p);
    FAIL();
  } catch (const JsonError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace granshear::io
