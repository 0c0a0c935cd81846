// The plugins' one registry table (core/registry.hpp): an entry of a name already there replaces
// it in place, a new one is listed after the others, the unknown-name message lists every name in
// order, and an entry without a name or a factory is refused naming the registry's kind.
#include <gtest/gtest.h>

#include "freeswing/core/error.hpp"
#include "freeswing/core/registry.hpp"
#include "test_helpers.hpp"

using namespace freeswing;

namespace {
struct ToySpec {
  std::string name;
  int version = 0;
};
struct Toy {
  int version = 0;
};
using ToyEntry = RegistryEntry<ToySpec, Toy>;
ToyEntry toy(const std::string& name, int version) {
  return {{name, version}, [version] { return std::make_unique<Toy>(Toy{version}); }};
}
}  // namespace

TEST(Registry, ReplacesByNameAppendsNewAndListsKnownNamesInOrder) {
  Registry<ToyEntry> r({toy("a", 1), toy("b", 1)});
  r.add(toy("c", 1));
  r.add(toy("a", 2));
  EXPECT_EQ(r.names(), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(r.find("a")->make()->version, 2);
  EXPECT_EQ(r.find("z"), nullptr);
  const std::string m = test::input_error_message([&] {
    r.get<InputError>("z", [](const std::string& known) { return "toy: unknown 'z' (known: " + known + ")"; });
  });
  EXPECT_EQ(m, "toy: unknown 'z' (known: a, b, c)");
  EXPECT_EQ(test::input_error_message([] { named_with_factory(ToyEntry{{"", 0}, nullptr}, "toy"); }),
            "register_toy: a toy needs a name and a factory");
  EXPECT_EQ(test::input_error_message([] { named_with_factory(ToyEntry{{"x", 0}, nullptr}, "toy"); }),
            "register_toy: a toy needs a name and a factory");
}
