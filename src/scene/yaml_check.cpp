#include "scene/yaml_check.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/error.hpp"

namespace caldera::yamlcheck {

namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);  // bounds such as 2147483647 print whole
  s << v;
  return s.str();
}

// yaml-cpp marks are 0-based and -1 when unknown (e.g. an empty document).
int lineOf(const YAML::Node& n, int fallback) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : fallback;
}

// Optimal string alignment distance: a swapped pair of letters counts as one typo.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::string suggestion(const std::string& word, const Names& candidates) {
  const std::string near = closest(word, candidates);
  return near.empty() ? "" : "did you mean '" + near + "'? ";
}

}  // namespace

bool Range::contains(double v) const {
  return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

std::string Range::text() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return "in " + std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
  if (has_lo) return (lo_open ? "> " : ">= ") + num(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + num(hi);
  return "any number";
}

Range anyNumber() { return {}; }
Range positive() { return interval(0, std::numeric_limits<double>::infinity(), true, false); }
Range atLeast(double lo) { return interval(lo, std::numeric_limits<double>::infinity(), false, false); }
Range interval(double lo, double hi, bool lo_open, bool hi_open) {
  Range r;
  r.lo = lo;
  r.hi = hi;
  r.lo_open = lo_open;
  r.hi_open = hi_open;
  return r;
}

std::string join(const Names& names, const char* sep) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : sep) + n;
  return out;
}

std::string closest(const std::string& word, const Names& candidates) {
  std::string best;
  // Beyond a third of the word (at least 2 edits) it is no typo; one-letter words have none.
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (d < best_d && d < word.size()) best = c, best_d = d;
  }
  return best;
}

void fail(const std::string& file, int line, const std::string& path, const std::string& what) {
  throw InputError(file + ":" + std::to_string(line) + ": " + (path.empty() ? "" : path + ": ") + what);
}

Field::Field(YAML::Node node, std::string path, std::string file, int line, bool present)
    : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)), line_(line),
      present_(present) {}

Field Field::root(const YAML::Node& doc, const std::string& file) {
  return Field(doc, "", file, lineOf(doc, 1), true);
}

void Field::fail(const std::string& what) const { yamlcheck::fail(file_, line_, path_, what); }

void Field::missing(const std::string& expected) const {
  fail("missing; required: " + expected);
}

std::string Field::got() const {
  if (node_.IsMap()) return "got a map";
  if (node_.IsSequence()) return "got a list";
  if (node_.IsNull()) return "got nothing";
  return "got '" + node_.Scalar() + "'";
}

void Field::keys(const Names& allowed) const {
  if (!present_) return;
  if (!node_.IsMap()) fail("expected a map of keys (" + join(allowed) + "), " + got());
  std::map<std::string, int> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const int line = lineOf(it->first, line_);
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
    const std::string where = path_.empty() ? key : path_ + "." + key;
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      yamlcheck::fail(file_, line, where,
                      "unknown key; " + suggestion(key, allowed) + "allowed: " + join(allowed));
    if (seen.count(key))
      yamlcheck::fail(file_, line, where, "given twice (first at line " + std::to_string(seen[key]) + ")");
    seen[key] = line;
  }
}

Field Field::operator[](const std::string& key) const {
  const std::string where = path_.empty() ? key : path_ + "." + key;
  if (present_) {
    if (!node_.IsMap()) fail("expected a map, " + got());
    // The key's line, not the value's: an empty value or an alias is marked elsewhere.
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key)
        return Field(it->second, where, file_, lineOf(it->first, line_), true);
  }
  return Field(YAML::Node(), where, file_, line_, false);
}

std::vector<Field> Field::items(std::size_t min_count) const {
  std::vector<Field> out;
  if (!present_) {
    if (min_count > 0) missing("a list of at least " + std::to_string(min_count) + " items");
    return out;
  }
  if (!node_.IsSequence()) fail("expected a list, " + got());
  if (node_.size() < min_count)
    fail("expected a list of at least " + std::to_string(min_count) + " items, got " +
         std::to_string(node_.size()));
  for (std::size_t i = 0; i < node_.size(); ++i)
    out.push_back(Field(node_[i], path_ + "[" + std::to_string(i) + "]", file_, lineOf(node_[i], line_), true));
  return out;
}

double Field::toNumber() const {
  double v = 0;
  // A quoted scalar ("3") is text in YAML, not a number.
  if (!node_.IsScalar() || node_.Tag() == "!" || !YAML::convert<double>::decode(node_, v) ||
      !std::isfinite(v))
    fail("expected a number, " + got());
  return v;
}

double Field::number(const Range& r) const {
  if (!present_) missing("a number " + r.text());
  const double v = toNumber();
  if (!r.contains(v)) fail("must be " + r.text() + ", got " + node_.Scalar());
  return v;
}

double Field::number(double fallback, const Range& r) const { return present_ ? number(r) : fallback; }

std::optional<double> Field::maybeNumber(const Range& r) const {
  if (!present_) return std::nullopt;
  return number(r);
}

int Field::integer(const Range& r) const {
  if (!present_) missing("a whole number " + r.text());
  const double v = toNumber();
  if (v != std::floor(v)) fail("expected a whole number, " + got());
  if (!r.contains(v)) fail("must be " + r.text() + ", got " + node_.Scalar());
  if (std::fabs(v) > std::numeric_limits<int>::max()) fail("too large, got " + node_.Scalar());
  return static_cast<int>(v);
}

int Field::integer(int fallback, const Range& r) const {
  return present_ ? integer(r) : fallback;
}

bool Field::flag(bool fallback) const {
  if (!present_) return fallback;
  bool v = false;
  if (!node_.IsScalar() || node_.Tag() == "!" || !YAML::convert<bool>::decode(node_, v))
    fail("expected true or false, " + got());
  return v;
}

std::string Field::text() const {
  if (!present_) missing("a text");
  if (!node_.IsScalar() || node_.Scalar().empty()) fail("expected a text, " + got());
  return node_.Scalar();
}

std::string Field::text(const std::string& fallback) const { return present_ ? text() : fallback; }

std::string Field::choice(const Names& allowed, const char* listed) const {
  if (!present_) missing("one of " + join(allowed));
  if (!node_.IsScalar()) fail("expected one of " + join(allowed) + ", " + got());
  const std::string v = node_.Scalar();
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
    fail("'" + v + "' is not allowed; " + suggestion(v, allowed) + listed + ": " + join(allowed));
  return v;
}

std::string Field::choice(const std::string& fallback, const Names& allowed) const {
  return present_ ? choice(allowed) : fallback;
}

std::vector<double> Field::numbers(std::size_t min_count, const Range& r) const {
  std::vector<double> out;
  for (const Field& f : items(min_count)) out.push_back(f.number(r));
  return out;
}

std::vector<double> Field::vector(std::size_t n, const Range& r) const {
  if (!present_) missing("a list of " + std::to_string(n) + " numbers");
  if (!node_.IsSequence() || node_.size() != n)
    fail("expected a list of " + std::to_string(n) + " numbers (one per dimension), " +
         (node_.IsSequence() ? "got " + std::to_string(node_.size()) : got()));
  return numbers(n, r);
}

}  // namespace caldera::yamlcheck
