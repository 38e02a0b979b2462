// A validated reader over yaml-cpp: every value is read through a Field that knows its file, line
// and key path, so each check is written once and every error says where and what is allowed.
#pragma once
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace caldera::yamlcheck {

using Names = std::vector<std::string>;

// The interval a number must lie in; text() is how messages (and docs) say it: "> 0", "in [0, 0.5)".
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool contains(double v) const;
  std::string text() const;
};
Range anyNumber();
Range positive();                  // > 0
Range atLeast(double lo);          // >= lo
Range interval(double lo, double hi, bool lo_open, bool hi_open);

std::string join(const Names& names, const char* sep = ", ");
// The candidate a typo most likely meant, or "" when none is close.
std::string closest(const std::string& word, const Names& candidates);
// "file:line: path: what" as an InputError.
[[noreturn]] void fail(const std::string& file, int line, const std::string& path,
                       const std::string& what);

class Field {
 public:
  static Field root(const YAML::Node& doc, const std::string& file);

  bool present() const { return present_; }
  const std::string& path() const { return path_; }
  int line() const { return line_; }
  const std::string& file() const { return file_; }
  [[noreturn]] void fail(const std::string& what) const;

  // Maps. keys(): when present it must be a map with only these keys, none given twice.
  void keys(const Names& allowed) const;
  Field operator[](const std::string& key) const;  // absent child when missing
  bool has(const std::string& key) const { return (*this)[key].present(); }

  // Sequences: when present a list of at least min_count items; absent gives none.
  std::vector<Field> items(std::size_t min_count = 0) const;

  // Scalars. The forms without a fallback are required: absent is an error.
  double number(const Range& r = anyNumber()) const;
  double number(double fallback, const Range& r) const;
  std::optional<double> maybeNumber(const Range& r = anyNumber()) const;
  int integer(const Range& r) const;
  int integer(int fallback, const Range& r) const;
  bool flag(bool fallback) const;
  std::string text() const;  // non-empty
  std::string text(const std::string& fallback) const;
  // One of `allowed`; `listed` names the list in the message ("allowed", "defined materials").
  std::string choice(const Names& allowed, const char* listed = "allowed") const;
  std::string choice(const std::string& fallback, const Names& allowed) const;
  std::vector<double> vector(std::size_t n, const Range& r = anyNumber()) const;  // exactly n
  std::vector<double> numbers(std::size_t min_count, const Range& r = anyNumber()) const;

 private:
  Field(YAML::Node node, std::string path, std::string file, int line, bool present);
  [[noreturn]] void missing(const std::string& expected) const;
  std::string got() const;  // what was found, for "expected X, got Y"
  double toNumber() const;
  YAML::Node node_;
  std::string path_, file_;
  int line_ = 1;
  bool present_ = false;
};

}  // namespace caldera::yamlcheck
