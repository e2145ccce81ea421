#include "core/format.h"
#include "apps/journal.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "core/error.h"
#include "core/model.h"
#include "core/random.h"

namespace habanero::app {

namespace {

constexpr std::string_view kHashPrefix = "# design.json fnv1a64 ";

// A line as a message can show it: at most 60 characters, anything unprintable as '?'.
std::string shown(std::string_view line) {
  std::string out;
  for (char c : line.substr(0, 60)) {
    out += (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) ? '?'
                                                                                         : c;
  }
  if (line.size() > 60) out += "...";
  return out;
}

bool is_hex16(std::string_view s) {
  if (s.size() != 16) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

template <typename T>
bool parse_integer(std::string_view s, T& v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

std::string content_hash(std::string_view bytes) {
  return core::hex64(core::fnv1a64(bytes));
}

std::string journal_preamble(const std::string& design_hash) {
  return std::string(kHashPrefix) + design_hash + "\n" + kJournalHeader + "\n";
}

std::string journal_row(int config_id, std::uint64_t instance_seed, double cost) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%d,%llu,%.17g\n", config_id,
                static_cast<unsigned long long>(instance_seed), cost);
  return buf;
}

Journal parse_journal(std::string_view text, const std::string& name) {
  Journal j;
  std::map<std::pair<int, std::uint64_t>, int> seen;  // evaluation -> its line
  std::size_t at = 0;
  for (int n = 1; at < text.size(); ++n) {
    const std::size_t newline = text.find('\n', at);
    if (newline == std::string_view::npos) {
      // No newline: the process died writing this line. Drop it; its run is simulated again.
      j.dropped_line = n;
      break;
    }
    const std::string_view line = text.substr(at, newline - at);
    at = newline + 1;
    j.complete_bytes = at;
    const auto fail = [&](const std::string& what, const std::string& rule) {
      throw core::UsageError(name + ":" + std::to_string(n) + ": " + what + " (" + rule + ")");
    };
    if (const auto nul = line.find('\0'); nul != std::string_view::npos) {
      fail("NUL byte at column " + std::to_string(nul + 1),
           "a journal is text: the file was damaged");
    }
    if (n == 1) {
      if (!line.starts_with(kHashPrefix) || !is_hex16(line.substr(kHashPrefix.size()))) {
        fail("'" + shown(line) + "' is not a journal's first line",
             "expected '" + std::string(kHashPrefix) +
                 "<16 hex digits>', written when the design started");
      }
      j.design_hash = std::string(line.substr(kHashPrefix.size()));
      continue;
    }
    if (n == 2) {
      if (line != kJournalHeader) {
        fail("'" + shown(line) + "' is not the journal's header",
             "expected '" + std::string(kJournalHeader) + "'");
      }
      j.has_header = true;
      continue;
    }
    std::string_view field[3];
    std::size_t start = 0;
    int fields = 0;
    for (;; ++fields) {
      const std::size_t comma = line.find(',', start);
      if (fields < 3) {
        field[fields] = line.substr(start, comma == std::string_view::npos ? comma : comma - start);
      }
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    ++fields;
    if (line.empty()) fail("empty line", "every row is config_id,instance_seed,cost");
    if (fields != 3) {
      fail("'" + shown(line) + "' has " + std::to_string(fields) + " field" +
               (fields == 1 ? "" : "s"),
           "every row is config_id,instance_seed,cost");
    }
    JournalRow r;
    r.line = n;
    if (!parse_integer(field[0], r.config_id) || r.config_id < 1) {
      fail("configuration id '" + shown(field[0]) + "' is not a positive integer",
           "configuration ids start at 1");
    }
    if (!parse_integer(field[1], r.instance_seed)) {
      fail("instance seed '" + shown(field[1]) + "' is not an integer",
           "seeds are integers in 0 .. 18446744073709551615, written exactly");
    }
    const bool spaced = field[2].find_first_of(" \t+") != std::string_view::npos;
    const auto cost = spaced ? std::nullopt : core::parse_number(field[2]);
    if (!cost) {
      fail("cost '" + shown(field[2]) + "' is not a finite number",
           "a cost is a finite decimal number as %.17g writes it");
    }
    if (std::abs(*cost) > kJournalCostLimit) {
      fail("cost '" + shown(field[2]) + "' is out of range",
           "|cost| <= 1e15: no mission's cost comes near it");
    }
    r.cost = *cost;
    const auto [it, inserted] = seen.emplace(std::make_pair(r.config_id, r.instance_seed), n);
    if (!inserted) {
      fail("configuration " + std::to_string(r.config_id) + " on instance seed " +
               std::to_string(r.instance_seed) + " is logged twice (line " +
               std::to_string(it->second) + " too)",
           "each evaluation is logged once");
    }
    j.rows.push_back(r);
  }
  if (!j.has_header) {
    // The header lines cut short (or absent): nothing of the design is in the file yet, and the
    // preamble is written again.
    j.design_hash.clear();
    j.complete_bytes = 0;
  }
  return j;
}

}  // namespace habanero::app
