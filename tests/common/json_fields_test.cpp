// Tests common/json_fields.h: the located accessors every input format reads its fields with.
// The pointers they build are checked against nlohmann's own RFC 6901 parser (json_pointer),
// which shares no code with json_pointer_child: a location must lead back to the value.
#include "common/json_fields.h"

#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace tstsim {
namespace {

using nlohmann::json;

// The InputError `f` throws (where, detail); fails the test when it throws none.
template <class F>
std::pair<std::string, std::string> error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return {e.where(), e.detail()};
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

TEST(JsonPointer, EscapesTildeAndSlashPerRfc6901) {
  EXPECT_EQ(json_pointer_token("plain"), "plain");
  EXPECT_EQ(json_pointer_token("a/b"), "a~1b");
  EXPECT_EQ(json_pointer_token("a~b"), "a~0b");
  // A key "~1" is a tilde and a one, not an escaped slash; and "/" must not be escaped twice
  // ("~1" then "~01"), as replacing "/" before "~" would.
  EXPECT_EQ(json_pointer_token("~1"), "~01");
  EXPECT_EQ(json_pointer_token("/~"), "~1~0");
  EXPECT_EQ(json_pointer_token(""), "");
}

TEST(JsonPointer, ChildLeadsBackToTheMember) {
  // Keys with every character RFC 6901 treats specially: the pointer built for each, parsed by
  // nlohmann's json_pointer, must reach that member's value.
  const json doc = {{"a/b", 1}, {"c~d", 2}, {"~1", 3}, {"/", {{"~", 4}}}, {"", 5}, {"x y", 6}};
  for (const auto& [key, value] : doc.items()) {
    const std::string p = json_pointer_child("", key);
    EXPECT_EQ(doc.at(json::json_pointer(p)), value) << key << " -> " << p;
  }
  const std::string nested = json_pointer_child(json_pointer_child("", "/"), "~");
  EXPECT_EQ(nested, "/~1/~0");
  EXPECT_EQ(doc.at(json::json_pointer(nested)), 4);
  EXPECT_EQ(json_pointer_child("f.json#/list", std::size_t{3}), "f.json#/list/3");
}

TEST(OnlyKeys, UnknownKeyIsLocatedAtItsEscapedPointer) {
  const json obj = {{"name", "x"}, {"weird/key~", 1}};
  const auto [where, what] = error_of([&] {
    only_keys(obj, "s.json#/fleet/0", {"name", "type", "operator"});
  });
  EXPECT_EQ(where, "s.json#/fleet/0/weird~1key~0");
  EXPECT_EQ(what, "unknown key \"weird/key~\" (expected one of: name, type, operator)");
  EXPECT_NO_THROW(only_keys(obj, "s.json#", {"name", "weird/key~"}));
  EXPECT_NO_THROW(only_keys(json::object(), "s.json#", {}));
}

TEST(OnlyKeys, WorksOnOrderedJson) {
  const nlohmann::ordered_json obj = {{"b", 1}, {"a/", 2}};
  const auto [where, what] = error_of([&] { only_keys(obj, "study.json#", {"b"}); });
  EXPECT_EQ(where, "study.json#/a~1");
  EXPECT_EQ(what, "unknown key \"a/\" (expected one of: b)");
  EXPECT_EQ(string_at(nlohmann::ordered_json("t"), "w"), "t");
}

TEST(RequireKey, MissingKeyIsLocatedAtTheObject) {
  const json obj = {{"name", "x"}};
  EXPECT_EQ(require_key(obj, "name", "w"), "x");
  EXPECT_EQ(error_of([&] { (void)require_key(obj, "kind", "f#/nodes/2"); }),
            (std::pair<std::string, std::string>{"f#/nodes/2", "missing key \"kind\""}));
  EXPECT_EQ(error_of([&] { (void)require_key(obj, "kind", "f#", "physics or table"); }).second,
            "missing key \"kind\" (physics or table)");
  EXPECT_EQ(present_key(obj, "name"), &obj["name"]);
  EXPECT_EQ(present_key(json{{"n", nullptr}}, "n"), nullptr);
  EXPECT_EQ(present_key(obj, "absent"), nullptr);
}

TEST(TypedGetters, WrongTypeSaysExpectedAndGot) {
  EXPECT_EQ(error_of([] { (void)string_at(json(3), "w"); }).second,
            "expected a string, got a number");
  EXPECT_EQ(error_of([] { (void)number_at(json("3"), "w"); }).second,
            "expected a number, got a string");
  EXPECT_EQ(error_of([] { (void)bool_at(json::array(), "w"); }).second,
            "expected true or false, got an array");
  EXPECT_EQ(error_of([] { (void)object_at(json(nullptr), "w", "a platform object"); }).second,
            "expected a platform object, got null");
  EXPECT_EQ(error_of([] { (void)array_at(json::object(), "w"); }).second,
            "expected an array, got an object");
  EXPECT_EQ(error_of([] { (void)string_at(json(true), "w", "a place name"); }).second,
            "expected a place name, got a boolean");
  EXPECT_EQ(error_of([] { (void)string_at(json(3), "f#/a"); }).first, "f#/a");
  EXPECT_EQ(string_at(json("s"), "w"), "s");
  EXPECT_EQ(number_at(json(2.5), "w"), 2.5);
  EXPECT_EQ(number_at(json(-4), "w"), -4.0);
  EXPECT_TRUE(bool_at(json(true), "w"));
}

TEST(TypedGetters, NumberIsFinite) {
  EXPECT_EQ(
      error_of([] { (void)number_at(json(std::numeric_limits<double>::infinity()), "w"); }).first,
      "w");
  EXPECT_THROW((void)number_at(json(std::numeric_limits<double>::quiet_NaN()), "w"), InputError);
}

TEST(TypedGetters, IntegerWithinBounds) {
  EXPECT_EQ(integer_at(json(7), "w", 0, 10), 7);
  EXPECT_EQ(integer_at(json(0), "w", 0, 10), 0);
  EXPECT_EQ(integer_at(json(10), "w", 0, 10), 10);
  EXPECT_EQ(error_of([] { (void)integer_at(json(11), "w", 0, 10, "a node id"); }).second,
            "expected a node id in [0, 10], got 11");
  EXPECT_EQ(error_of([] { (void)integer_at(json(-1), "w", 0, 10); }).second,
            "expected an integer in [0, 10], got -1");
  EXPECT_EQ(error_of([] { (void)integer_at(json(1.5), "w", 0, 10); }).second,
            "expected an integer in [0, 10], got 1.5");
  EXPECT_EQ(error_of([] { (void)integer_at(json("1"), "w", 0, 10); }).second,
            "expected an integer in [0, 10], got a string");
  // An unsigned value above int64's range is out of range, not wrapped to a negative number.
  EXPECT_EQ(error_of([] {
              (void)integer_at(json(std::numeric_limits<std::uint64_t>::max()), "w", -10, 10);
            }).second,
            "expected an integer in [-10, 10], got 18446744073709551615");
  EXPECT_THROW((void)integer_at(json(std::numeric_limits<std::uint64_t>::max()), "w", 0,
                                std::numeric_limits<std::int64_t>::max()),
               InputError);
}

TEST(NumberInRange, BoundsAndWording) {
  EXPECT_EQ(number_in_range(json(0.5), "w", 0, 1, "(probability)"), 0.5);
  EXPECT_EQ(number_in_range(json(1), "w", 0, 1, "(probability)"), 1.0);
  EXPECT_EQ(error_of([] { (void)number_in_range(json(2), "w", 0, 1, "(probability)"); }).second,
            "expected a number in [0, 1] (probability), got 2");
  EXPECT_EQ(error_of([] { (void)number_in_range(json("x"), "w", 0, 1, "m"); }).second,
            "expected a number in [0, 1] m, got a string");
  EXPECT_EQ(error_of([] { (void)number_in_range(json(0), "w", 0, 1, "", true); }).second,
            "expected a number in (0, 1], got 0");
  EXPECT_EQ(integer_in_range(json(1e3), "w", 1, 5000, "iterations"), 1000u);
  EXPECT_EQ(error_of([] { (void)integer_in_range(json(true), "w", 1, 5, ""); }).second,
            "expected a whole number in [1, 5], got a boolean");
}

}  // namespace
}  // namespace tstsim
