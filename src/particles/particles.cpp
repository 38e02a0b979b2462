#include "particles/particles.hpp"

namespace caldera {

namespace {
std::string holds(const Field& f) {
  return std::to_string(f.components) + " " + kindName(f.kind) + " component(s)";
}
}  // namespace

void throwFieldMisread(const Field& field, const char* as) {
  throw std::logic_error("particle field " + field.name + " (" + holds(field) + ") read as " + as);
}

void throwFieldRedefined(const Field& field, int components, FieldKind kind) {
  throw std::logic_error("particle field " + field.name + " added with " + std::to_string(components) + " " +
                         kindName(kind) + " component(s), but it holds " + holds(field));
}

}  // namespace caldera
