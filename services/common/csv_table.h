// The CSV files the clients read back (trajectory files, spingrasp-evaluate --csv): '#' comment lines,
// a header, rows of its width. Every error names the file and the line.
#pragma once

#include <istream>
#include <string>
#include <utility>
#include <vector>

namespace spingrasp::services {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::pair<int, std::vector<std::string>>> rows;  // (line number, fields)
  std::vector<std::string> comments;                           // without the leading '#'
  int header_line = 0;
};

/// "<name>:<line>: ", the prefix of every message about a line.
std::string Where(const std::string& name, int line);

/// Comment lines (#) anywhere, then a header, then rows of its width; blank lines skipped; fields in
/// double quotes may hold commas and "" for a quote. Throws std::invalid_argument naming the line
/// for an unterminated quote or a row of another width, "<name>: no header line" for an empty file.
CsvTable ReadCsvTable(std::istream& in, const std::string& name);

/// The index of `column`; throws std::invalid_argument naming the header line if it is missing.
int Column(const CsvTable& table, const std::string& column, const std::string& name);
bool HasColumn(const CsvTable& table, const std::string& column);

/// The field as a finite number; throws std::invalid_argument "<name>:<line>: column C is 'F', not a
/// finite number".
double ParseNumber(const std::string& field, const std::string& column, const std::string& name, int line_no);

}  // namespace spingrasp::services
