#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/model.h"

namespace habanero::core {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// A loader for a tiny schema used to exercise the reader.
struct Thing {
  double mass = 0;
  double radius = 0;
  int count = 0;
  std::string mode;
};

Thing load_thing(const ModelDocument& doc) {
  ModelReader reader(doc);
  auto root = reader.root("thing");
  Thing t;
  auto body = root.child("body");
  t.mass = body.number("mass", Range::positive());
  t.radius = body.number("radius", 0.01, Range::positive());
  t.count = root.child("parts").integer("count", 1, 8);
  t.mode = root.child("parts").choice("mode", {"a", "b"}, "a");
  reader.finish();
  return t;
}

std::string error_of(const std::string& xml) {
  try {
    load_thing(ModelDocument::parse(xml, "thing.xml"));
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(ModelReader, LoadsValidDocument) {
  const auto t = load_thing(ModelDocument::parse(
      "<thing>\n  <body mass=\"0.2\"/>\n  <parts count=\"3\" mode=\"b\"/>\n</thing>", "x.xml"));
  EXPECT_DOUBLE_EQ(t.mass, 0.2);
  EXPECT_DOUBLE_EQ(t.radius, 0.01);
  EXPECT_EQ(t.count, 3);
  EXPECT_EQ(t.mode, "b");
}

TEST(ModelReader, MissingAttributeNamesFileLineAndAttribute) {
  const auto e = error_of("<thing>\n  <parts count=\"3\"/>\n  <body radius=\"1\"/>\n</thing>");
  EXPECT_THAT(e, HasSubstr("thing.xml:3: <body> is missing required attribute 'mass'"));
}

TEST(ModelReader, NegativeMassNamesValueAndRule) {
  const auto e = error_of("<thing>\n\n  <body mass=\"-1\"/>\n  <parts count=\"3\"/>\n</thing>");
  EXPECT_THAT(e, HasSubstr("thing.xml:3: <body> attribute 'mass' = '-1': must be > 0"));
}

TEST(ModelReader, UnknownElementAndAttributeAreReported) {
  const auto e = error_of(
      "<thing>\n  <body mass=\"1\" colour=\"red\"/>\n  <parts count=\"3\"/>\n  <wheel/>\n"
      "</thing>");
  EXPECT_THAT(e, HasSubstr("thing.xml:2: <body> has unknown attribute 'colour'"));
  EXPECT_THAT(e, HasSubstr("thing.xml:4: unknown element <wheel> inside <thing>"));
}

TEST(ModelReader, BrokenXmlGivesLine) {
  try {
    ModelDocument::parse("<thing>\n  <body mass=\"1\">\n</thing>", "broken.xml");
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("broken.xml:"));
    EXPECT_THAT(e.what(), HasSubstr("broken XML"));
  }
  try {
    ModelDocument::parse("<thing>\n  <body mass=\"1\" mass=\"2\"/>\n</thing>", "dup.xml");
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("dup.xml:2:"));
  }
}

TEST(ModelReader, ReportsEveryProblemAtOnce) {
  const auto e = error_of(
      "<thing>\n  <body mass=\"abc\" radius=\"-2\"/>\n  <parts count=\"9\" mode=\"z\"/>\n"
      "  <extra/>\n</thing>");
  EXPECT_THAT(e, HasSubstr("thing.xml:2: <body> attribute 'mass' = 'abc': not a number"));
  EXPECT_THAT(e, HasSubstr("thing.xml:2: <body> attribute 'radius' = '-2': must be > 0"));
  EXPECT_THAT(e, HasSubstr("thing.xml:3: <parts> attribute 'count' = '9': must be in [1, 8]"));
  EXPECT_THAT(e, HasSubstr("thing.xml:3: <parts> attribute 'mode' = 'z': must be one of: a, b"));
  EXPECT_THAT(e, HasSubstr("thing.xml:4: unknown element <extra>"));
}

TEST(ModelReader, RepeatedSingleElementIsAnError) {
  const auto e = error_of(
      "<thing>\n  <body mass=\"1\"/>\n  <body mass=\"2\"/>\n  <parts count=\"1\"/>\n</thing>");
  EXPECT_THAT(e, HasSubstr("thing.xml:3: <body> may appear only once inside <thing>"));
}

TEST(ModelReader, NumbersAreParsedStrictly) {
  EXPECT_TRUE(parse_number("1.5").has_value());
  EXPECT_TRUE(parse_number("-2e-3").has_value());
  EXPECT_TRUE(parse_number(" 3 ").has_value());
  EXPECT_FALSE(parse_number("1.5m").has_value());
  EXPECT_FALSE(parse_number("").has_value());
  EXPECT_FALSE(parse_number("nan").has_value());
  EXPECT_FALSE(parse_number("inf").has_value());
  EXPECT_FALSE(parse_number("1e999").has_value());
}

TEST(ModelOverride, SetsExistingAndNewAttributes) {
  auto doc = ModelDocument::parse(
      "<thing>\n  <body mass=\"1\"/>\n  <parts count=\"3\"/>\n</thing>", "o.xml");
  EXPECT_TRUE(doc.apply_override("thing.body.mass", "0.5"));
  EXPECT_TRUE(doc.apply_override("thing.body.radius", "0.02"));
  EXPECT_FALSE(doc.apply_override("other.body.mass", "1"));
  const auto t = load_thing(doc);
  EXPECT_DOUBLE_EQ(t.mass, 0.5);
  EXPECT_DOUBLE_EQ(t.radius, 0.02);
}

TEST(ModelOverride, UnknownElementPathIsAUsageError) {
  auto doc = ModelDocument::parse("<thing><body mass=\"1\"/><parts count=\"1\"/></thing>", "o.xml");
  try {
    doc.apply_override("thing.wheel.radius", "1");
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown path"));
    EXPECT_THAT(e.what(), HasSubstr("no element 'wheel'"));
    EXPECT_THAT(e.what(), HasSubstr("body, parts"));
  }
}

TEST(ModelOverride, MisspeltAttributeIsReportedAsComingFromSet) {
  auto doc = ModelDocument::parse("<thing>\n<body mass=\"1\"/>\n<parts count=\"1\"/></thing>", "o.xml");
  doc.apply_override("thing.body.mas", "2");
  try {
    load_thing(doc);
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("o.xml:2: <body> has unknown attribute 'mas' (from --set "
                                    "thing.body.mas)"));
  }
}

TEST(ModelOverride, IndexedElements) {
  auto doc = ModelDocument::parse("<a><b v=\"1\"/><b v=\"2\"/><b v=\"3\"/></a>", "i.xml");
  EXPECT_TRUE(doc.apply_override("a.b[2].v", "9"));
  EXPECT_THAT(doc.canonical(), HasSubstr("<b v=\"9\">"));
  EXPECT_THROW(doc.apply_override("a.b[3].v", "9"), UsageError);
  EXPECT_THROW(doc.apply_override("a.b[x].v", "9"), UsageError);
}

TEST(ModelDocument, CanonicalFormIgnoresCommentsAndLayout) {
  const auto a = ModelDocument::parse("<a>\n  <!-- why -->\n  <b v=\"1\"/>\n</a>", "a.xml");
  const auto b = ModelDocument::parse("<a><b v=\"1\"></b></a>", "b.xml");
  EXPECT_EQ(a.canonical(), b.canonical());
  const auto c = ModelDocument::parse("<a><b v=\"2\"/></a>", "c.xml");
  EXPECT_NE(a.canonical(), c.canonical());
}

}  // namespace
}  // namespace habanero::core
