#pragma once
// Model files: XML documents compiled into immutable parameter structs.
//
// A ModelDocument is a parsed file plus the overrides given on the command line (`--set
// PATH=VALUE`, PATH = root.element[.element...].attribute, an element may carry a 0-based index
// among its same-named siblings: `arena.box[3].x`). A ModelReader walks one document for a
// loader, records every problem it meets instead of stopping at the first, and at finish() also
// reports every element or attribute that no loader asked for (a misspelt name is an error, not
// silently ignored). Messages are "file:line: <element> ...: value: rule" and tests pin them.
#include <tinyxml2.h>

#include <filesystem>
#include <initializer_list>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace habanero::core {

/// An admissible interval for a number, with its description for error messages.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity()}; }
  static Range between(double a, double b) { return {a, b}; }
  static Range at_least(double a) { return {a, std::numeric_limits<double>::infinity()}; }
  bool contains(double v) const;
  /// "must be > 0", "must be in [0, 1]", ...
  std::string describe() const;

  /// The values a real robot, floor or solver plausibly has, inside the admissible interval: a
  /// value outside [usual_lo, usual_hi] is accepted with a warning (possible but unusual).
  double usual_lo = -std::numeric_limits<double>::infinity();
  double usual_hi = std::numeric_limits<double>::infinity();
  Range usual(double a, double b) const {
    Range r = *this;
    r.usual_lo = a;
    r.usual_hi = b;
    return r;
  }
  bool is_usual(double v) const { return v >= usual_lo && v <= usual_hi; }
  /// "usually in [a, b]"
  std::string describe_usual() const;
};

/// Parses a decimal number strictly (the whole string, finite); nullopt otherwise.
std::optional<double> parse_number(std::string_view text);
/// Parses "a,b,..." (items split at commas, each by parse_number). On an item that is not a
/// number: nullopt, and the item in *bad when given.
std::optional<std::vector<double>> parse_number_list(std::string_view text,
                                                     std::string* bad = nullptr);

/// Largest model file read, bytes: the shipped ones are a few kB.
inline constexpr std::uintmax_t kMaxModelFileBytes = 16u * 1024 * 1024;

class ModelDocument {
 public:
  /// Reads and parses `path`; throws ModelError "path:line: XML error: ..." on broken XML, and
  /// "path: ..." on a path that is not a regular file or is larger than kMaxModelFileBytes.
  static ModelDocument load_file(const std::filesystem::path& path);
  /// Parses `text` as if it were the file `name` (tests, embedded defaults).
  static ModelDocument parse(std::string_view text, std::string name);

  const std::string& file() const { return file_; }
  /// Warnings of the loaders that read this document: values that are possible but unusual
  /// ("file:line: ... usually in [a, b]"), in the order found; shared by copies.
  const std::vector<std::string>& warnings() const { return *warnings_; }
  void add_warning(std::string warning) const;
  std::string root_name() const;
  const tinyxml2::XMLElement* root() const { return doc_->RootElement(); }

  /// Applies `path=value` if the path's first segment names this document's root element;
  /// returns false otherwise. Throws UsageError if an element on the path does not exist.
  /// A missing final attribute is created: the loader then accepts it or reports it unknown.
  bool apply_override(std::string_view path, std::string_view value);
  /// The text of the attribute `path` (as in apply_override) names; nullopt if the path's root
  /// is not this document's or its element exists without that attribute. Throws UsageError
  /// if an element on the path does not exist (the message starts with `what`).
  std::optional<std::string> value_at(std::string_view path, std::string_view what = "--set") const;
  /// The document as XML text, comments kept: what a derived model file (a pseudo-reality)
  /// writes.
  std::string text() const;
  /// True if `attribute` of `element` was set by an override (used to word error messages).
  std::optional<std::string> override_of(const tinyxml2::XMLElement* element,
                                         std::string_view attribute) const;

  /// Elements and attributes in document order, comments and layout dropped: what the model
  /// means, for hashing a resolved model.
  std::string canonical() const;

 private:
  /// The element `path` leads to (all its segments but the last) and the attribute's name;
  /// element nullptr if the root is not this document's. Throws UsageError as apply_override.
  std::pair<tinyxml2::XMLElement*, std::string> resolve(std::string_view path,
                                                         std::string_view what) const;
  std::shared_ptr<tinyxml2::XMLDocument> doc_;
  std::string file_;
  std::shared_ptr<std::vector<std::string>> warnings_ =
      std::make_shared<std::vector<std::string>>();
  struct Override {
    const tinyxml2::XMLElement* element;
    std::string attribute;
    std::string path;
  };
  std::vector<Override> overrides_;
};

class ModelReader;

/// One element of a document being read. Accessors record a problem in the reader and return
/// a harmless fallback when a value is missing or invalid, so a loader runs to the end and
/// every problem of a file is reported at once.
class ModelNode {
 public:
  ModelNode(ModelReader* reader, const tinyxml2::XMLElement* element)
      : reader_(reader), element_(element) {}

  bool valid() const { return element_ != nullptr; }
  int line() const;
  std::string name() const;

  /// Required number in `range`.
  double number(const char* attribute, const Range& range = Range::any()) const;
  /// Optional number in `range`, `fallback` when absent.
  double number(const char* attribute, double fallback, const Range& range) const;
  /// Required integer in [lo, hi].
  int integer(const char* attribute, int lo, int hi) const;
  int integer(const char* attribute, int fallback, int lo, int hi) const;
  std::string text(const char* attribute) const;
  std::string text(const char* attribute, std::string fallback) const;
  /// One of `options`; `fallback` when absent (pass nullopt to make it required).
  std::string choice(const char* attribute, std::initializer_list<std::string_view> options,
                     std::optional<std::string> fallback = std::nullopt) const;
  /// The same with options known at run time (a registry's keys).
  std::string choice(const char* attribute, const std::vector<std::string>& options,
                     std::optional<std::string> fallback = std::nullopt) const;
  bool flag(const char* attribute, bool fallback) const;
  bool has(const char* attribute) const;

  /// Exactly one child `name` (a problem if missing or repeated; an invalid node is returned
  /// when missing).
  ModelNode child(const char* name) const;
  /// At most one child `name`.
  std::optional<ModelNode> optional_child(const char* name) const;
  std::vector<ModelNode> children(const char* name) const;

  /// Records a problem located at this element.
  void error(const std::string& message) const;
  /// Records a problem about one attribute of this element, quoting its value.
  void attribute_error(const char* attribute, const std::string& rule) const;
  /// Records a warning about one attribute of this element, quoting its value.
  void attribute_warning(const char* attribute, const std::string& note) const;

 private:
  const char* raw(const char* attribute, bool required) const;
  ModelReader* reader_;
  const tinyxml2::XMLElement* element_;
};

class ModelReader {
 public:
  explicit ModelReader(const ModelDocument& document) : document_(document) {}

  /// The root element, which must be called `name`.
  ModelNode root(const char* name);
  void error(const tinyxml2::XMLElement* at, const std::string& message);
  /// Records a warning (kept in the document's warnings() when finish() finds no problem).
  void warning(const tinyxml2::XMLElement* at, const std::string& message);
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// Reports elements and attributes no loader asked for, then throws ModelError listing every
  /// problem if there is any.
  void finish();
  const std::vector<std::string>& problems() const { return problems_; }
  const ModelDocument& document() const { return document_; }

 private:
  friend class ModelNode;
  void report_unknown(const tinyxml2::XMLElement* element);
  const ModelDocument& document_;
  std::set<const tinyxml2::XMLElement*> seen_elements_;
  std::set<const tinyxml2::XMLElement*> duplicates_;
  std::set<std::pair<const tinyxml2::XMLElement*, std::string>> seen_attributes_;
  std::vector<std::string> problems_;
  std::vector<std::string> warnings_;
};

}  // namespace habanero::core
