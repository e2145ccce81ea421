#pragma once
// A design's journal, DIR/journal.csv: every completed evaluation, appended and flushed as it
// finishes, so that `design --resume DIR` replays them instead of simulating them again.
//
//   # design.json fnv1a64 0123456789abcdef      the hash of DIR/design.json's bytes
//   config_id,instance_seed,cost                 the header
//   17,14893072281008372131,1234.5678901234567   one row per completed evaluation
//
// A row is the configuration's id (the individual's for evopheromone, from 1), the instance
// seed (an exact 64-bit integer: a double would round it to another instance) and the cost
// (%.17g, so it reads back bit for bit), in completion order.
//
// Reading it back: a last line without its newline is what a crash in mid-write leaves; it is
// dropped (and simulated again). Any other damage is refused with its line: a line that is not
// three fields, a NUL byte, an id, seed or cost that does not parse, a cost that is not finite
// or beyond kJournalCostLimit, the same evaluation twice.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace habanero::app {

inline constexpr const char* kJournalHeader = "config_id,instance_seed,cost";
/// The largest cost magnitude a journal may hold: the missions' costs are sums of distances,
/// counts and times over a run, far below it, and the race adds costs up, which a huge value
/// would turn into an infinity.
inline constexpr double kJournalCostLimit = 1e15;

struct JournalRow {
  int line = 0;  ///< 1-based line of the file
  int config_id = 0;
  std::uint64_t instance_seed = 0;
  double cost = 0.0;
};

struct Journal {
  /// The design.json hash of line 1; empty when the file held no complete first line.
  std::string design_hash;
  std::vector<JournalRow> rows;
  /// Bytes of the complete lines; an incomplete last line lies beyond.
  std::size_t complete_bytes = 0;
  /// The 1-based line number of an incomplete last line that was dropped; 0 if none.
  int dropped_line = 0;
  /// Whether the header lines (1 and 2) are complete: if not, they are to be written again.
  bool has_header = false;
};

/// Parses a journal's bytes; `name` (the file's path) starts every message. Throws
/// core::UsageError "NAME:LINE: what (rule)" on damage other than an incomplete last line.
Journal parse_journal(std::string_view text, const std::string& name);

/// The first two lines of a new journal for a design.json of this hash.
std::string journal_preamble(const std::string& design_hash);
/// One row, with its newline.
std::string journal_row(int config_id, std::uint64_t instance_seed, double cost);
/// FNV-1a 64 of the bytes, 16 hex digits: what a journal's line 1 holds for its design.json.
std::string content_hash(std::string_view bytes);

}  // namespace habanero::app
