#pragma once
// A campaign's index page (`quadtrack campaign --out DIR` writes DIR/index.html; `quadtrack view
// DIR` serves it): the runs of campaign.csv in a table sortable by any column, with their
// figures (mean tracking error, visible fraction, collisions, replan time, wall time), links
// to each run's replay page and SVG figures, and the campaign's histograms. One HTML file, no
// script from outside it.

#include <functional>
#include <string>
#include <vector>

namespace quadtrack::viewer {

/// Whether `folder` is a campaign's output: campaign.csv and runs/.
bool isCampaignFolder(const std::string& folder);

/// The cells of a CSV text (RFC 4180 quoting: "a ""b""", commas and line breaks inside
/// quotes), row by row; empty lines are skipped.
std::vector<std::vector<std::string>> csvRows(const std::string& text);

/// The index page of the campaign in `folder`. `replay_href(id)` gives the link of the replay
/// of run id, asked for the runs that ended ok ("" for none); `figure_href(id, file)` the link
/// of one of its SVG figures. Throws
/// common::InputError naming campaign.csv when it is missing or lacks the id column.
std::string campaignIndexHtml(const std::string& folder, const std::function<std::string(const std::string& id)>& replay_href,
                              const std::function<std::string(const std::string& id, const std::string& file)>& figure_href);

}  // namespace quadtrack::viewer
