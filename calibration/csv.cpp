#include "calibration/csv.h"

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/model.h"
#include "core/random.h"

namespace habanero::calibration {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string> split(std::string_view line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.emplace_back(trim(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string column_name(const ColumnSpec& spec, const ColumnSpec::Unit& unit) {
  return unit.suffix.empty() ? std::string(spec.quantity)
                             : std::string(spec.quantity) + "_" + std::string(unit.suffix);
}

std::string accepted_names(const ColumnSpec& spec) {
  std::string out;
  for (const auto& u : spec.units) out += (out.empty() ? "" : ", ") + column_name(spec, u);
  return out;
}

}  // namespace

void ProblemList::throw_if_any() const {
  if (problems_.empty()) return;
  constexpr std::size_t kShown = 25;
  std::string message;
  for (std::size_t i = 0; i < problems_.size() && i < kShown; ++i) {
    message += (message.empty() ? "" : "\n") + problems_[i];
  }
  if (problems_.size() > kShown) {
    message += "\n... and " + std::to_string(problems_.size() - kShown) + " more problems";
  }
  throw core::ModelError(message);
}

CsvTable parse_csv(std::string_view text, std::string name) {
  CsvTable table;
  table.file = std::move(name);
  table.content_hash = core::fnv1a64(text);
  ProblemList problems;
  int line_number = 0;
  // A UTF-8 byte order mark, which spreadsheets write first, is not part of the header.
  std::size_t start = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  while (start < text.size()) {
    // Lines end in LF, CR LF or a lone CR (old Mac spreadsheets).
    const auto end = text.find_first_of("\r\n", start);
    const auto line = text.substr(start, end == std::string_view::npos ? end : end - start);
    start = end == std::string_view::npos ? text.size()
            : text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n' ? end + 2
                                                                                 : end + 1;
    ++line_number;
    const auto content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    if (content.find('\0') != std::string_view::npos) {
      problems.add(table.at(line_number) + "NUL byte: not a text file");
      continue;
    }
    if (content.find('"') != std::string_view::npos) {
      problems.add(table.at(line_number) +
                   "quoted fields are not supported (fields cannot contain commas)");
      continue;
    }
    auto cells = split(content);
    if (table.header_line == 0) {
      table.header_line = line_number;
      table.header = std::move(cells);
      continue;
    }
    if (cells.size() != table.header.size()) {
      problems.add(table.at(line_number) + "expected " + std::to_string(table.header.size()) +
                   " fields (as the header at line " + std::to_string(table.header_line) +
                   "), got " + std::to_string(cells.size()));
      continue;
    }
    table.rows.push_back({line_number, std::move(cells)});
  }
  table.last_line = line_number;
  if (table.header_line == 0) {
    problems.add(table.at(std::max(line_number, 1)) + "empty file: no header row");
  } else if (table.rows.empty() && problems.empty()) {
    problems.add(table.at(std::max(line_number, 1)) + "no data rows after the header at line " +
                 std::to_string(table.header_line));
  }
  problems.throw_if_any();
  return table;
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::UsageError(path.string() + ": cannot open data file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_csv(buffer.str(), path.string());
}

std::string documented_name(const ColumnSpec& spec) {
  return column_name(spec, spec.units.front());
}

std::vector<ColumnMatch> match_columns(const CsvTable& table, std::span<const ColumnSpec> specs,
                                       ProblemList& problems) {
  std::vector<ColumnMatch> matches(specs.size());
  const std::string here = table.at(table.header_line);
  for (int c = 0; c < static_cast<int>(table.header.size()); ++c) {
    const std::string& name = table.header[c];
    bool known = false;
    for (std::size_t s = 0; s < specs.size() && !known; ++s) {
      const ColumnSpec& spec = specs[s];
      const std::string quantity(spec.quantity);
      for (int u = 0; u < static_cast<int>(spec.units.size()); ++u) {
        const auto& unit = spec.units[u];
        if (name != column_name(spec, unit)) continue;
        known = true;
        if (matches[s].present()) {
          problems.add(here + "column '" + name + "' repeats the " + quantity +
                       " already given by column '" + table.header[matches[s].index] + "'");
        } else {
          matches[s] = {c, unit.to_si, u};
        }
        break;
      }
      if (known) break;
      // The quantity is recognisable but its unit is missing or unknown: say which units work.
      const bool bare = name == quantity;
      const bool other_unit = name.size() > quantity.size() + 1 &&
                              name.compare(0, quantity.size() + 1, quantity + "_") == 0;
      if (bare || other_unit) {
        known = true;
        if (bare) {
          problems.add(here + "column '" + name +
                       "' has no unit (accepted: " + accepted_names(spec) + ")");
        } else {
          problems.add(here + "column '" + name + "': unknown unit '" +
                       name.substr(quantity.size() + 1) + "' for " + quantity +
                       " (accepted: " + accepted_names(spec) + ")");
        }
      }
    }
    if (!known) {
      std::string all;
      for (const auto& spec : specs) all += (all.empty() ? "" : ", ") + documented_name(spec);
      problems.add(here + "unknown column '" + name + "' (known: " + all + ")");
    }
  }
  for (std::size_t s = 0; s < specs.size(); ++s) {
    if (specs[s].required && !matches[s].present()) {
      problems.add(here + "missing column '" + documented_name(specs[s]) + "'");
    }
  }
  return matches;
}

std::optional<double> cell_number(const CsvTable& table, const CsvRow& row,
                                  const ColumnMatch& column, ProblemList& problems,
                                  bool allow_empty) {
  const std::string& text = row.cells[column.index];
  const std::string& name = table.header[column.index];
  if (text.empty()) {
    if (!allow_empty) problems.add(table.at(row.line) + "column '" + name + "' is empty");
    return std::nullopt;
  }
  const auto value = core::parse_number(text);
  if (!value) {
    problems.add(table.at(row.line) + "column '" + name + "': '" + text +
                 "' is not a finite number");
    return std::nullopt;
  }
  return *value * column.to_si;
}

std::optional<std::string> cell_label(const CsvTable& table, const CsvRow& row,
                                      const ColumnMatch& column, ProblemList& problems) {
  const std::string& text = row.cells[column.index];
  if (text.empty()) {
    problems.add(table.at(row.line) + "column '" + table.header[column.index] + "' is empty");
    return std::nullopt;
  }
  return text;
}

}  // namespace habanero::calibration
