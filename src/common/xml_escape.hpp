#pragma once
// Text inside XML and HTML (the SVG figures, the replay and campaign pages).

#include <string>
#include <string_view>

namespace quadtrack::common {

/// Text made safe for XML or HTML content and attribute values: & < > " ' become entities
/// and the control characters XML 1.0 forbids are dropped. Text is taken as UTF-8.
std::string escapeXml(std::string_view text);

}  // namespace quadtrack::common
