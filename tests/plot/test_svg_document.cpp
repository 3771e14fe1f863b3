#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "plot/svg_document.hpp"
#include "support/numeric_constants.hpp"
#include "svg_checker.hpp"

namespace quadtrack::plot {
namespace {

using test::kInf;
using test::kNaN;

using test::expectWellFormed;
using test::XmlDocument;

TEST(EscapeXml, EntitiesAndControlCharacters) {
  EXPECT_EQ(escapeXml("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(escapeXml("&amp;"), "&amp;amp;");  // escaped again: the text is literal
  EXPECT_EQ(escapeXml(std::string("a\x01" "b\x1f" "c", 5)), "abc");  // not allowed in XML 1.0
  EXPECT_EQ(escapeXml("tab\there\nnewline"), "tab\there\nnewline");
  EXPECT_EQ(escapeXml("‖e_xy‖ [m²]"), "‖e_xy‖ [m²]");  // UTF-8 passes through
}

TEST(EstimateTextWidth, CountsCodePointsNotBytes) {
  EXPECT_DOUBLE_EQ(estimateTextWidth("ab", 10.0), 12.0);
  EXPECT_DOUBLE_EQ(estimateTextWidth("‖e", 10.0), 12.0);  // ‖ is three bytes
  EXPECT_DOUBLE_EQ(estimateTextWidth("", 10.0), 0.0);
}

TEST(SvgDocument, EveryElementWellFormed) {
  SvgDocument doc(400, 300);
  const std::string clip = doc.defineClipRect({10, 20, 300, 200});
  doc.beginGroup(clip);
  doc.polyline({{0, 0}, {10, 5}, {20, 0}}, Style{.stroke = "#0072B2", .stroke_width = 1.5, .dash = "6 4"});
  doc.endGroup();
  doc.line({0, 0}, {100, 100}, Style{.stroke = "red", .opacity = 0.35});
  doc.rect({1, 2, 3, 4}, Style{.fill = "#ffffff"});
  doc.polygon({{0, 0}, {10, 0}, {5, 8}}, Style{.stroke = "#000", .fill = "#abcdef"});
  doc.circle({50, 50}, 3, Style{.fill = "green"});
  const std::string title = "x < 1 & y > \"2\" 'ok'";
  doc.text({200, 20}, title, TextStyle{.anchor = TextAnchor::kMiddle, .rotate_deg = -90, .bold = true});

  const XmlDocument xml = expectWellFormed(doc.str());
  EXPECT_EQ(xml.elements.front().attributes.at("width"), "400");
  EXPECT_EQ(xml.elements.front().attributes.at("viewBox"), "0 0 400 300");
  ASSERT_EQ(xml.all("clipPath").size(), 1u);
  EXPECT_EQ(xml.all("clipPath")[0]->attributes.at("id"), clip);
  ASSERT_EQ(xml.all("g").size(), 1u);
  EXPECT_EQ(xml.all("g")[0]->attributes.at("clip-path"), "url(#" + clip + ")");
  ASSERT_EQ(xml.all("polyline").size(), 1u);
  EXPECT_TRUE(xml.inside(*xml.all("polyline")[0], "g"));
  EXPECT_EQ(xml.all("polyline")[0]->attributes.at("stroke-dasharray"), "6 4");
  EXPECT_EQ(xml.all("polyline")[0]->attributes.at("fill"), "none");  // SVG would fill by default
  EXPECT_EQ(xml.all("line")[0]->attributes.at("opacity"), "0.35");
  ASSERT_EQ(xml.all("text").size(), 1u);
  const test::XmlElement& text = *xml.all("text")[0];
  EXPECT_EQ(text.text, title);  // escaped in the file, the same text once read
  EXPECT_EQ(text.attributes.at("text-anchor"), "middle");
  EXPECT_EQ(text.attributes.at("transform"), "rotate(-90 200 20)");
  EXPECT_EQ(text.attributes.at("font-weight"), "bold");
}

TEST(SvgDocument, CompactNumbers) {
  SvgDocument doc(100, 100);
  doc.line({10.0, 3.14159}, {-0.04, 99.96}, Style{.stroke = "#000", .stroke_width = 0.75});
  const XmlDocument xml = expectWellFormed(doc.str());
  const test::XmlElement& line = *xml.all("line")[0];
  EXPECT_EQ(line.attributes.at("x1"), "10");
  EXPECT_EQ(line.attributes.at("y1"), "3.1");
  EXPECT_EQ(line.attributes.at("x2"), "0");  // not "-0"
  EXPECT_EQ(line.attributes.at("y2"), "100");
  EXPECT_EQ(line.attributes.at("stroke-width"), "0.75");
}

TEST(SvgDocument, NonFiniteElementsAreLeftOut) {
  SvgDocument doc(100, 100);
  doc.line({kNaN, 0}, {1, 1}, Style{.stroke = "#000"});
  doc.polyline({{0, 0}, {kInf, 1}}, Style{.stroke = "#000"});
  doc.polygon({{0, 0}, {1, 0}, {0, -kInf}}, Style{.fill = "#000"});
  doc.circle({1, 1}, kNaN, Style{.fill = "#000"});
  doc.rect({0, 0, kInf, 1}, Style{.fill = "#000"});
  doc.text({kNaN, 1}, "lost", TextStyle{});
  doc.polyline({{0, 0}}, Style{.stroke = "#000"});  // one point is no line
  const XmlDocument xml = expectWellFormed(doc.str());
  EXPECT_EQ(xml.elements.size(), 1u);  // the <svg> alone
}

TEST(SvgDocument, OpenGroupsAreClosed) {
  SvgDocument doc(100, 100);
  doc.beginGroup("");
  doc.beginGroup("");
  doc.circle({1, 1}, 1, Style{.fill = "#000"});
  doc.endGroup();
  const XmlDocument xml = expectWellFormed(doc.str());
  EXPECT_EQ(xml.all("g").size(), 2u);
}

}  // namespace
}  // namespace quadtrack::plot
