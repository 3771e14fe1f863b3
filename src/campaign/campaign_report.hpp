#pragma once
// A campaign's table and report: campaign.csv (a row per run: how it ended and every key
// of its summary.json, flattened to dotted names), report.md (medians per variant and
// group, the failures) and histograms of the tracking error and the visible fraction.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "campaign/campaign_runner.hpp"
#include "campaign/campaign_spec.hpp"

namespace quadtrack::campaign {

/// The number at a dotted key of a summary ("tracking_error_xy.mean"), nullopt when absent
/// or not a number.
std::optional<double> summaryNumber(const nlohmann::json& summary, const std::string& dotted_key);

/// The CSV text: id, world, group, variant, seed, status, exit_code, signal, wall_s, then
/// the union of the summaries' keys in order of first appearance (arrays as JSON text).
std::string campaignCsv(const std::vector<RunRecord>& records);

/// The Markdown report: per variant and group, the runs, how many ended ok, the median of
/// the mean tracking error and the share of runs with it at most 0.5 m, the median visible
/// fraction, collisions, the median replan time; then every run, linked to its replay page
/// (runs/ID/replay.html) when the spec writes them; then every run that did not end ok.
std::string campaignReportMarkdown(const CampaignSpec& spec, const std::vector<RunRecord>& records);

/// Histogram (SVG) of the runs' mean tracking error, one outline per variant, 0.1 m bins up to
/// 3 m and one bin for all beyond.
std::string errorHistogramSvg(const std::vector<RunRecord>& records);

/// Histogram (SVG) of the runs' visible fraction, one outline per variant, bins of 0.05.
std::string visibleHistogramSvg(const std::vector<RunRecord>& records);

}  // namespace quadtrack::campaign
