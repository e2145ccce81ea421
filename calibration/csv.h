#pragma once
// Reading calibration data tables (CSV) with every problem located as "file:line: ...".
//
// The dialect is deliberately small, so that a file a user writes by hand or with a spreadsheet
// means one thing: fields separated by commas, no quoting (a field cannot contain a comma),
// surrounding blanks ignored, lines whose first non-blank character is '#' and blank lines
// skipped (comments, e.g. how a file was made). The first other line is the header; every
// quantity carries its unit in its column name ("time_s", "irradiance_W_m2"), so a table is
// self-describing and a wrong unit is an error, not a silent factor of 1000.
//
// Loaders collect problems instead of stopping at the first (a file with a broken column shows
// all of its bad lines at once), then throw core::ModelError listing them.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace habanero::calibration {

/// One data line of a table.
struct CsvRow {
  int line = 0;                    ///< 1-based line number in the file
  std::vector<std::string> cells;  ///< trimmed fields, one per header column
};

struct CsvTable {
  std::string file;                 ///< name used in messages (the path as given)
  int header_line = 0;              ///< line of the header, 0 if the file has none
  std::vector<std::string> header;  ///< column names, trimmed
  std::vector<CsvRow> rows;
  int last_line = 0;               ///< number of lines in the file
  std::uint64_t content_hash = 0;  ///< FNV-1a 64 of the file's bytes (provenance)

  /// "file:line: " prefix for a message.
  std::string at(int line) const { return file + ":" + std::to_string(line) + ": "; }
};

/// Collects located problems of one or more input files and throws them together.
class ProblemList {
 public:
  void add(std::string message) { problems_.push_back(std::move(message)); }
  bool empty() const { return problems_.empty(); }
  std::size_t size() const { return problems_.size(); }
  /// Throws core::ModelError listing every problem (the first 25, then a count) if any.
  void throw_if_any() const;

 private:
  std::vector<std::string> problems_;
};

/// Parses `text` as the table file `name`. Rows with the wrong number of fields, quoted fields
/// and an empty file are problems; throws core::ModelError listing them.
CsvTable parse_csv(std::string_view text, std::string name);
/// Reads and parses a file; throws core::UsageError if it cannot be read.
CsvTable read_csv(const std::filesystem::path& path);

/// One physical quantity a table may hold, with the units its column may be written in.
struct ColumnSpec {
  struct Unit {
    std::string_view suffix;  ///< column name is quantity + "_" + suffix ("" for a unitless column)
    double to_si;             ///< factor to the SI unit the loader works in
  };
  std::string_view quantity;  ///< e.g. "time"
  std::vector<Unit> units;    ///< accepted spellings; the first is the documented one
  bool required = true;
};

/// Where each requested quantity is in a table's header.
struct ColumnMatch {
  int index = -1;      ///< column number, -1 if absent
  double to_si = 1.0;  ///< factor of the unit it was written in
  int unit = -1;       ///< which of the spec's units it was written in
  bool present() const { return index >= 0; }
};

/// Matches a header against `specs`: unknown columns, a quantity without its unit or with an
/// unknown unit, duplicates and missing required columns are reported to `problems` (located
/// at the header line). Result i belongs to specs[i].
std::vector<ColumnMatch> match_columns(const CsvTable& table, std::span<const ColumnSpec> specs,
                                       ProblemList& problems);

/// A number from a cell: finite decimal (NaN, inf and text are problems), scaled to SI.
/// Empty cells are problems unless `allow_empty`, in which case nullopt is returned.
std::optional<double> cell_number(const CsvTable& table, const CsvRow& row,
                                  const ColumnMatch& column, ProblemList& problems,
                                  bool allow_empty = false);

/// A non-empty text cell (a spot or robot label).
std::optional<std::string> cell_label(const CsvTable& table, const CsvRow& row,
                                      const ColumnMatch& column, ProblemList& problems);

/// The column name a spec documents first ("time_s"), for messages.
std::string documented_name(const ColumnSpec& spec);

}  // namespace habanero::calibration
