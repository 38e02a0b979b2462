// Particle storage, structure of arrays. Every attribute is a named Field of doubles with a fixed
// number of components; effects add the fields they need (temperature, plastic strain, ...), so a
// scene that does not enable an effect carries none of its fields. Migration, sorting, output and
// checkpoints treat all fields alike.
#pragma once
#include "core/types.hpp"

#include <Eigen/StdVector>
#include <stdexcept>
#include <string>
#include <vector>

namespace caldera {

enum class FieldKind { Real, Integer };  // Integer fields hold exact integers (ids, material index)
inline const char* kindName(FieldKind k) { return k == FieldKind::Integer ? "integer" : "real"; }

struct Field {
  std::string name;
  int components;
  FieldKind kind;
  std::string unit;  // SI unit written to output, "1" for dimensionless
  // Aligned so that Eigen's fixed-size vectorisable types (Matrix2d, Vector2d) can view the storage.
  std::vector<double, Eigen::aligned_allocator<double>> values;
};

using FieldId = int;

template <int D>
class Particles {
 public:
  // The state every scene has.
  FieldId id, material, mass, volume0, x, v;

  Particles() {
    id = add("id", 1, FieldKind::Integer, "1");
    material = add("material", 1, FieldKind::Integer, "1");
    mass = add("mass", 1, FieldKind::Real, D == 2 ? "kg/m" : "kg");  // 2D: per metre of depth
    volume0 = add("volume0", 1, FieldKind::Real, D == 2 ? "m^2" : "m^3");
    x = add("position", D, FieldKind::Real, "m");
    v = add("velocity", D, FieldKind::Real, "m/s");
  }

  // Adds a field (zero-initialised for the existing particles); returns its handle. A name already
  // held is the same field only with the same components and kind: two effects that meant different
  // things by one name are a bug, and throw std::logic_error.
  FieldId add(const std::string& name, int components, FieldKind kind, const std::string& unit) {
    if (const FieldId f = find(name); f >= 0) {
      if (fields_[f].components != components || fields_[f].kind != kind)
        throw std::logic_error("particle field " + name + " added with " + std::to_string(components) + " " +
                               kindName(kind) + " component(s), but it holds " +
                               std::to_string(fields_[f].components) + " " + kindName(fields_[f].kind));
      return f;
    }
    fields_.push_back({name, components, kind, unit, {}});
    fields_.back().values.assign(size_ * components, 0.0);
    return static_cast<FieldId>(fields_.size() - 1);
  }

  FieldId find(const std::string& name) const {
    for (std::size_t f = 0; f < fields_.size(); ++f)
      if (fields_[f].name == name) return static_cast<FieldId>(f);
    return -1;
  }
  bool has(const std::string& name) const { return find(name) >= 0; }

  std::size_t size() const { return size_; }
  void resize(std::size_t n) {
    size_ = n;
    for (auto& f : fields_) f.values.resize(n * f.components, 0.0);
  }

  // Typed view of a field: T is double, Vec<D> or Mat<D>, matching the component count.
  template <class T> T* as(FieldId f) { return reinterpret_cast<T*>(fields_[f].values.data()); }
  template <class T> const T* as(FieldId f) const {
    return reinterpret_cast<const T*>(fields_[f].values.data());
  }
  double* data(FieldId f) { return fields_[f].values.data(); }
  const double* data(FieldId f) const { return fields_[f].values.data(); }

  std::vector<Field>& fields() { return fields_; }
  const std::vector<Field>& fields() const { return fields_; }
  const Field& field(FieldId f) const { return fields_[f]; }

  // Doubles per particle over all fields (the memory the particles cost).
  int doublesPerParticle() const {
    int n = 0;
    for (const auto& f : fields_) n += f.components;
    return n;
  }

  // Keeps the particles for which keep[p] is true, preserving order.
  void compact(const std::vector<char>& keep) {
    for (auto& f : fields_) {
      std::size_t out = 0;
      for (std::size_t p = 0; p < size_; ++p)
        if (keep[p]) {
          for (int c = 0; c < f.components; ++c)
            f.values[out * f.components + c] = f.values[p * f.components + c];
          ++out;
        }
      f.values.resize(out * f.components);
    }
    std::size_t n = 0;
    for (char k : keep) n += k ? 1 : 0;
    size_ = n;
  }

  // Reorders all fields: new particle q is old particle order[q].
  void permute(const std::vector<std::size_t>& order) {
    std::vector<double, Eigen::aligned_allocator<double>> tmp;
    for (auto& f : fields_) {
      tmp.resize(order.size() * f.components);
      for (std::size_t q = 0; q < order.size(); ++q)
        for (int c = 0; c < f.components; ++c)
          tmp[q * f.components + c] = f.values[order[q] * f.components + c];
      f.values.swap(tmp);
    }
    size_ = order.size();
  }

  // Appends particles packed field after field, in the order of fields() (see pack()).
  void append(const double* packed, std::size_t n) {
    const std::size_t old = size_;
    resize(old + n);
    for (auto& f : fields_) {
      std::copy(packed, packed + n * f.components, f.values.begin() + old * f.components);
      packed += n * f.components;
    }
  }
  // Packs the listed particles field after field into out (appending).
  void pack(const std::vector<std::size_t>& which, std::vector<double>& out) const {
    for (const auto& f : fields_)
      for (std::size_t p : which)
        for (int c = 0; c < f.components; ++c) out.push_back(f.values[p * f.components + c]);
  }

 private:
  std::vector<Field> fields_;
  std::size_t size_ = 0;
};

}  // namespace caldera
