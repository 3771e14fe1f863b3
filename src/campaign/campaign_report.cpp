#include "campaign/campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "plot/line_plot.hpp"

namespace quadtrack::campaign {

namespace {

constexpr double kGoodErrorM = 0.5;  // the bar for a run's mean error

void flatten(const nlohmann::json& node, const std::string& prefix, std::vector<std::pair<std::string, std::string>>* out) {
  if (node.is_object()) {
    for (const auto& [key, value] : node.items()) flatten(value, prefix.empty() ? key : prefix + "." + key, out);
    return;
  }
  std::string text;
  if (node.is_string()) {
    text = node.get<std::string>();
  } else if (node.is_number_float()) {
    text = fmt::format("{}", node.get<double>());
  } else if (!node.is_null()) {
    text = node.dump();
  }
  out->emplace_back(prefix, text);
}

std::string csvCell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::optional<double> median(std::vector<double> values) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string formatOptional(const std::optional<double>& value, const char* format) {
  return value ? fmt::format(fmt::runtime(format), *value) : std::string("-");
}

// The figures of a set of runs that report.md tabulates.
struct GroupStats {
  int runs = 0;
  int ok = 0;
  std::vector<double> mean_errors;
  std::vector<double> visible;
  std::vector<double> replan_ms;
  int collisions = 0;
  int runs_with_collisions = 0;

  void add(const RunRecord& record) {
    ++runs;
    if (record.status == "ok") ++ok;
    if (record.status != "ok") return;  // a failed run's partial summary would flatter the medians
    if (auto e = summaryNumber(record.summary, "tracking_error_xy.mean")) mean_errors.push_back(*e);
    if (auto v = summaryNumber(record.summary, "target.visible_fraction")) visible.push_back(*v);
    if (auto t = summaryNumber(record.summary, "planning.time_ms.p50")) replan_ms.push_back(*t);
    const int c = static_cast<int>(summaryNumber(record.summary, "collisions").value_or(0.0));
    collisions += c;
    if (c > 0) ++runs_with_collisions;
  }
  std::string row(const std::string& variant, const std::string& group) const {
    const auto good = std::count_if(mean_errors.begin(), mean_errors.end(), [](double e) { return e <= kGoodErrorM; });
    const std::string good_share =
        mean_errors.empty() ? "-" : fmt::format("{:.0f} %", 100.0 * static_cast<double>(good) / mean_errors.size());
    return fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} ({} runs) |\n", variant, group, runs, ok,
                       formatOptional(median(mean_errors), "{:.3f}"), good_share,
                       formatOptional(median(visible), "{:.3f}"), formatOptional(median(replan_ms), "{:.2f}"),
                       collisions, runs_with_collisions);
  }
};

// The figures of one fault set over its runs (report.md's "Faults" table): safety, error and
// the recovery from the fault windows.
struct FaultStats {
  int runs = 0;
  int ok = 0;
  int collisions = 0;
  int nonfinite = 0;
  int unrecovered = 0;
  int ghosts = 0;
  int ghosts_rejected = 0;
  std::vector<double> mean_errors;
  std::vector<double> recoveries;  ///< each run's longest recovery

  void add(const RunRecord& record) {
    ++runs;
    if (record.status != "ok") return;
    ++ok;
    const nlohmann::json& s = record.summary;
    collisions += static_cast<int>(summaryNumber(s, "collisions").value_or(0.0));
    nonfinite += static_cast<int>(summaryNumber(s, "nonfinite_setpoints").value_or(0.0));
    unrecovered += static_cast<int>(summaryNumber(s, "faults.unrecovered").value_or(0.0));
    ghosts += static_cast<int>(summaryNumber(s, "faults.ghost_tags").value_or(0.0));
    ghosts_rejected += static_cast<int>(summaryNumber(s, "faults.ghost_tags_rejected").value_or(0.0));
    if (auto e = summaryNumber(s, "tracking_error_xy.mean")) mean_errors.push_back(*e);
    if (auto r = summaryNumber(s, "faults.recovery_max_s")) recoveries.push_back(*r);
  }
  std::string row(const std::string& name, const std::string& group) const {
    const auto largest = [](const std::vector<double>& v) {
      return v.empty() ? std::optional<double>() : std::optional<double>(*std::max_element(v.begin(), v.end()));
    };
    return fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} of {} |\n", name, group, runs, ok, collisions,
                       nonfinite, formatOptional(median(mean_errors), "{:.3f}"),
                       formatOptional(largest(mean_errors), "{:.3f}"), formatOptional(median(recoveries), "{:.2f}"),
                       formatOptional(largest(recoveries), "{:.2f}"), unrecovered, ghosts_rejected, ghosts);
  }
};

// The names in the records' order of first appearance.
std::vector<std::string> namesOf(const std::vector<RunRecord>& records, std::string RunRecord::*field) {
  std::vector<std::string> names;
  for (const RunRecord& r : records) {
    if (!(r.*field).empty() && std::find(names.begin(), names.end(), r.*field) == names.end()) names.push_back(r.*field);
  }
  return names;
}

// The "Faults" section: a row per fault set and world group, over every variant and seed.
void writeFaultTable(std::ostringstream& out, const std::vector<RunRecord>& records) {
  const std::vector<std::string> sets = namesOf(records, &RunRecord::fault_set);
  if (sets.empty()) return;
  const std::vector<std::string> groups = namesOf(records, &RunRecord::group);
  out << "## Faults\n\n";
  out << "Per fault set over its runs that ended ok: collisions and non-finite setpoints (control steps), the mean "
         "tracking error (median and largest of the runs' means), the recovery (each run's longest, from a fault "
         "window's end to the target seen on a tracking estimate: median and largest), the windows never recovered "
         "from, and the ghost tags the EKF's gate rejected.\n\n";
  out << "| fault set | group | runs | ok | collisions | non-finite | mean error (median) [m] | mean error (max) [m] | "
         "recovery (median) [s] | recovery (max) [s] | unrecovered | ghosts rejected |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& set : sets) {
    for (const std::string& group : groups) {
      FaultStats stats;
      for (const RunRecord& r : records) {
        if (r.fault_set == set && r.group == group) stats.add(r);
      }
      if (stats.runs > 0) out << stats.row(set, group);
    }
  }
  out << "\n";
}

std::vector<std::string> variantsOf(const std::vector<RunRecord>& records) {
  std::vector<std::string> names;
  for (const RunRecord& r : records) {
    if (std::find(names.begin(), names.end(), r.variant) == names.end()) names.push_back(r.variant);
  }
  return names;
}

// A histogram as an outline: (edge, 0), (edge, count), (next edge, count), ... per variant.
std::string histogramSvg(const std::vector<RunRecord>& records, const std::string& key, double bin, double top,
                         bool overflow_bin, const std::string& title, const std::string& x_label) {
  std::vector<plot::Series> series;
  const int bins = static_cast<int>(std::round(top / bin)) + (overflow_bin ? 1 : 0);
  for (const std::string& variant : variantsOf(records)) {
    std::vector<int> counts(static_cast<std::size_t>(bins), 0);
    for (const RunRecord& r : records) {
      if (r.variant != variant || r.status != "ok") continue;
      const std::optional<double> value = summaryNumber(r.summary, key);
      if (!value) continue;
      const int k = std::clamp(static_cast<int>(std::floor(*value / bin)), 0, bins - 1);
      ++counts[static_cast<std::size_t>(k)];
    }
    plot::Series s{variant};
    for (int k = 0; k < bins; ++k) {
      const double lo = k * bin;
      s.x.insert(s.x.end(), {lo, lo, lo + bin});
      s.y.insert(s.y.end(), {k == 0 ? 0.0 : static_cast<double>(counts[k - 1]), static_cast<double>(counts[k]),
                             static_cast<double>(counts[k])});
    }
    s.x.push_back(bins * bin);
    s.y.push_back(0.0);
    series.push_back(std::move(s));
  }
  plot::LinePlotOptions options;
  options.title = title;
  options.x_label = x_label;
  options.y_label = "runs";
  return plot::linePlotSvg(series, options);
}

}  // namespace

std::optional<double> summaryNumber(const nlohmann::json& summary, const std::string& dotted_key) {
  const nlohmann::json* node = &summary;
  std::istringstream keys(dotted_key);
  for (std::string key; std::getline(keys, key, '.');) {
    if (!node->is_object() || !node->contains(key)) return std::nullopt;
    node = &(*node)[key];
  }
  if (!node->is_number()) return std::nullopt;
  return node->get<double>();
}

std::string campaignCsv(const std::vector<RunRecord>& records) {
  std::vector<std::string> keys;
  std::set<std::string> seen;
  std::vector<std::map<std::string, std::string>> values;
  for (const RunRecord& r : records) {
    std::vector<std::pair<std::string, std::string>> flat;
    if (r.summary.is_object()) flatten(r.summary, "", &flat);
    std::map<std::string, std::string> row;
    for (auto& [key, value] : flat) {
      if (seen.insert(key).second) keys.push_back(key);
      row[key] = value;
    }
    values.push_back(std::move(row));
  }
  std::ostringstream out;
  out << "id,world,group,variant,faults,seed,status,exit_code,signal,wall_s";
  for (const std::string& key : keys) out << ',' << csvCell(key);
  out << '\n';
  for (std::size_t i = 0; i < records.size(); ++i) {
    const RunRecord& r = records[i];
    out << csvCell(r.id) << ',' << csvCell(r.world) << ',' << csvCell(r.group) << ',' << csvCell(r.variant) << ','
        << csvCell(r.fault_set) << ',' << (r.seed ? std::to_string(*r.seed) : "") << ',' << r.status << ',' << r.exit_code << ',' << r.signal << ','
        << fmt::format("{:.3f}", r.wall_s);
    for (const std::string& key : keys) {
      const auto at = values[i].find(key);
      out << ',' << (at == values[i].end() ? "" : csvCell(at->second));
    }
    out << '\n';
  }
  return out.str();
}

std::string campaignReportMarkdown(const CampaignSpec& spec, const std::vector<RunRecord>& records) {
  std::ostringstream out;
  std::map<std::string, int> by_status;
  for (const RunRecord& r : records) ++by_status[r.status];
  out << "# Campaign " << spec.name << "\n\n";
  out << records.size() << " runs:";
  for (const auto& [status, count] : by_status) out << ' ' << count << ' ' << status << ',';
  out.seekp(-1, std::ios_base::cur);
  out << ".\n\n";
  out << "Medians over the runs that ended ok; a run is good when its mean tracking error is at most "
      << kGoodErrorM << " m.\n\n";
  out << "| variant | group | runs | ok | mean error (median) [m] | good runs | visible (median) | replan p50 "
         "(median) [ms] | collisions |\n";
  out << "|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& variant : variantsOf(records)) {
    std::vector<std::string> groups;
    GroupStats all;
    for (const RunRecord& r : records) {
      if (r.variant != variant) continue;
      all.add(r);
      if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);
    }
    for (const std::string& group : groups) {
      GroupStats stats;
      for (const RunRecord& r : records) {
        if (r.variant == variant && r.group == group) stats.add(r);
      }
      out << stats.row(variant, group);
    }
    if (groups.size() > 1) out << all.row(variant, "**all**");
  }
  out << "\n![mean tracking error](error_hist.svg)\n![visible fraction](visible_hist.svg)\n\n";
  writeFaultTable(out, records);
  out << "## Runs\n\n";
  out << (spec.replays ? "Each run's name links to its replay page (open it in a browser); index.html lists the runs, "
                         "sortable by any column, and `quadtrack view` on this folder serves both.\n\n"
                       : "`quadtrack view` on this folder serves each run's replay page and index.html lists the runs "
                         "(the spec's `replays: false` wrote no replay files).\n\n");
  out << "| run | variant | seed | status | mean error [m] | visible |\n|---|---|---|---|---|---|\n";
  for (const RunRecord& r : records) {
    const std::string name = !r.replay_note.empty()               ? fmt::format("`{}` ({})", r.id, r.replay_note)
                             : spec.replays && r.status == "ok" ? fmt::format("[{}](runs/{}/replay.html)", r.id, r.id)
                                                                : fmt::format("`{}`", r.id);
    out << "| " << name << " | " << r.variant << " | " << (r.seed ? std::to_string(*r.seed) : "-") << " | " << r.status
        << " | " << formatOptional(summaryNumber(r.summary, "tracking_error_xy.mean"), "{:.3f}") << " | "
        << formatOptional(summaryNumber(r.summary, "target.visible_fraction"), "{:.3f}") << " |\n";
  }
  out << "\n";
  out << "## Runs that did not end ok\n\n";
  bool any = false;
  for (const RunRecord& r : records) {
    if (r.status == "ok") continue;
    any = true;
    out << "- `" << r.id << "`: " << r.status;
    if (r.status == "failed") out << " (exit code " << r.exit_code << ")";
    if (r.status == "crashed") out << " (signal " << r.signal << ")";
    if (!r.message.empty()) out << ": " << r.message;
    out << '\n';
  }
  if (!any) out << "None.\n";
  return out.str();
}

std::string errorHistogramSvg(const std::vector<RunRecord>& records) {
  return histogramSvg(records, "tracking_error_xy.mean", 0.1, 3.0, true, "Mean tracking error per run (last bin: beyond 3 m)",
                      "mean tracking error xy [m]");
}

std::string visibleHistogramSvg(const std::vector<RunRecord>& records) {
  return histogramSvg(records, "target.visible_fraction", 0.05, 1.0, false, "Fraction of the time the tag was seen",
                      "visible fraction");
}

}  // namespace quadtrack::campaign
