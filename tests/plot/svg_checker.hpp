#pragma once
// A tiny XML reader for the plot tests: enough to check that the writer's output is well
// formed (tags nest, attributes are quoted, every & starts an entity) and to read back
// elements, attributes and numbers. Independent of the writer on purpose.

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace quadtrack::test {

struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;  // values unescaped
  std::string text;                               // direct text content, unescaped
  int parent = -1;                                // index into XmlDocument::elements
};

struct XmlDocument {
  std::vector<XmlElement> elements;  // in document order
  std::string error;                 // empty when the text is well formed

  /// Elements of this name, in document order.
  std::vector<const XmlElement*> all(const std::string& name) const {
    std::vector<const XmlElement*> found;
    for (const XmlElement& e : elements) {
      if (e.name == name) found.push_back(&e);
    }
    return found;
  }
  /// True when element e lies inside an element of this name.
  bool inside(const XmlElement& e, const std::string& name) const {
    for (int p = e.parent; p >= 0; p = elements[static_cast<std::size_t>(p)].parent) {
      if (elements[static_cast<std::size_t>(p)].name == name) return true;
    }
    return false;
  }
};

// Replaces the five XML entities; false for any other use of '&'.
inline bool unescape(const std::string& raw, std::string* out) {
  static const std::map<std::string, char> kEntities = {{"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
  out->clear();
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == '<') return false;
    if (raw[i] != '&') {
      *out += raw[i];
      continue;
    }
    const std::size_t end = raw.find(';', i);
    if (end == std::string::npos) return false;
    const auto entity = kEntities.find(raw.substr(i + 1, end - i - 1));
    if (entity == kEntities.end()) return false;
    *out += entity->second;
    i = end;
  }
  return true;
}

inline XmlDocument parseXml(const std::string& text) {
  XmlDocument doc;
  std::vector<int> open;
  std::size_t i = 0;
  const auto fail = [&](const std::string& why) {
    doc.error = why + " at offset " + std::to_string(i);
    return doc;
  };
  const auto isNameChar = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':'; };
  if (text.rfind("<?xml", 0) == 0) {
    i = text.find("?>");
    if (i == std::string::npos) return fail("unterminated prolog");
    i += 2;
  }
  while (i < text.size()) {
    const std::size_t lt = text.find('<', i);
    std::string content;
    if (!unescape(text.substr(i, (lt == std::string::npos ? text.size() : lt) - i), &content)) return fail("bad text");
    if (open.empty()) {
      if (content.find_first_not_of(" \t\r\n") != std::string::npos) return fail("text outside the root");
    } else {
      doc.elements[static_cast<std::size_t>(open.back())].text += content;
    }
    if (lt == std::string::npos) break;
    i = lt + 1;
    const bool closing = i < text.size() && text[i] == '/';
    if (closing) ++i;
    const std::size_t name_begin = i;
    while (i < text.size() && isNameChar(text[i])) ++i;
    const std::string name = text.substr(name_begin, i - name_begin);
    if (name.empty()) return fail("tag without a name");
    if (closing) {
      if (i >= text.size() || text[i] != '>') return fail("bad closing tag");
      if (open.empty() || doc.elements[static_cast<std::size_t>(open.back())].name != name) return fail("mismatched </" + name + ">");
      open.pop_back();
      ++i;
      continue;
    }
    if (open.empty() && !doc.elements.empty()) return fail("a second root element");
    XmlElement element{name, {}, {}, open.empty() ? -1 : open.back()};
    bool self_closing = false;
    while (true) {
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      if (i >= text.size()) return fail("unterminated tag");
      if (text.compare(i, 2, "/>") == 0) {
        self_closing = true;
        i += 2;
        break;
      }
      if (text[i] == '>') {
        ++i;
        break;
      }
      const std::size_t key_begin = i;
      while (i < text.size() && isNameChar(text[i])) ++i;
      const std::string key = text.substr(key_begin, i - key_begin);
      if (key.empty() || text.compare(i, 2, "=\"") != 0) return fail("bad attribute in <" + name + ">");
      i += 2;
      const std::size_t value_end = text.find('"', i);
      if (value_end == std::string::npos) return fail("unterminated attribute");
      std::string value;
      if (!unescape(text.substr(i, value_end - i), &value)) return fail("bad attribute value");
      if (!element.attributes.emplace(key, value).second) return fail("duplicate attribute " + key);
      i = value_end + 1;
    }
    doc.elements.push_back(element);
    if (!self_closing) open.push_back(static_cast<int>(doc.elements.size()) - 1);
  }
  if (!open.empty()) return fail("unclosed <" + doc.elements[static_cast<std::size_t>(open.back())].name + ">");
  if (doc.elements.empty() || doc.elements.front().name != "svg") return fail("the root is not <svg>");
  return doc;
}

/// The numbers of an attribute value ("1.5", "10,20 30,40", "rotate(-90 8 20)").
inline std::vector<double> numbersIn(const std::string& value, bool* all_parsed) {
  std::vector<double> numbers;
  *all_parsed = true;
  std::string token;
  const auto flush = [&] {
    if (token.empty() || token == "rotate") {
      token.clear();
      return;
    }
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !std::isfinite(v)) *all_parsed = false;
    numbers.push_back(v);
    token.clear();
  };
  for (const char c : value) {
    if (c == ' ' || c == ',' || c == '(' || c == ')') {
      flush();
    } else {
      token += c;
    }
  }
  flush();
  return numbers;
}

/// The points of a polyline or polygon.
inline std::vector<Eigen::Vector2d> pointsOf(const XmlElement& e) {
  bool parsed = false;
  const std::vector<double> n = numbersIn(e.attributes.at("points"), &parsed);
  std::vector<Eigen::Vector2d> points;
  for (std::size_t k = 0; k + 1 < n.size(); k += 2) points.emplace_back(n[k], n[k + 1]);
  return points;
}

/// A numeric attribute.
inline double number(const XmlElement& e, const std::string& key) { return std::stod(e.attributes.at(key)); }

/// Parses svg, expecting it well formed and every number in a geometric or style
/// attribute a finite number; "nan" and "inf" must appear nowhere.
inline XmlDocument expectWellFormed(const std::string& svg) {
  XmlDocument doc = parseXml(svg);
  EXPECT_EQ(doc.error, "");
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  static const char* const kNumeric[] = {"x", "y", "x1", "y1", "x2", "y2", "width", "height", "cx", "cy", "r",
                                         "points", "stroke-width", "opacity", "font-size", "transform", "viewBox",
                                         "stroke-dasharray"};
  for (const XmlElement& e : doc.elements) {
    for (const char* key : kNumeric) {
      const auto it = e.attributes.find(key);
      if (it == e.attributes.end()) continue;
      bool parsed = false;
      numbersIn(it->second, &parsed);
      EXPECT_TRUE(parsed) << "<" << e.name << " " << key << "=\"" << it->second << "\">";
    }
  }
  return doc;
}

}  // namespace quadtrack::test
