#include "report_writer.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>

namespace pinhole::reproduce {

namespace {

// UTF-8 aware width: continuation bytes take no column.
std::size_t columns(const std::string& s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string markdown_cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out.flush()) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace

void print_table(std::FILE* out, const Table& t) {
  std::vector<std::size_t> width(t.header.size(), 0);
  auto widen = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size() && i < width.size(); ++i)
      width[i] = std::max(width[i], columns(row[i]));
  };
  widen(t.header);
  for (const auto& row : t.rows) widen(row);
  auto print_row = [&](const std::vector<std::string>& row) {
    std::string line;
    for (std::size_t i = 0; i < row.size() && i < width.size(); ++i) {
      line += (i ? "  " : "") + row[i] + std::string(width[i] - columns(row[i]), ' ');
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    std::fprintf(out, "%s\n", line.c_str());
  };
  std::fprintf(out, "\n%s\n", t.title.c_str());
  print_row(t.header);
  for (const auto& row : t.rows) print_row(row);
  for (const std::string& note : t.notes) std::fprintf(out, "  %s\n", note.c_str());
}

std::string markdown_table(const Table& t) {
  std::string md = "**" + t.title + "**\n\n|";
  for (const std::string& h : t.header) md += " " + markdown_cell(h) + " |";
  md += "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) md += "---|";
  md += "\n";
  for (const auto& row : t.rows) {
    md += "|";
    for (const std::string& c : row) md += " " + markdown_cell(c) + " |";
    md += "\n";
  }
  if (!t.notes.empty()) md += "\n";
  for (const std::string& note : t.notes) md += note + "\n\n";
  md += "CSV: `" + t.id + ".csv`\n";
  return md;
}

std::filesystem::path write_csv(const std::filesystem::path& dir, const Table& t) {
  std::string text;
  auto add = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size(); ++i) text += (i ? "," : "") + csv_cell(row[i]);
    text += "\n";
  };
  add(t.csv_header);
  for (const auto& row : t.csv_rows) add(row);
  const std::filesystem::path path = dir / (t.id + ".csv");
  write_file(path, text);
  return path;
}

void write_markdown(const std::filesystem::path& file, const std::string& title,
                    const std::vector<std::string>& intro,
                    const std::vector<ReportSection>& sections) {
  std::string md = "# " + title + "\n\n";
  for (const std::string& p : intro) md += p + "\n\n";
  for (const ReportSection& s : sections) {
    md += "## " + s.heading + "\n\n";
    for (const std::string& p : s.paragraphs) md += p + "\n\n";
    for (const Table& t : s.tables) md += markdown_table(t) + "\n";
    for (const auto& image : s.images)
      md += "![" + image.stem().string() + "](" + image.generic_string() + ")\n\n";
  }
  write_file(file, md);
}

}  // namespace pinhole::reproduce
