#include "app/lib/input_tables.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace graspcue::app {
namespace {

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  size_t pos = 0;
  for (;;) {
    const size_t c = line.find(',', pos);
    out.push_back(trim(line.substr(pos, c == std::string::npos ? std::string::npos : c - pos)));
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  return out;
}

// A field that is entirely a number.
enum class Number { kOk, kNotANumber, kNotFinite };
Number parse_number(const std::string& field, double* value) {
  const char* start = field.c_str();
  char* stop = nullptr;
  errno = 0;
  *value = std::strtod(start, &stop);
  if (stop == start || *stop != '\0') return Number::kNotANumber;
  if (!std::isfinite(*value) || errno == ERANGE) return Number::kNotFinite;
  return Number::kOk;
}

bool starts_with_number(const std::string& field) {
  const char* start = field.c_str();
  char* stop = nullptr;
  std::strtod(start, &stop);
  return stop != start;
}

// Calls header(where, fields) for a header line and row(where, fields) for every other non-blank
// line; `where` is "--input PATH:LINE: ".
template <class Header, class Row>
void for_each_line(const std::string& path, Header header, Row row) {
  const std::string text = read_file(path, "--input");
  size_t pos = 0;
  int line_no = 0;
  bool first = true;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (!line.empty()) {
      const std::string where = "--input " + path + ":" + std::to_string(line_no) + ": ";
      const std::vector<std::string> fields = split_commas(line);
      if (first && !starts_with_number(fields[0])) {
        header(where, fields);
      } else {
        row(where, fields, line);
      }
      first = false;
    }
    if (end == text.size()) break;
  }
}

}  // namespace

std::vector<double> read_angle_table(const std::string& path) {
  std::vector<double> angles;
  for_each_line(
      path, [](const std::string&, const std::vector<std::string>&) {},
      [&](const std::string& where, const std::vector<std::string>& fields,
          const std::string& line) {
        if (fields.size() > 1) {
          throw BadInput(where + "expected one angle per line, found several columns");
        }
        double v = 0;
        switch (parse_number(fields[0], &v)) {
          case Number::kNotANumber:
            throw BadInput(where + "not a number: '" + line + "'");
          case Number::kNotFinite:
            throw BadInput(where + "angle is not a finite number: '" + line + "'");
          case Number::kOk:
            break;
        }
        angles.push_back(v);
      });
  if (angles.empty()) throw BadInput("--input " + path + ": no angles in the file");
  return angles;
}

void read_strength_table(const std::string& path, std::vector<double>* strengths,
                         std::vector<bool>* correct) {
  for_each_line(
      path,
      [](const std::string& where, const std::vector<std::string>& fields) {
        if (fields.size() != 2) {
          throw BadInput(where + "expected the 2 columns strength,correct, found " +
                         std::to_string(fields.size()));
        }
      },
      [&](const std::string& where, const std::vector<std::string>& fields, const std::string&) {
        if (fields.size() != 2) {
          throw BadInput(where + "expected 2 columns (strength,correct), found " +
                         std::to_string(fields.size()));
        }
        double s = 0;
        switch (parse_number(fields[0], &s)) {
          case Number::kNotANumber:
            throw BadInput(where + "strength is not a number: '" + fields[0] + "'");
          case Number::kNotFinite:
            throw BadInput(where + "strength is not a finite number: '" + fields[0] + "'");
          case Number::kOk:
            break;
        }
        if (fields[1] != "0" && fields[1] != "1") {
          throw BadInput(where + "correct must be 0 or 1, got '" + fields[1] + "'");
        }
        strengths->push_back(s);
        correct->push_back(fields[1] == "1");
      });
  if (strengths->empty()) throw BadInput("--input " + path + ": no rows in the file");
}

}  // namespace graspcue::app
