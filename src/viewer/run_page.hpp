#pragma once
// The replay page of a run folder: one self-contained HTML file, the run's files and the
// bundled viewer script (src/viewer/web, bundled at build time) inlined, which opens from
// disk with no server and no network (`quadtrack view RUN_DIR --export FILE.html`) and is
// what `quadtrack view RUN_DIR` serves.

#include <string>
#include <vector>

namespace quadtrack::viewer {

/// Where the page's template (page.html) and bundled script (viewer.js) are.
struct ViewerAssets {
  std::string page_template_path;
  std::string script_path;
};

/// The assets of this build (its build tree's `viewer/` folder).
ViewerAssets builtViewerAssets();

/// The run files the page reads, in the order it inlines them.
const std::vector<std::string>& runPageFiles();

/// The page of the run in `run_folder`. Throws common::InputError naming the file that is
/// missing, unreadable or malformed (world.json and summary.json not JSON objects, fewer
/// than 2 samples in timeseries.csv or uav_truth.tum, a bad trajectories.jsonl line), or
/// the asset, or a bad images.csv line or image. When the run recorded the tag camera's
/// images (images.csv and images/, `run --record-images`), the page shows them.
std::string runPageHtml(const std::string& run_folder, const ViewerAssets& assets);

/// Script text safe inside a <script> element: every "</" written "<\/" and "<!--" written
/// "<\!--" (the same text to JavaScript, where they can only occur inside literals).
std::string escapeForScript(const std::string& text);

/// JSON text safe inside a <script> element: every "<" written "\u003c" (the same JSON:
/// outside its strings JSON has no "<").
std::string escapeJsonForScript(const std::string& json);

}  // namespace quadtrack::viewer
