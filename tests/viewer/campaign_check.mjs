// Drives Debian's Chromium (headless, through playwright-core) over a campaign's index page and
// checks it against the campaign's own campaign.csv. Usage:
//   node campaign_check.mjs URL CAMPAIGN_DIR [--offline] [--screenshot FILE.png]
// URL is the served index (http://127.0.0.1:PORT/) or an exported one (file:///...html).
// Prints one line per check; exits 1 when a check fails.

import { readFileSync } from "node:fs";
import { join } from "node:path";

import { openPage } from "./headless_chromium.mjs";

const [url, campaignDir, ...flags] = process.argv.slice(2);
const offline = flags.includes("--offline");
const screenshotAt = flags.indexOf("--screenshot");
const screenshot = screenshotAt >= 0 ? flags[screenshotAt + 1] : null;

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok" : "FAILED"}: ${what}`);
  if (!ok) failures += 1;
}

// campaign.csv's rows (RFC 4180: summary arrays are quoted JSON with commas), parsed here
// independently of the page, for its ids and mean errors.
function csvRecords(text) {
  const records = [[]];
  let field = "";
  let quoted = false;
  for (let i = 0; i < text.length; ++i) {
    const c = text[i];
    if (quoted && c === '"' && text[i + 1] === '"') { field += '"'; ++i; }
    else if (c === '"') quoted = !quoted;
    else if (!quoted && c === ",") { records.at(-1).push(field); field = ""; }
    else if (!quoted && c === "\n") { records.at(-1).push(field); field = ""; records.push([]); }
    else field += c;
  }
  return records.filter((record) => record.length > 1);
}
const [header, ...rows] = csvRecords(readFileSync(join(campaignDir, "campaign.csv"), "utf8"));
const idColumn = header.indexOf("id");
const errorColumn = header.indexOf("tracking_error_xy.mean");
const ids = rows.map((row) => row[idColumn]);
const errors = new Map(rows.map((row) => [row[idColumn], Number(row[errorColumn])]));

const { browser, page, consoleErrors } = await openPage({ offline });

await page.goto(url);
await page.waitForFunction(() => window.quadtrackCampaign !== undefined, null, { timeout: 30000 });
const shownIds = await page.evaluate(() => window.quadtrackCampaign.column("id"));
check(JSON.stringify(shownIds) === JSON.stringify(ids), `the table lists campaign.csv's ${ids.length} runs in its order`);

// A click on the mean error's heading sorts by it, a second click reverses.
const heading = page.locator('th[data-key="tracking_error_xy.mean"]');
await heading.click();
const ascending = (await page.evaluate(() => window.quadtrackCampaign.column("id"))).map((id) => errors.get(id));
await heading.click();
const descending = (await page.evaluate(() => window.quadtrackCampaign.column("id"))).map((id) => errors.get(id));
const sortedUp = [...ascending].sort((a, b) => a - b);
check(JSON.stringify(ascending) === JSON.stringify(sortedUp) && JSON.stringify(descending) === JSON.stringify([...sortedUp].reverse()),
      `a click on "mean error" sorts the runs by campaign.csv's mean error, a second reverses (${ascending.join(" ")})`);
if (screenshot) await page.screenshot({ path: screenshot, fullPage: true });

// Every run links to its replay, and the first one opens: the replay page is drawn.
const links = await page.evaluate(() => Array.from(document.querySelectorAll("#runs tbody tr td:first-child a"), (a) => a.href));
check(links.length === ids.length, `each of the ${ids.length} runs links to its replay (${links.length} links)`);
if (links.length > 0) {
  await page.goto(links[0]);
  const opened = await page.waitForFunction(() => window.quadtrackViewer && window.quadtrackViewer.frames > 2, null, { timeout: 30000 })
    .then(() => true, () => false);
  check(opened, `the first run's link opens its replay page (${links[0]})`);
}
check(consoleErrors.length === 0, `no console error${consoleErrors.length ? ": " + consoleErrors.join(" | ") : ""}`);
await browser.close();
process.exit(failures === 0 ? 0 : 1);
