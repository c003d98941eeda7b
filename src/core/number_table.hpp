#pragma once
// A table of numbers with named columns: what a computation hands to the writer of a CSV file
// (io/csv.hpp, write_csv_atomic), so that the computation writes no file itself.
#include <string>
#include <vector>

namespace granshear {

struct NumberTable {
  std::vector<std::string> comments;  // lines written before the header, each after "# "
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // NaN: no value (an empty field)
};

}  // namespace granshear
