// schema::Entry::to, read_table and write_table: a key bound once to its struct member is
// read from and written to a resolved table, variants keep only their keys, and an entry
// without a binding, or bound to another struct, is a programming error.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "embank/core/schema.h"

namespace embank::schema {
namespace {

using nlohmann::json;

struct Point {
  double x = 1.0;
  std::string label = "p";
};

struct Shape {
  std::string kind = "circle";
  double radius = 0.5;
  double width = 2.0;
  Point centre;
  std::vector<Point> corners;
};

const Section& point_section() {
  static const Section k{.doc = "a point",
                         .entries = {real("x", 1.0, {}, "m", "x").to(&Point::x),
                                     text("label", "p", "label").to(&Point::label)}};
  return k;
}

const Section& shape_section() {
  static const Section k{
      .doc = "a shape",
      .entries = {choice("kind", "circle", {"circle", "square"}, "kind").to(&Shape::kind),
                  real("radius", 0.5, gt(0), "m", "radius").to(&Shape::radius),
                  real("width", 2.0, gt(0), "m", "width").to(&Shape::width),
                  table("centre", point_section(), "centre").to(&Shape::centre),
                  tables("corners", point_section(), 0, "corners").to(&Shape::corners)},
      .discriminator = "kind",
      .variants = {{.value = "circle", .doc = "", .keys = {{.key = "radius"}, {.key = "centre"}}},
                   {.value = "square",
                    .doc = "",
                    .keys = {{.key = "width"}, {.key = "centre"}, {.key = "corners"}}}}};
  return k;
}

TEST(SchemaBinding, ReadsTheKeysPresentAndKeepsTheOthers) {
  const Resolved r =
      validate_tree(json{{"kind", "square"},
                         {"width", 3.0},
                         {"corners", json::array({json{{"x", 4.0}}, json{{"label", "q"}}})}},
                    "test", shape_section());
  Shape s;
  s.radius = 7.0;  // excluded by the variant: absent from the tree, left as it is
  read_table(shape_section(), r.value, s);
  EXPECT_EQ(s.kind, "square");
  EXPECT_EQ(s.width, 3.0);
  EXPECT_EQ(s.radius, 7.0);
  EXPECT_EQ(s.centre.x, 1.0);  // an absent table resolves to its defaults
  ASSERT_EQ(s.corners.size(), 2u);
  EXPECT_EQ(s.corners[0].x, 4.0);
  EXPECT_EQ(s.corners[0].label, "p");
  EXPECT_EQ(s.corners[1].x, 1.0);
  EXPECT_EQ(s.corners[1].label, "q");
}

TEST(SchemaBinding, WritesTheDiscriminatorAndTheKeysOfItsVariant) {
  Shape s;
  s.radius = 0.25;
  s.corners = {Point{}};
  const json circle = write_table(shape_section(), s);
  EXPECT_EQ(circle,
            (json{{"kind", "circle"}, {"radius", 0.25}, {"centre", {{"x", 1.0}, {"label", "p"}}}}));
  s.kind = "square";
  const json square = write_table(shape_section(), s);
  EXPECT_FALSE(square.contains("radius"));
  EXPECT_EQ(square.at("width"), 2.0);
  EXPECT_EQ(square.at("corners").size(), 1u);
  // What is written reads back to the same struct.
  Shape back;
  read_table(shape_section(), validate_tree(square, "test", shape_section()).value, back);
  EXPECT_EQ(write_table(shape_section(), back), square);
}

TEST(SchemaBinding, UnboundOrMisboundKeysAreProgrammingErrors) {
  static const Section unbound{.doc = "", .entries = {real("x", 1.0, {}, "m", "x")}};
  Point p;
  EXPECT_THROW(read_table(unbound, json{{"x", 2.0}}, p), std::logic_error);
  EXPECT_THROW(write_table(unbound, p), std::logic_error);
  Shape s;  // point_section binds members of Point, not of Shape
  EXPECT_THROW(read_table(point_section(), json{{"x", 2.0}}, s), std::logic_error);
  EXPECT_THROW(write_table(point_section(), s), std::logic_error);
  // A table bound to a plain member, or a table array to a member that is not a vector.
  EXPECT_THROW(table("centre", point_section(), "").to(&Shape::radius), std::logic_error);
  EXPECT_THROW(tables("corners", point_section(), 0, "").to(&Shape::centre), std::logic_error);
}

}  // namespace
}  // namespace embank::schema
