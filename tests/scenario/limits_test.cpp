// Bounds of the scenario readers (SCHEMA.md "Limits"): nesting, alias expansion, includes,
// non-regular and oversized files are invalid input with file and line, while ordinary YAML
// (aliases, flow collections, several lines) reads as before.
#include <gtest/gtest.h>

#include <string>

#include "scenario/error.hpp"
#include "scenario/load.hpp"
#include "scenario/tree.hpp"
#include "scenario_test_util.hpp"

using namespace trajopt::scenario;
using trajopt::scenario::testing::TempDir;

namespace {

ScenarioError yaml_error(const std::string& text) {
  try {
    (void)parse_yaml_text(text, "x.yaml");
  } catch (const ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted: " << text.substr(0, 200);
  return ScenarioError("", 0, "", "");
}

}  // namespace

TEST(ScenarioLimits, AliasesExpandToCopiesAtTheAliasLine) {
  const Node root = parse_yaml_text("x: &a [1, {b: 2}]\ny: *a\n", "x.yaml");
  const MapEntry* y = root.find("y");
  ASSERT_NE(y, nullptr);
  ASSERT_TRUE(y->value.is_seq());
  ASSERT_EQ(y->value.items.size(), 2u);
  EXPECT_EQ(y->value.items[0].text, "1");
  EXPECT_EQ(y->value.items[1].find("b")->value.text, "2");
  EXPECT_EQ(y->value.pos.line, 2);
}

TEST(ScenarioLimits, AnAliasOfAScalarMayBeAKeyAnAliasOfAListMayNot) {
  const Node root = parse_yaml_text("a: &k b\n*k : 2\n", "x.yaml");
  ASSERT_NE(root.find("b"), nullptr);
  EXPECT_EQ(root.find("b")->value.text, "2");
  const ScenarioError e = yaml_error("a: &k [b]\n*k : 2\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.message(), "mapping keys must be plain names");
}

TEST(ScenarioLimits, QuotedScalarsStayStringsAndDuplicatesAreNamed) {
  const Node root = parse_yaml_text("a: \"1\"\nb: !!str 2\nc: 3\n", "x.yaml");
  EXPECT_TRUE(root.find("a")->value.quoted);
  EXPECT_TRUE(root.find("b")->value.quoted);
  EXPECT_FALSE(root.find("c")->value.quoted);
  const ScenarioError e = yaml_error("a:\n  b: 1\n  b: 2\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "a.b");
}

TEST(ScenarioLimits, NestingDeeperThanTheLimitIsAnError) {
  const std::string ok = "x: " + std::string(60, '[') + std::string(60, ']') + "\n";
  EXPECT_NO_THROW((void)parse_yaml_text(ok, "x.yaml"));
  const ScenarioError e = yaml_error("x:\n  " + std::string(100, '[') + std::string(100, ']') + "\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(e.message().find("nested more than 64 levels"), std::string::npos) << e.what();
}

TEST(ScenarioLimits, RecursiveAliasIsAnError) {
  const ScenarioError e = yaml_error("a: 1\nb: &x {c: *x}\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(e.message().find("recursive alias"), std::string::npos) << e.what();
}

TEST(ScenarioLimits, StrayTopLevelTokensAreSyntaxErrorsNotEndlessDocuments) {
  for (const char* text : {",\n", "a: 1\n---\n,\n", "&a ,\n", "a: 1\n...\n,,\n"}) {
    const ScenarioError e = yaml_error(text);
    EXPECT_NE(e.message().find("unexpected ','"), std::string::npos) << text << " → " << e.what();
    EXPECT_GE(e.line(), 1);
  }
}

TEST(ScenarioLimits, DiamondIncludesAreBounded) {
  // f0 includes f1 twice, f1 includes f2 twice, ...: 2^12 loads without a bound.
  TempDir t;
  for (int i = 0; i < 12; ++i)
    t.write("f" + std::to_string(i) + ".yaml",
            "include: [f" + std::to_string(i + 1) + ".yaml, f" + std::to_string(i + 1) + ".yaml]\n");
  t.write("f12.yaml", "name: x\n");
  try {
    (void)load_tree(t.path("f0.yaml"));
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), 1) << e.what();
    EXPECT_EQ(e.key(), "include");
    EXPECT_NE(e.message().find("more than 256 included files"), std::string::npos) << e.what();
  }
}

TEST(ScenarioLimits, TableFileMustBeARegularFile) {
  TempDir t;
  t.write("dir/keep", "");
  const std::string path = t.write("s.yaml", "name: x\nkind: ascent\naerodynamics: {reference_area_m2: 1, cd_mach: dir}\n");
  try {
    (void)load_scenario(path, {"body.name=m", "body.mu_m3ps2=1", "body.radius_m=1", "body.rotation_rate_radps=0",
                               "atmosphere.model=none"});
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_NE(e.message().find("is a directory"), std::string::npos) << e.what();
  }
}
