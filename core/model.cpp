#include "core/model.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/format.h"

namespace habanero::core {

bool Range::contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

namespace {
// A bound in a rule: whole numbers in full ("1000000", not "1e+06"), others to 6 digits.
std::string bound(double v) {
  if (std::abs(v) < 1e15 && v == std::floor(v)) return format_number(v, 16);
  return format_number(v, 6);
}
}  // namespace

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return "must be in " + std::string(lo_open ? "(" : "[") + bound(lo) + ", " +
           bound(hi) + (hi_open ? ")" : "]");
  }
  if (has_lo) return std::string(lo_open ? "must be > " : "must be >= ") + bound(lo);
  if (has_hi) return std::string(hi_open ? "must be < " : "must be <= ") + bound(hi);
  return "must be a finite number";
}

std::string Range::describe_usual() const {
  return "usually in [" + bound(usual_lo) + ", " + bound(usual_hi) + "]";
}

std::optional<double> parse_number(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::optional<std::vector<double>> parse_number_list(std::string_view text, std::string* bad) {
  std::vector<double> out;
  while (true) {
    const auto comma = text.find(',');
    const auto item = text.substr(0, comma);
    const auto v = parse_number(item);
    if (!v) {
      if (bad != nullptr) *bad = std::string(item);
      return std::nullopt;
    }
    out.push_back(*v);
    if (comma == std::string_view::npos) return out;
    text.remove_prefix(comma + 1);
  }
}

// ---------------------------------------------------------------------------------------------
// ModelDocument

ModelDocument ModelDocument::load_file(const std::filesystem::path& path) {
  // A device or FIFO (/dev/zero) would be read until memory runs out, a folder not at all.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw ModelError(path.string() + ": no such model file");
  if (!std::filesystem::is_regular_file(status)) {
    throw ModelError(path.string() + ": not a regular file (" +
                     (std::filesystem::is_directory(status)       ? "a folder"
                      : std::filesystem::is_character_file(status) ? "a character device"
                      : std::filesystem::is_fifo(status)           ? "a FIFO"
                                                                   : "a special file") +
                     "): a model file must be a regular file");
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxModelFileBytes) {
    throw ModelError(path.string() + ": " + std::to_string(size) +
                     " bytes: a model file must not exceed " +
                     std::to_string(kMaxModelFileBytes / (1024 * 1024)) + " MB");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path.string() + ": cannot open model file");
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxModelFileBytes) {  // grew while being read
      throw ModelError(path.string() + ": a model file must not exceed " +
                       std::to_string(kMaxModelFileBytes / (1024 * 1024)) + " MB");
    }
  }
  return parse(text, path.string());
}

namespace {
// tinyxml2's error, in words ("XML_ERROR_MISMATCHED_ELEMENT ErrorID=14 ..." says little).
std::string xml_error_words(const tinyxml2::XMLDocument& doc) {
  std::string detail = doc.ErrorStr() ? doc.ErrorStr() : "";
  // tinyxml2 appends "XMLElement name=run" or similar: the element it was reading.
  std::string element;
  if (const auto at = detail.find("name="); at != std::string::npos) {
    element = detail.substr(at + 5);
    if (const auto end = element.find_first_of(" \t\n"); end != std::string::npos) {
      element.resize(end);
    }
  }
  const std::string in = element.empty() ? "" : " <" + element + ">";
  switch (doc.ErrorID()) {
    case tinyxml2::XML_ERROR_MISMATCHED_ELEMENT:
      return "element" + in + " is not closed, or closed by an end tag of another name";
    case tinyxml2::XML_ERROR_PARSING_ELEMENT:
      return "malformed element" + in + " (a tag not closed by '>', or an end tag missing)";
    case tinyxml2::XML_ERROR_PARSING_ATTRIBUTE:
      return "malformed attribute" + in + " (expected name=\"value\", quotes closed)";
    case tinyxml2::XML_ERROR_PARSING_TEXT: return "malformed text" + in;
    case tinyxml2::XML_ERROR_PARSING_CDATA: return "malformed CDATA section";
    case tinyxml2::XML_ERROR_PARSING_COMMENT: return "unclosed comment (expected '-->')";
    case tinyxml2::XML_ERROR_PARSING_DECLARATION: return "malformed <?xml ...?> declaration";
    case tinyxml2::XML_ERROR_PARSING_UNKNOWN: return "malformed <!...> section";
    case tinyxml2::XML_ERROR_EMPTY_DOCUMENT: return "the file is empty (no XML element)";
    case tinyxml2::XML_ELEMENT_DEPTH_EXCEEDED: return "elements nested too deep";
    default: return "not well-formed XML";
  }
}
}  // namespace

ModelDocument ModelDocument::parse(std::string_view text, std::string name) {
  ModelDocument d;
  d.file_ = std::move(name);
  d.doc_ = std::make_shared<tinyxml2::XMLDocument>();
  const auto rc = d.doc_->Parse(text.data(), text.size());
  if (rc != tinyxml2::XML_SUCCESS) {
    throw ModelError(d.file_ + ":" + std::to_string(std::max(1, d.doc_->ErrorLineNum())) +
                     ": broken XML: " + xml_error_words(*d.doc_));
  }
  if (d.doc_->RootElement() == nullptr) {
    throw ModelError(d.file_ + ":1: broken XML: no root element");
  }
  if (const auto* second = d.doc_->RootElement()->NextSiblingElement()) {
    throw ModelError(d.file_ + ":" + std::to_string(second->GetLineNum()) +
                     ": broken XML: a second root element <" + second->Name() + "> after <" +
                     d.doc_->RootElement()->Name() + "> (line " +
                     std::to_string(d.doc_->RootElement()->GetLineNum()) +
                     "): a model file has exactly one");
  }
  return d;
}

void ModelDocument::add_warning(std::string warning) const {
  warnings_->push_back(std::move(warning));
}

std::string ModelDocument::root_name() const { return doc_->RootElement()->Name(); }

std::pair<tinyxml2::XMLElement*, std::string> ModelDocument::resolve(std::string_view path,
                                                                    std::string_view what) const {
  const std::string flag = std::string(what) + " " + std::string(path);
  std::vector<std::string> segments;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    segments.emplace_back(path.substr(start, dot == std::string_view::npos ? dot : dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  if (segments.size() < 2 || segments.front() != root_name()) return {nullptr, ""};
  tinyxml2::XMLElement* element = doc_->RootElement();
  std::string walked = segments.front();
  for (std::size_t i = 1; i + 1 < segments.size(); ++i) {
    std::string name = segments[i];
    int index = 0;
    if (const auto bracket = name.find('['); bracket != std::string::npos) {
      const auto close = name.find(']', bracket);
      const auto parsed = parse_number(std::string_view(name).substr(
          bracket + 1, close == std::string::npos ? std::string::npos : close - bracket - 1));
      if (close != name.size() - 1 || !parsed || *parsed < 0 || *parsed != std::floor(*parsed)) {
        throw UsageError(flag + ": bad element index in '" + name + "'");
      }
      index = static_cast<int>(*parsed);
      name = name.substr(0, bracket);
    }
    tinyxml2::XMLElement* next = element->FirstChildElement(name.c_str());
    for (int k = 0; k < index && next; ++k) next = next->NextSiblingElement(name.c_str());
    if (next == nullptr) {
      std::string known;
      for (auto* c = element->FirstChildElement(); c; c = c->NextSiblingElement()) {
        known += std::string(known.empty() ? "" : ", ") + c->Name();
      }
      throw UsageError(flag + ": unknown path: <" + walked + "> in " + file_ +
                       " has no element '" + segments[i] + "'" +
                       (known.empty() ? "" : " (it has: " + known + ")"));
    }
    element = next;
    walked += "." + segments[i];
  }
  const std::string& attribute = segments.back();
  if (attribute.empty()) throw UsageError(flag + ": empty attribute name");
  return {element, attribute};
}

bool ModelDocument::apply_override(std::string_view path, std::string_view value) {
  const auto [element, attribute] = resolve(path, "--set");
  if (element == nullptr) return false;
  element->SetAttribute(attribute.c_str(), std::string(value).c_str());
  overrides_.push_back({element, attribute, std::string(path)});
  return true;
}

std::optional<std::string> ModelDocument::value_at(std::string_view path,
                                                   std::string_view what) const {
  const auto [element, attribute] = resolve(path, what);
  if (element == nullptr) return std::nullopt;
  const char* v = element->Attribute(attribute.c_str());
  if (v == nullptr) return std::nullopt;
  return std::string(v);
}

std::string ModelDocument::text() const {
  tinyxml2::XMLPrinter printer;
  doc_->Print(&printer);
  return std::string(printer.CStr(), static_cast<std::size_t>(std::max(0, printer.CStrSize() - 1)));
}

std::optional<std::string> ModelDocument::override_of(const tinyxml2::XMLElement* element,
                                                      std::string_view attribute) const {
  for (const auto& o : overrides_) {
    if (o.element == element && o.attribute == attribute) return o.path;
  }
  return std::nullopt;
}

namespace {
void canonical_element(const tinyxml2::XMLElement* e, std::string& out) {
  out += '<';
  out += e->Name();
  for (auto* a = e->FirstAttribute(); a; a = a->Next()) {
    out += ' ';
    out += a->Name();
    out += "=\"";
    out += a->Value();
    out += '"';
  }
  out += '>';
  for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) canonical_element(c, out);
  out += "</";
  out += e->Name();
  out += '>';
}
}  // namespace

std::string ModelDocument::canonical() const {
  std::string out;
  canonical_element(doc_->RootElement(), out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// ModelNode

int ModelNode::line() const { return element_ ? element_->GetLineNum() : 0; }
std::string ModelNode::name() const { return element_ ? element_->Name() : ""; }

void ModelNode::error(const std::string& message) const { reader_->error(element_, message); }

void ModelNode::attribute_error(const char* attribute, const std::string& rule) const {
  if (!element_) return;
  const char* v = element_->Attribute(attribute);
  std::string msg = "<" + name() + "> attribute '" + attribute + "' = '" + printable(v ? v : "") + "'";
  if (auto o = reader_->document().override_of(element_, attribute)) {
    msg += " (from --set " + *o + ")";
  }
  error(msg + ": " + rule);
}

void ModelNode::attribute_warning(const char* attribute, const std::string& note) const {
  if (!element_) return;
  const char* v = element_->Attribute(attribute);
  std::string msg = "<" + name() + "> attribute '" + attribute + "' = '" + printable(v ? v : "") + "'";
  if (auto o = reader_->document().override_of(element_, attribute)) {
    msg += " (from --set " + *o + ")";
  }
  reader_->warning(element_, msg + ": " + note);
}

bool ModelNode::has(const char* attribute) const {
  return element_ && element_->Attribute(attribute) != nullptr;
}

const char* ModelNode::raw(const char* attribute, bool required) const {
  if (!element_) return nullptr;
  reader_->seen_attributes_.emplace(element_, attribute);
  const char* v = element_->Attribute(attribute);
  if (!v && required) error("<" + name() + "> is missing required attribute '" + attribute + "'");
  return v;
}

double ModelNode::number(const char* attribute, const Range& range) const {
  const char* v = raw(attribute, true);
  if (!v) return std::isfinite(range.lo) ? range.lo : 0.0;
  const auto parsed = parse_number(v);
  if (!parsed) {
    attribute_error(attribute, "not a number");
    return std::isfinite(range.lo) ? range.lo : 0.0;
  }
  if (!range.contains(*parsed)) {
    attribute_error(attribute, range.describe());
  } else if (!range.is_usual(*parsed)) {
    attribute_warning(attribute, "possible but unusual: " + range.describe_usual());
  }
  return *parsed;
}

double ModelNode::number(const char* attribute, double fallback, const Range& range) const {
  if (!element_ || !element_->Attribute(attribute)) {
    raw(attribute, false);
    return fallback;
  }
  return number(attribute, range);
}

int ModelNode::integer(const char* attribute, int lo, int hi) const {
  const char* v = raw(attribute, true);
  if (!v) return lo;
  const auto parsed = parse_number(v);
  if (!parsed || *parsed != std::floor(*parsed)) {
    attribute_error(attribute, "not an integer");
    return lo;
  }
  if (*parsed < lo || *parsed > hi) {
    attribute_error(attribute, Range::between(lo, hi).describe());
    return lo;
  }
  return static_cast<int>(*parsed);
}

int ModelNode::integer(const char* attribute, int fallback, int lo, int hi) const {
  if (!element_ || !element_->Attribute(attribute)) {
    raw(attribute, false);
    return fallback;
  }
  return integer(attribute, lo, hi);
}

std::string ModelNode::text(const char* attribute) const {
  const char* v = raw(attribute, true);
  return v ? v : "";
}

std::string ModelNode::text(const char* attribute, std::string fallback) const {
  const char* v = raw(attribute, false);
  return v ? v : fallback;
}

std::string ModelNode::choice(const char* attribute,
                              std::initializer_list<std::string_view> options,
                              std::optional<std::string> fallback) const {
  return choice(attribute, std::vector<std::string>(options.begin(), options.end()),
                std::move(fallback));
}

std::string ModelNode::choice(const char* attribute, const std::vector<std::string>& options,
                              std::optional<std::string> fallback) const {
  const char* v = raw(attribute, !fallback.has_value());
  if (!v) return fallback.value_or(options.empty() ? "" : options.front());
  for (const auto& o : options) {
    if (o == v) return v;
  }
  std::string list;
  for (const auto& o : options) list += (list.empty() ? "" : ", ") + o;
  attribute_error(attribute, "must be one of: " + list);
  return options.empty() ? "" : options.front();
}

bool ModelNode::flag(const char* attribute, bool fallback) const {
  const char* v = raw(attribute, false);
  if (!v) return fallback;
  const std::string s = v;
  if (s == "true" || s == "on" || s == "1") return true;
  if (s == "false" || s == "off" || s == "0") return false;
  attribute_error(attribute, "must be true or false");
  return fallback;
}

ModelNode ModelNode::child(const char* name) const {
  if (!element_) return {reader_, nullptr};
  const auto* c = element_->FirstChildElement(name);
  if (!c) {
    error("<" + this->name() + "> is missing required element <" + name + ">");
    return {reader_, nullptr};
  }
  for (const auto* again = c->NextSiblingElement(name); again;
       again = again->NextSiblingElement(name)) {
    // Reported once; its attributes and children are not reported again as unknown.
    if (reader_->duplicates_.insert(again).second) {
      reader_->error(again, "<" + std::string(name) + "> may appear only once inside <" +
                                this->name() + "> (first at line " +
                                std::to_string(c->GetLineNum()) + ")");
    }
    reader_->seen_elements_.insert(again);
  }
  reader_->seen_elements_.insert(c);
  return {reader_, c};
}

std::optional<ModelNode> ModelNode::optional_child(const char* name) const {
  if (!element_ || !element_->FirstChildElement(name)) return std::nullopt;
  return child(name);
}

std::vector<ModelNode> ModelNode::children(const char* name) const {
  std::vector<ModelNode> out;
  if (!element_) return out;
  for (auto* c = element_->FirstChildElement(name); c; c = c->NextSiblingElement(name)) {
    reader_->seen_elements_.insert(c);
    out.emplace_back(reader_, c);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// ModelReader

ModelNode ModelReader::root(const char* name) {
  const auto* r = document_.root();
  seen_elements_.insert(r);
  if (std::string(r->Name()) != name) {
    error(r, "root element is <" + std::string(r->Name()) + ">, expected <" + name + ">");
  }
  return {this, r};
}

void ModelReader::error(const tinyxml2::XMLElement* at, const std::string& message) {
  const int line = at ? at->GetLineNum() : 0;
  problems_.push_back(document_.file() + ":" + std::to_string(line) + ": " + message);
}

void ModelReader::warning(const tinyxml2::XMLElement* at, const std::string& message) {
  const int line = at ? at->GetLineNum() : 0;
  warnings_.push_back(document_.file() + ":" + std::to_string(line) + ": " + message);
}

void ModelReader::report_unknown(const tinyxml2::XMLElement* element) {
  for (auto* a = element->FirstAttribute(); a; a = a->Next()) {
    if (!seen_attributes_.count({element, a->Name()})) {
      std::string msg = "<" + std::string(element->Name()) + "> has unknown attribute '" +
                        a->Name() + "'";
      if (auto o = document_.override_of(element, a->Name())) msg += " (from --set " + *o + ")";
      error(element, msg);
    }
  }
  for (auto* c = element->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (duplicates_.count(c)) continue;
    if (!seen_elements_.count(c)) {
      error(c, "unknown element <" + std::string(c->Name()) + "> inside <" + element->Name() +
                   ">");
    } else {
      report_unknown(c);
    }
  }
}

void ModelReader::finish() {
  if (seen_elements_.count(document_.root())) report_unknown(document_.root());
  if (problems_.empty()) {
    for (auto& w : warnings_) document_.add_warning(w);
    warnings_.clear();
    return;
  }
  std::string message;
  for (const auto& p : problems_) message += (message.empty() ? "" : "\n") + p;
  throw ModelError(message);
}

}  // namespace habanero::core
