// The scene's keys in one table: each row gives a key's type, SI unit, default and allowed range.
// The reader (scene.cpp) takes every default and range it checks from its row, describe() its
// units, and docs/scene.md documents the same rows (unit/scene_docs fails when a documented type,
// unit, default or range differs from the row).
//
// Key notation, as in docs/scene.md's table headers:
//   seed                      a top-level key
//   time.cfl                  key `cfl` of the map `time`
//   materials[].density       key `density` of every item of the list `materials`
//   boundaries.<wall>.type    <wall>: any wall map of `boundaries` (`default`, `x_lower` ... `z_upper`)
//   materials[].tables.<parameter>.value
//                             <parameter>: any parameter a table may give (`mu`, `conductivity`, ...)
//
// Defaults: where the resolved scene (scene.hpp) has a member for a key, that member's initialiser
// is the default, and the row quotes it (the table is built from a default-constructed Scene). A
// default is so written once, in the struct every user of a scene reads (the Simulation, the tests
// that build scenes in code), and the reader gets the very double the initialiser holds. A key
// without such a member (friction_law) has its default written in its row; a default that depends
// on other keys (boundaries.cells on the kernel) is said in words, and the reader computes it.
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "scene/scene.hpp"
#include "scene/yaml_check.hpp"

namespace caldera {

// The name tables of the enums scene.hpp gives none (names.cpp; in enum order, like the others).
const std::vector<std::string>& kernelNames();  // linear, quadratic, cubic
const char* kernelName(KernelOrder k);
const char* frictionLawName(FrictionLaw l);
const std::vector<std::string>& wallTypeNames();
const char* wallTypeName(WallType t);
// The domain's faces, in the order of Scene::walls: x_lower, x_upper, y_lower, y_upper, z_lower, z_upper.
const std::vector<std::string>& wallNames();

}  // namespace caldera

namespace caldera::schema {

using yamlcheck::Field;
using yamlcheck::Names;
using yamlcheck::Range;

enum class Type { Number, Integer, Flag, Text, Choice, Vector, Numbers, Choices, Map, Maps };
// As docs/scene.md's type column writes it: "number", "true/false", "list of maps", ...
const char* typeName(Type t);

enum class Default {
  Required,  // the scene must give it
  Value,     // absent: the row's value
  InWords,   // absent: a rule the row says in words (the reader computes it from other keys)
  None,      // absent: not set (an optional parameter, an optional section)
};

struct Key {
  std::string path;  // in the notation above
  Type type = Type::Number;
  std::string unit;  // SI; "" for none
  Default def = Default::None;
  double value = 0;   // Value of a number, integer or flag: the default
  std::string text;   // Value: the default as docs/scene.md writes it; InWords: the rule
  std::optional<Range> range;  // numbers: the allowed interval (none: any, or said in words)
  Names choices;      // Choice, Choices: the allowed names
  Names shapes;       // bodies[] keys: the shapes that take the key (empty: all)
  std::size_t min_items = 0;  // lists: at least this many
};

// Standard gravity, along -y: gravity's default with the gravity effect.
inline constexpr double kStandardGravity = 9.81;  // m/s^2
// A lattice body's particles per cell when not given: 2 per axis.
inline int defaultParticlesPerCell(int dimension) { return 1 << dimension; }
// Heat solves every this many mechanics steps when neither heat.every nor heat.dt is given. The
// Scene keeps 0 (not given); Simulation::kDefaultHeatEvery is the value it runs with, and
// unit/scene_docs checks that the two agree (sim/ is above scene/, so it cannot be read here).
inline constexpr int kDefaultHeatEvery = 10;

const std::vector<Key>& keys();  // every row, in the order messages list a section's keys
// The row of a key in the notation above ("time.cfl", "boundaries.<wall>.type"); a path that is
// no row is a programming error (std::logic_error).
const Key& row(const std::string& path);
// The row a field of a scene file falls under ("materials[2].density", "boundaries.x_lower.type").
const Key& rowOf(const std::string& fieldPath);
const std::string& unit(const std::string& path);
// The keys of a section ("" the top level, "time", "materials[]", "boundaries.<wall>"), in table
// order; for "bodies[]" those of `shape` only when it is given. requiredKeys: the Required ones.
Names keysOf(const std::string& section, const std::string& shape = "");
Names requiredKeys(const std::string& section);

// Reading a field of a scene file by its row: the row's range and allowed names, and for a Value
// row its default when absent (a Required row: absent is an error). The `...Or` forms are for
// InWords and None rows and for walls, which inherit from `default`: absent gives the fallback.
// Each checks that the row has the type read (else std::logic_error).
double number(const Field& f);
double numberOr(const Field& f, double fallback);
double requiredNumber(const Field& f);  // an InWords row that is required here (bodies' temperature with heat)
std::optional<double> maybeNumber(const Field& f);
int integer(const Field& f);
int integerOr(const Field& f, int fallback);
bool flag(const Field& f);
std::string text(const Field& f);
std::string choice(const Field& f);
std::string choiceOr(const Field& f, const std::string& fallback);
std::string requiredChoice(const Field& f);
std::vector<double> vector(const Field& f, std::size_t n);
std::vector<double> numbers(const Field& f);
std::vector<double> numbers(const Field& f, const Range& r);  // a table's values: their parameter's range
std::vector<Field> items(const Field& f);  // a list of maps or names, at least min_items long

}  // namespace caldera::schema
