// A decimal number written as scene files write them: [+-]digits[.digits][e[+-]digits], finite,
// the whole text (spaces around allowed). strtod alone takes "1.5abc" as 1.5 (stopping early),
// and "inf", "nan" and hex floats too.
#pragma once
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

namespace caldera {

inline std::optional<double> strictNumber(const std::string& text) {
  std::size_t b = text.find_first_not_of(" \t\r"), e = text.find_last_not_of(" \t\r");
  if (b == std::string::npos) return std::nullopt;
  const std::string s = text.substr(b, e - b + 1);
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t start = i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
    return i - start;
  };
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t mantissa = digits();
  if (i < s.size() && s[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return std::nullopt;
  }
  if (i != s.size()) return std::nullopt;
  const double v = std::strtod(s.c_str(), nullptr);
  if (!std::isfinite(v)) return std::nullopt;  // 1e999 overflows
  return v;
}

// Whether a table cell was meant as a number (it starts like one): such a cell that is not a
// strict number is a mistake, not a header.
inline bool looksNumeric(const std::string& text) {
  const std::size_t b = text.find_first_not_of(" \t\r");
  if (b == std::string::npos) return false;
  const char c = text[b];
  return std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.';
}

}  // namespace caldera
