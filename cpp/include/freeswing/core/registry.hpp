#pragma once
// The one registry shape of the plugins (planners, controllers, robot formats): a table of entries
// found by name, listed in registration order, to which a plugin or a test adds at run time (an
// entry of a name already there replaces it). Each registry keeps its own public functions and
// messages; this holds the table they share.
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "freeswing/core/error.hpp"

namespace freeswing {

// "a, b, c": the known names in a registry's "unknown …" message.
inline std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// A plugin's entry: what it is (its spec, with a `name`) and how to make one.
template <class Spec, class Product>
struct RegistryEntry {
  Spec spec;
  std::function<std::unique_ptr<Product>()> make;
};

// The entry itself, refused (InputError "register_<kind>: a <kind> needs a name and a factory")
// when it has either missing: what register_planner / register_controller check.
template <class Spec, class Product>
RegistryEntry<Spec, Product> named_with_factory(RegistryEntry<Spec, Product> e, const std::string& kind) {
  if (e.spec.name.empty() || !e.make)
    throw InputError("register_" + kind + ": a " + kind + " needs a name and a factory");
  return e;
}

// The name an entry is registered by: entry.spec.name, or entry.name for an entry that is its own
// spec (RobotFormat).
template <class Entry>
auto registry_name(const Entry& e) -> decltype((e.spec.name)) {
  return e.spec.name;
}
template <class Entry>
auto registry_name(const Entry& e) -> decltype((e.name)) {
  return e.name;
}

template <class Entry>
class Registry {
 public:
  explicit Registry(std::vector<Entry> builtin) : entries_(std::move(builtin)) {}

  const std::vector<Entry>& entries() const { return entries_; }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const Entry& e : entries_) out.push_back(registry_name(e));
    return out;
  }

  // The entry of that name, or nullptr.
  const Entry* find(const std::string& name) const {
    for (const Entry& e : entries_)
      if (registry_name(e) == name) return &e;
    return nullptr;
  }

  // The entry of that name; otherwise throws `Error(unknown(join_names(names())))`, so each
  // registry words its own message.
  template <class Error, class Message>
  const Entry& get(const std::string& name, Message unknown) const {
    if (const Entry* e = find(name)) return *e;
    throw Error(unknown(join_names(names())));
  }

  // Replaces the entry of the same name, or appends. Not thread-safe: add before any stage runs.
  void add(Entry e) {
    for (Entry& old : entries_)
      if (registry_name(old) == registry_name(e)) {
        old = std::move(e);
        return;
      }
    entries_.push_back(std::move(e));
  }

 private:
  std::vector<Entry> entries_;
};

}  // namespace freeswing
