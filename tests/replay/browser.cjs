// Drives headless Chromium over playwright-core for tests/replay_browser.rs: opens a
// replay.html from file:// and reports, as one JSON object on stdout, what the test checks.
//
// usage: NODE_PATH=DIR/node_modules node browser.cjs CHROMIUM PAGE.html OUT_DIR [T...]
// Without times: loads the page at #t=0, 30, 60 (screenshots into OUT_DIR), reloads at #t=30,
// plays, pauses and moves the slider. With times: only the page's state at each of them
// (`probes`). Prints one JSON object: console messages, requests, page errors and states.
'use strict';
const { chromium } = require('playwright-core');

(async () => {
const report = { console: [], requests: [], pageErrors: [], views: {}, probes: [] };
const [chromiumPath, pagePath, outDir, ...probeTimes] = process.argv.slice(2);
const url = 'file://' + pagePath;
const browser = await chromium.launch({
  executablePath: chromiumPath,
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
});
try {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const page = await context.newPage();
  page.on('console', (m) => report.console.push({ type: m.type(), text: m.text() }));
  page.on('pageerror', (e) => report.pageErrors.push(String(e)));
  page.on('request', (r) => report.requests.push(r.url()));
  const ready = () => page.waitForFunction(() => window.replayState && window.replayState.ready, null, { timeout: 20000 });
  const state = () => page.evaluate(() => JSON.parse(JSON.stringify(window.replayState)));

  const seek = async (t) => {
    await page.evaluate((t) => { location.hash = 't=' + t; }, t);
    await page.waitForFunction((t) => Math.abs(window.replayState.t - Math.min(t, window.replayState.duration)) < 1e-9, t);
    // Two animation frames: the page has drawn the new time.
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  };
  await page.goto(url + '#t=0', { waitUntil: 'load' });
  await ready();
  if (probeTimes.length) {
    for (const t of probeTimes.map(Number)) { await seek(t); report.probes.push(await state()); }
  } else {
  for (const t of [0, 30, 60]) {
    // A new address in the same page: the page follows the hash (hashchange).
    await seek(t);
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
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  report.afterSlider = await state();
  report.afterSliderHash = await page.evaluate(() => location.hash);
  }
} catch (e) {
  report.failure = String(e && e.stack || e);
} finally {
  await browser.close();
}
process.stdout.write(JSON.stringify(report) + '\n');
})().catch((e) => { console.error(e); process.exit(2); });
