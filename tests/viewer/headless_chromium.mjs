// Debian's Chromium, headless, through playwright-core (from src/viewer/web's npm packages,
// QUADTRACK_VIEWER_NODE_MODULES), for the browser checks of the replay and campaign pages.

import { join } from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const { chromium } = require(join(process.env.QUADTRACK_VIEWER_NODE_MODULES, "playwright-core"));

/** A 1280x720 page in a fresh browser (network off when `offline`), collecting console errors
 *  and uncaught exceptions into `consoleErrors`; close `browser` when done. Software GL:
 *  the machine has no GPU. */
export async function openPage({ offline = false } = {}) {
  const browser = await chromium.launch({
    executablePath: process.env.QUADTRACK_CHROMIUM ?? "/usr/bin/chromium",
    // No GPU watchdog: on a loaded machine, SwiftShader's frames can outlast it, and its reset
    // of the GPU process loses the page's WebGL context.
    args: ["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
           "--disable-gpu-watchdog"],
  });
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, offline });
  const page = await context.newPage();
  const consoleErrors = [];
  page.on("console", (message) => { if (message.type() === "error") consoleErrors.push(message.text()); });
  page.on("pageerror", (error) => consoleErrors.push(String(error)));
  return { browser, page, consoleErrors };
}
