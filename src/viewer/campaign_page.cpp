#include "viewer/campaign_page.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include <fmt/format.h>

#include "common/base64.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "common/xml_escape.hpp"

namespace quadtrack::viewer {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxCsvBytes = std::size_t{256} << 20;

// The columns of the table: campaign.csv's name, the heading shown, and whether it is a number.
struct Column {
  const char* key;
  const char* heading;
  bool number;
};
constexpr Column kColumns[] = {
    {"id", "run", false},
    {"world", "world", false},
    {"group", "group", false},
    {"variant", "variant", false},
    {"faults", "faults", false},
    {"seed", "seed", true},
    {"status", "status", false},
    {"tracking_error_xy.mean", "mean error [m]", true},
    {"tracking_error_xy.max", "max error [m]", true},
    {"target.visible_fraction", "visible", true},
    {"collisions", "collisions", true},
    {"planning.time_ms.p50", "replan p50 [ms]", true},
    {"wall_s", "wall [s]", true},
};

// A number cell as shown: integers (seeds, counts) as written, others to 3 decimal places;
// its exact text sorts it (data-value).
std::string numberText(const std::string& cell) {
  const bool integer = !cell.empty() && cell.find_first_not_of("-0123456789") == std::string::npos;
  char* end = nullptr;
  const double value = std::strtod(cell.c_str(), &end);
  if (integer || cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(value)) return cell;
  return fmt::format("{:.3f}", value);
}

// The SVG figures a run drew (run without --no-plots), by file name.
std::vector<std::string> runFigures(const fs::path& run_dir) {
  std::vector<std::string> figures;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(run_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file(ec) && name.ends_with(".svg") && common::isPlainFileName(name)) figures.push_back(name);
  }
  std::sort(figures.begin(), figures.end());
  return figures;
}

// One of the campaign's histograms, inlined as an image (an SVG inside <img> runs no script).
std::string histogram(const fs::path& path, const std::string& alt) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "";
  const std::string svg = common::readFile(path.string(), 16 << 20);
  return fmt::format("<img class=\"histogram\" alt=\"{}\" src=\"data:image/svg+xml;base64,{}\">", common::escapeXml(alt),
                     common::base64Encode(reinterpret_cast<const std::uint8_t*>(svg.data()), svg.size()));
}

// Sorting by a heading's click: numbers as numbers (blanks last), text as text; a second
// click reverses. window.quadtrackCampaign is what the tests read.
constexpr const char* kSortScript = R"(
const table = document.getElementById("runs");
const body = table.tBodies[0];
let sorted = { column: -1, ascending: true };
function sortBy(column) {
  const ascending = sorted.column === column ? !sorted.ascending : true;
  const numeric = table.tHead.rows[0].cells[column].dataset.number === "true";
  const key = (row) => row.cells[column].dataset.value ?? row.cells[column].textContent;
  const rows = Array.from(body.rows);
  rows.sort((a, b) => {
    const [x, y] = [key(a), key(b)];
    if (numeric) {
      const [u, v] = [x === "" ? NaN : Number(x), y === "" ? NaN : Number(y)];
      if (Number.isNaN(u) || Number.isNaN(v)) return Number.isNaN(u) - Number.isNaN(v);
      return ascending ? u - v : v - u;
    }
    return ascending ? x.localeCompare(y) : y.localeCompare(x);
  });
  for (const row of rows) body.append(row);
  sorted = { column, ascending };
  for (const cell of table.tHead.rows[0].cells) cell.classList.remove("up", "down");
  table.tHead.rows[0].cells[column].classList.add(ascending ? "up" : "down");
}
Array.from(table.tHead.rows[0].cells).forEach((cell, column) => cell.addEventListener("click", () => sortBy(column)));
window.quadtrackCampaign = {
  sortBy,
  /** The column's cells (data-value, else text) in the shown order. */
  column(name) {
    const c = Array.from(table.tHead.rows[0].cells).findIndex((cell) => cell.dataset.key === name);
    return Array.from(body.rows, (row) => row.cells[c].dataset.value ?? row.cells[c].textContent);
  },
};
)";

}  // namespace

bool isCampaignFolder(const std::string& folder) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(folder) / "campaign.csv", ec) && fs::is_directory(fs::path(folder) / "runs", ec);
}

std::vector<std::vector<std::string>> csvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false;
  const auto end_row = [&] {
    row.push_back(field);
    if (row.size() > 1 || !row[0].empty()) rows.push_back(row);
    row.clear();
    field.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted && c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
      field += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (quoted || (c != ',' && c != '\n' && c != '\r')) {
      field += c;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
    } else if (c == '\n') {
      end_row();
    }
  }
  if (!field.empty() || !row.empty()) end_row();
  return rows;
}

std::string campaignIndexHtml(const std::string& folder, const std::function<std::string(const std::string& id)>& replay_href,
                              const std::function<std::string(const std::string& id, const std::string& file)>& figure_href) {
  const fs::path root(folder);
  const fs::path csv_path = root / "campaign.csv";
  std::error_code exists_error;
  if (!fs::exists(csv_path, exists_error)) throw common::InputError(fmt::format("{}: missing (quadtrack campaign writes it)", csv_path.string()));
  const std::vector<std::vector<std::string>> rows = csvRows(common::readFile(csv_path.string(), kMaxCsvBytes));
  if (rows.empty() || rows[0].empty() || rows[0][0] != "id") {
    throw common::InputError(fmt::format("{}: expected a header line starting with id (a campaign's table)", csv_path.string()));
  }
  std::map<std::string, std::size_t> column_of;
  for (std::size_t c = 0; c < rows[0].size(); ++c) column_of.emplace(rows[0][c], c);

  std::map<std::string, int> by_status;
  std::string table = "<table id=\"runs\"><thead><tr>";
  for (const Column& column : kColumns) {
    table += fmt::format("<th data-key=\"{}\" data-number=\"{}\">{}</th>", column.key, column.number ? "true" : "false",
                         column.heading);
  }
  table += "<th>figures</th></tr></thead><tbody>\n";
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const std::vector<std::string>& row = rows[r];
    const auto cell = [&](const char* key) {
      const auto at = column_of.find(key);
      return at == column_of.end() || at->second >= row.size() ? std::string() : row[at->second];
    };
    const std::string id = cell("id");
    ++by_status[cell("status")];
    table += "<tr>";
    for (const Column& column : kColumns) {
      const std::string value = cell(column.key);
      if (std::string(column.key) == "id") {
        const std::string href = common::isPlainFileName(id) && cell("status") == "ok" ? replay_href(id) : "";
        table += href.empty() ? fmt::format("<td>{}</td>", common::escapeXml(id))
                              : fmt::format("<td><a href=\"{}\">{}</a></td>", common::escapeXml(href), common::escapeXml(id));
      } else if (column.number) {
        table += fmt::format("<td data-value=\"{}\">{}</td>", common::escapeXml(value), common::escapeXml(numberText(value)));
      } else {
        table += fmt::format("<td class=\"{}\">{}</td>", std::string(column.key) == "status" ? "status-" + common::escapeXml(value) : "",
                             common::escapeXml(value));
      }
    }
    std::string figures;
    if (common::isPlainFileName(id)) {
      for (const std::string& file : runFigures(root / "runs" / id)) {
        figures += fmt::format("<a href=\"{}\">{}</a> ", common::escapeXml(figure_href(id, file)), common::escapeXml(file.substr(0, file.size() - 4)));
      }
    }
    table += "<td>" + figures + "</td></tr>\n";
  }
  table += "</tbody></table>\n";

  std::string statuses;
  for (const auto& [status, count] : by_status) statuses += fmt::format("{}{} {}", statuses.empty() ? "" : ", ", count, common::escapeXml(status));
  // The campaign's name, from report.md's first line ("# Campaign NAME"), else the folder's.
  std::string title = root.filename().string();
  if (title.empty()) title = root.parent_path().filename().string();
  std::error_code ec;
  if (fs::is_regular_file(root / "report.md", ec)) {
    const std::string report = common::readFile((root / "report.md").string(), kMaxCsvBytes);
    const std::string first = report.substr(0, report.find('\n'));
    if (first.rfind("# Campaign ", 0) == 0 && first.size() > 11) title = first.substr(11);
  }
  return fmt::format(R"(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<link rel="icon" href="data:,">
<title>quadtrack campaign: {0}</title>
<style>
  body {{ font: 13px sans-serif; color: #222; margin: 12px; }}
  table {{ border-collapse: collapse; }}
  th, td {{ padding: 2px 8px; border-bottom: 1px solid #ddd; text-align: left; }}
  th {{ cursor: pointer; background: #f4f4f4; position: sticky; top: 0; }}
  th.up::after {{ content: " \25B2"; }}
  th.down::after {{ content: " \25BC"; }}
  td[data-value] {{ text-align: right; font-variant-numeric: tabular-nums; }}
  td.status-ok {{ color: #2ca02c; }}
  td.status-failed, td.status-crashed, td.status-timed_out {{ color: #d62728; }}
  img.histogram {{ width: 480px; margin-right: 12px; }}
</style>
</head>
<body>
<h1>Campaign {0}</h1>
<p>{1} runs: {2}. A run's name opens its replay; a heading sorts by its column.</p>
<div>{3}{4}</div>
{5}<script>{6}</script>
</body>
</html>
)",
                     common::escapeXml(title), rows.size() - 1, statuses, histogram(root / "error_hist.svg", "mean tracking error per run"),
                     histogram(root / "visible_hist.svg", "visible fraction per run"), table, kSortScript);
}

}  // namespace quadtrack::viewer
