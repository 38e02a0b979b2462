#include "scene/scene_changes.hpp"

#include "core/error.hpp"
#include "core/strict_number.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>

namespace caldera {
namespace {

// A key's value: a scalar, or a list of scalars (vectors, effects, table points).
struct Leaf {
  std::string key;
  std::vector<std::string> items;
  bool list = false;
  std::string text() const {
    if (!list) return items.front();
    std::string s = "[";
    for (std::size_t k = 0; k < items.size(); ++k) s += (k ? ", " : "") + items[k];
    return s + "]";
  }
};

void flatten(const YAML::Node& n, const std::string& key, std::vector<Leaf>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string name = kv.first.Scalar();
      flatten(kv.second, key.empty() ? name : key + "." + name, out);
    }
  } else if (n.IsSequence()) {
    bool scalars = true;
    for (const auto& item : n) scalars &= item.IsScalar();
    if (scalars) {
      Leaf leaf{key, {}, true};
      for (const auto& item : n) leaf.items.push_back(item.Scalar());
      if (key == "effects") std::sort(leaf.items.begin(), leaf.items.end());  // a set
      out.push_back(leaf);
    } else {
      for (std::size_t k = 0; k < n.size(); ++k) flatten(n[k], key + "[" + std::to_string(k) + "]", out);
    }
  } else {
    out.push_back(Leaf{key, {n.IsScalar() ? n.Scalar() : "null"}, false});
  }
}

std::vector<Leaf> leaves(const std::string& text, const char* which) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(std::string(which) + " is not YAML: " + e.what());
  }
  std::vector<Leaf> out;
  if (doc.IsMap()) flatten(doc, "", out);
  return out;
}

bool sameItem(const std::string& a, const std::string& b) {
  if (a == b) return true;
  const auto x = strictNumber(a), y = strictNumber(b);
  return x && y && *x == *y;
}

bool same(const Leaf& a, const Leaf& b) {
  if (a.list != b.list || a.items.size() != b.items.size()) return false;
  for (std::size_t k = 0; k < a.items.size(); ++k)
    if (!sameItem(a.items[k], b.items[k])) return false;
  return true;
}

bool under(const std::string& key, const std::string& section) {
  return key == section || key.rfind(section + ".", 0) == 0 || key.rfind(section + "[", 0) == 0;
}

// Why the saved state forbids a change of this key; empty when it allows it.
std::string refusal(const std::string& key) {
  if (under(key, "dimension")) return "the saved particles are of the checkpoint's dimension";
  if (under(key, "domain.lower") || under(key, "domain.upper") || under(key, "domain.dx"))
    return "the saved particles and their affine velocities belong to the saved domain and grid";
  if (under(key, "kernel")) return "each particle's affine velocity was formed with the saved kernel";
  if (under(key, "effects")) return "the checkpoint holds the fields of the saved effects, no more and no fewer";
  if (under(key, "materials"))
    return "each saved particle's deformation, stress and plastic state belong to its material as saved";
  if (under(key, "bodies") || under(key, "seed"))
    return "the bodies were seeded once (with the seed); the checkpoint holds their particles";
  if (under(key, "heat.integrator") || under(key, "heat.transfer"))
    return "the checkpoint holds the temperature history of the saved heat integrator and transfer";
  if (under(key, "boundaries.cells")) return "the wall planes would move across saved particles";
  return "";
}

}  // namespace

std::vector<SceneChange> sceneChanges(const std::string& saved, const std::string& current) {
  const std::vector<Leaf> before = leaves(saved, "the checkpoint's scene"), after = leaves(current, "the scene");
  std::map<std::string, const Leaf*> old;
  for (const Leaf& l : before) old[l.key] = &l;
  const std::string absent = "(not given)";
  std::vector<SceneChange> changes;
  for (const Leaf& l : after) {
    const auto it = old.find(l.key);
    if (it == old.end()) {
      changes.push_back({l.key, absent, l.text(), refusal(l.key)});
      continue;
    }
    if (!same(*it->second, l)) changes.push_back({l.key, it->second->text(), l.text(), refusal(l.key)});
    old.erase(it);
  }
  for (const Leaf& l : before)  // removed keys, in the saved order
    if (old.count(l.key)) changes.push_back({l.key, l.text(), absent, refusal(l.key)});
  return changes;
}

}  // namespace caldera
