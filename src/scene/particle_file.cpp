#include "scene/particle_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "scene/number_text.hpp"
#include "scene/schema.hpp"
#include "scene/yaml_check.hpp"

namespace caldera {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.push_back("");  // a trailing empty cell
  return cells;
}

}  // namespace

bool ParticleFile::has(const std::string& column) const {
  return std::find(columns.begin(), columns.end(), column) != columns.end();
}

std::vector<std::string> particleFileColumns(int dimension) {
  std::vector<std::string> c = {"x", "y"};
  if (dimension == 3) c.push_back("z");
  c.insert(c.end(), {"vx", "vy"});
  if (dimension == 3) c.push_back("vz");
  c.insert(c.end(), {"temperature", "mass", "volume"});
  return c;
}

ParticleFile readParticleFile(const std::string& path, int dimension, const std::vector<double>& lower,
                              const std::vector<double>& upper) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the particle file");
  const auto fail = [&](int line, const std::string& what) {
    throw InputError(path + ":" + std::to_string(line) + ": " + what);
  };
  const std::vector<std::string> allowed = particleFileColumns(dimension);
  const std::string allowedText = "allowed columns: " + yamlcheck::join(allowed);

  ParticleFile file;
  std::string line;
  if (!std::getline(in, line) || trim(line).empty())
    fail(1, "empty file; expected a header line naming the columns (" + allowedText + ")");
  file.columns = splitCsv(line);
  for (std::size_t c = 0; c < file.columns.size(); ++c) {
    const std::string& name = file.columns[c];
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      const std::string near = yamlcheck::closest(name, allowed);
      fail(1, "unknown column '" + name + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?") + "; " +
                  allowedText);
    }
    if (std::find(file.columns.begin(), file.columns.begin() + c, name) != file.columns.begin() + c)
      fail(1, "column '" + name + "' given twice");
  }
  const auto column = [&](const std::string& name) {
    return static_cast<int>(std::find(file.columns.begin(), file.columns.end(), name) - file.columns.begin());
  };
  const int n = static_cast<int>(file.columns.size());
  const char* axes[] = {"x", "y", "z"};
  const char* velocity[] = {"vx", "vy", "vz"};
  std::vector<int> xc(dimension), vc(dimension);
  int velocities = 0;
  for (int a = 0; a < dimension; ++a) {
    xc[a] = column(axes[a]);
    vc[a] = column(velocity[a]);
    if (xc[a] == n) fail(1, "missing column '" + std::string(axes[a]) + "'; " + allowedText);
    velocities += vc[a] < n;
  }
  if (velocities != 0 && velocities != dimension)
    fail(1, std::string("velocity columns come together: ") + (dimension == 2 ? "vx, vy" : "vx, vy, vz"));
  const int tc = column("temperature"), mc = column("mass"), Vc = column("volume");

  for (int lineNo = 2; std::getline(in, line); ++lineNo) {
    if (trim(line).empty()) continue;
    const std::vector<std::string> cells = splitCsv(line);
    if (static_cast<int>(cells.size()) != n)
      fail(lineNo, "expected " + std::to_string(n) + " values, found " + std::to_string(cells.size()));
    std::vector<double> row(n);
    for (int c = 0; c < n; ++c) {
      // A decimal number and nothing else: no nan, inf, hex or trailing characters.
      const std::string& s = cells[c];
      const char* begin = s.c_str() + (!s.empty() && s[0] == '+' ? 1 : 0);
      const char* end = s.c_str() + s.size();
      const auto [stop, ec] = std::from_chars(begin, end, row[c], std::chars_format::general);
      if (s.empty() || ec != std::errc() || stop != end || !std::isfinite(row[c]))
        fail(lineNo, "column " + file.columns[c] + ": '" + s + "' is not a finite decimal number");
    }
    const auto require = [&](int c, const yamlcheck::Range& range) {
      if (c < n && !range.contains(row[c]))
        fail(lineNo, "column " + file.columns[c] + ": must be " + range.text() + ", got " + cells[c]);
    };
    require(tc, *schema::row("bodies[].temperature").range);  // the range of a body's temperature
    require(mc, yamlcheck::positive());
    require(Vc, yamlcheck::positive());
    ParticleRow p;
    p.line = lineNo;
    bool inside = true;
    for (int a = 0; a < dimension; ++a) {
      p.x.push_back(row[xc[a]]);
      if (velocities) p.v.push_back(row[vc[a]]);
      inside = inside && row[xc[a]] >= lower[a] && row[xc[a]] <= upper[a];
    }
    if (!inside) {
      std::string at, box;
      for (int a = 0; a < dimension; ++a) {
        at += (a ? ", " : "") + fmt(p.x[a]);
        box += (a ? " x " : "") + std::string("[") + fmt(lower[a]) + ", " + fmt(upper[a]) + "]";
      }
      fail(lineNo, "particle at (" + at + ") is outside the domain " + box);
    }
    if (tc < n) p.temperature = row[tc];
    if (mc < n) p.mass = row[mc];
    if (Vc < n) p.volume = row[Vc];
    file.rows.push_back(std::move(p));
  }
  if (file.rows.empty()) fail(2, "no particles: the file has a header but no rows");
  return file;
}

}  // namespace caldera
