#pragma once
// pinhole reproduce's outputs: each table as aligned text on the terminal,
// as Markdown in DIR/report.md, and as DIR/NAME.csv; the plots linked from
// the report.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "table.hpp"

namespace pinhole::reproduce {

struct ReportSection {
  std::string heading;
  std::vector<std::string> paragraphs;
  std::vector<Table> tables;
  std::vector<std::filesystem::path> images;  // relative to the report
};

// Columns padded to their widest cell, the title above, the notes below.
void print_table(std::FILE* out, const Table& table);
std::string markdown_table(const Table& table);
// DIR/ID.csv; throws std::runtime_error when it cannot be written.
std::filesystem::path write_csv(const std::filesystem::path& dir, const Table& table);
void write_markdown(const std::filesystem::path& file, const std::string& title,
                    const std::vector<std::string>& intro,
                    const std::vector<ReportSection>& sections);

}  // namespace pinhole::reproduce
