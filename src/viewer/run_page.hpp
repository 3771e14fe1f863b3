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
/// missing or unreadable (a run folder's, or an asset).
std::string runPageHtml(const std::string& run_folder, const ViewerAssets& assets);

/// `text` safe inside a <script> element: every "</" written "<\/" (the same string to
/// JSON and to JavaScript, where it can only occur inside a literal).
std::string escapeForScript(const std::string& text);

}  // namespace quadtrack::viewer
