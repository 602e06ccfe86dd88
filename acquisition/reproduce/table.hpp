#pragma once
// A table as pinhole reproduce prints it (terminal, Markdown) and saves it
// (CSV): a layout for people, with numbers and errors in one cell as the
// report prints them, and plain columns for programs.

#include <string>
#include <vector>

namespace pinhole::reproduce {

struct Table {
  std::string id;     // the CSV's file stem, e.g. "table-1"
  std::string title;  // e.g. "Table 1: threshold 240, with the median"
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> notes;  // lines below it: the data, the commands
  std::vector<std::string> csv_header;
  std::vector<std::vector<std::string>> csv_rows;
};

// "1780.83 (+0.77)": a value and its error in %, as the report's cells.
std::string value_and_error(double value, double error_pct);
// A number for a CSV cell, full precision.
std::string csv_number(double value);

}  // namespace pinhole::reproduce
