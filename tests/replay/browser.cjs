// Drives headless Chromium over playwright-core for tests/replay_browser.rs: opens a
// replay.html from file:// and reports, as one JSON object on stdout, what the test checks.
//
// usage: NODE_PATH=DIR/node_modules node browser.cjs CHROMIUM PAGE.html OUT_DIR
// Prints {console: [...], requests: [...], views: {...}}; screenshots go to OUT_DIR.
'use strict';
const { chromium } = require('playwright-core');

(async () => {

const [chromiumPath, pagePath, outDir] = process.argv.slice(2);
const url = 'file://' + pagePath;
const browser = await chromium.launch({
  executablePath: chromiumPath,
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
});
const report = { console: [], requests: [], pageErrors: [], views: {} };
try {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const page = await context.newPage();
  page.on('console', (m) => report.console.push({ type: m.type(), text: m.text() }));
  page.on('pageerror', (e) => report.pageErrors.push(String(e)));
  page.on('request', (r) => report.requests.push(r.url()));
  const ready = () => page.waitForFunction(() => window.replayState && window.replayState.ready, null, { timeout: 20000 });
  const state = () => page.evaluate(() => JSON.parse(JSON.stringify(window.replayState)));

  const t0 = Date.now();
  await page.goto(url + '#t=0', { waitUntil: 'load' });
  await ready();
  report.loadMs = Date.now() - t0;
  for (const t of [0, 30, 60]) {
    // A new address in the same page: the page follows the hash (hashchange).
    await page.evaluate((t) => { location.hash = 't=' + t; }, t);
    await page.waitForFunction((t) => Math.abs(window.replayState.t - Math.min(t, window.replayState.duration)) < 1e-9, t);
    // Two animation frames: the page has drawn the new time.
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const file = `${outDir}/replay-t${t}.png`;
    await page.screenshot({ path: file });
    report.views[t] = { state: await state(), screenshot: file, hash: await page.evaluate(() => location.hash) };
  }
  // A fresh load at #t=30 opens paused there.
  await page.goto(url + '#t=30', { waitUntil: 'load' });
  await page.reload({ waitUntil: 'load' });
  await ready();
  report.opened30 = await state();
  // Play: time advances; pause: it stops, and the address follows.
  await page.click('#play');
  await page.waitForTimeout(1500);
  await page.click('#play');
  report.afterPlay = await state();
  report.afterPlayHash = await page.evaluate(() => location.hash);
  // The slider moves time and the address.
  await page.evaluate(() => {
    const s = document.getElementById('time');
    s.value = '12.5';
    s.dispatchEvent(new Event('input'));
  });
  report.afterSlider = await state();
  report.afterSliderHash = await page.evaluate(() => location.hash);
} catch (e) {
  report.failure = String(e && e.stack || e);
} finally {
  await browser.close();
}
process.stdout.write(JSON.stringify(report) + '\n');
})().catch((e) => { console.error(e); process.exit(2); });
