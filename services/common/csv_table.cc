// CSV tables read back by the clients (csv_table.h).
#include "services/common/csv_table.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace spingrasp::services {

namespace {

// Splits one CSV line; fields in double quotes may hold commas and "" for a quote.
std::vector<std::string> SplitCsv(const std::string& line, const std::string& name, int line_no) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  if (quoted) throw std::invalid_argument(Where(name, line_no) + "unterminated quoted field");
  return out;
}

}  // namespace

std::string Where(const std::string& name, int line) { return name + ":" + std::to_string(line) + ": "; }

double ParseNumber(const std::string& field, const std::string& column, const std::string& name, int line_no) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  while (end && (*end == ' ' || *end == '\t')) ++end;
  if (field.empty() || end == begin || *end != '\0' || !std::isfinite(v)) {
    throw std::invalid_argument(Where(name, line_no) + "column " + column + " is '" + field +
                                "', not a finite number");
  }
  return v;
}

CsvTable ReadCsvTable(std::istream& in, const std::string& name) {
  CsvTable t;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line[0] == '#') {
      t.comments.push_back(line.substr(1));
      continue;
    }
    std::vector<std::string> fields = SplitCsv(line, name, line_no);
    if (t.header.empty()) {
      t.header = std::move(fields);
      t.header_line = line_no;
      continue;
    }
    if (fields.size() != t.header.size()) {
      throw std::invalid_argument(Where(name, line_no) + std::to_string(fields.size()) + " fields, the header (line " +
                                  std::to_string(t.header_line) + ") has " + std::to_string(t.header.size()));
    }
    t.rows.emplace_back(line_no, std::move(fields));
  }
  if (in.bad()) throw std::invalid_argument(name + ": read error");
  if (t.header.empty()) throw std::invalid_argument(name + ": no header line (an empty file?)");
  return t;
}

int Column(const CsvTable& t, const std::string& column, const std::string& name) {
  const auto it = std::find(t.header.begin(), t.header.end(), column);
  if (it == t.header.end()) {
    throw std::invalid_argument(Where(name, t.header_line) + "no column '" + column + "' in the header");
  }
  return static_cast<int>(it - t.header.begin());
}

bool HasColumn(const CsvTable& t, const std::string& column) {
  return std::find(t.header.begin(), t.header.end(), column) != t.header.end();
}

}  // namespace spingrasp::services
