// Numbers as the scene's messages and its description print them: the stream's default form
// (6 significant digits), and a point as [x, y, z].
#pragma once
#include <sstream>
#include <string>
#include <vector>

namespace caldera {

inline std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

inline std::string fmt(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt(v[i]);
  return out + "]";
}

}  // namespace caldera
