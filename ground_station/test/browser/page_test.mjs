// Drives the ground station's page in Debian's Chromium (headless, through playwright-core)
// and prints what it saw as one JSON object on stdout (also OUTDIR/page_test.json):
//   node ground_station/test/browser/page_test.mjs URL OUTDIR [--restart-handshake]
// With --restart-handshake it ends with a reconnect check: it prints "STOP_NODE" and waits
// for a line on stdin (the caller stopped the node), checks the page says so, prints
// "START_NODE", waits for a line (the node is back) and checks the page reconnects alone.
// It only observes and clicks; the verdicts against the virtual board's truth and
// counters are the rostest's (page_test.py), which knows the ROS side.
// Exit code: 0 when the run went through (the JSON says what happened), 1 when it could not
// (browser did not start, page did not load, a wait timed out: "error" in the JSON).
import { createRequire } from 'node:module';
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { createInterface } from 'node:readline';

const require = createRequire(new URL('../../www/package.json', import.meta.url));
const { chromium } = require('playwright-core');

const [url, outDir] = process.argv.slice(2);
if (!url || !outDir) {
  console.error('usage: node page_test.mjs URL OUTDIR');
  process.exit(2);
}
mkdirSync(outDir, { recursive: true });

const out = {
  url, console_errors: [], page_errors: [], failed_requests: [], bad_responses: [],
  samples: [], rates: {}, commands: {}, record: {}, perf: {}, reconnect: null,
};
const stdinLines = createInterface({ input: process.stdin })[Symbol.asyncIterator]();
const handshake = async (word) => {
  process.stdout.write(word + '\n');
  const { done } = await stdinLines.next();
  if (done) throw new Error(`stdin closed while waiting after ${word}`);
};
let phase = 'main';
const wall = () => Date.now() / 1000;   // same clock as the test's ROS time (no sim time)
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function main() {
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking'],
  });
  try {
    const context = await browser.newContext({ viewport: { width: 1500, height: 1250 } });
    const page = await context.newPage();
    page.on('console', (m) => {
      if (m.type() !== 'error') return;
      // a node that is down makes Chromium log the failed reconnects: expected then
      (phase === 'main' ? out.console_errors : out.reconnect.console_errors).push(m.text());
    });
    page.on('pageerror', (e) => out.page_errors.push(String(e)));
    page.on('requestfailed', (r) => {
      if (phase === 'main') out.failed_requests.push(`${r.url()} ${r.failure() && r.failure().errorText}`);
    });
    page.on('response', (r) => { if (phase === 'main' && r.status() >= 400) out.bad_responses.push(`${r.status()} ${r.url()}`); });
    const cdp = await context.newCDPSession(page);
    await cdp.send('Performance.enable');

    const t0 = performance.now();
    await page.goto(url, { waitUntil: 'load', timeout: 15000 });
    out.perf.load_ms = await page.evaluate(() => {
      const n = performance.getEntriesByType('navigation')[0];
      return n ? n.loadEventEnd - n.startTime : null;
    });
    await page.waitForFunction(() => window.groundStation && window.groundStation.renders > 0, null, { timeout: 15000 });
    out.perf.first_state_ms = performance.now() - t0;
    out.hello = await page.evaluate(() => window.groundStation.hello);
    out.connection_badge = await page.textContent('#conn');

    // What the page shows, twice a second for 6 s at the node's default rate.
    const readDom = () => page.evaluate(() => {
      const t = (id) => document.getElementById(id).textContent;
      return {
        wall: Date.now() / 1000,
        stamp: parseFloat(document.getElementById('attitude-table').dataset.stamp),
        rpy: [t('att-roll'), t('att-pitch'), t('att-yaw')].map(parseFloat),
        raw: [t('raw-roll'), t('raw-pitch'), t('raw-yaw')].map(parseFloat),
        board: {
          rpy: [t('board-roll'), t('board-pitch'), t('board-yaw')].map(parseFloat),
          alt: parseFloat(t('alt-board')), fix_alt: parseFloat(t('board-fix-alt')),
          lat: parseFloat(t('board-lat')), lon: parseFloat(t('board-lon')),
        },
        gps: {
          time: t('gps-time'), lat: parseFloat(t('gps-lat')), lon: parseFloat(t('gps-lon')),
          alt: parseFloat(t('gps-alt')), sats: t('gps-sats'), dop: t('gps-dop'), quality: t('gps-quality'),
          speed: t('gps-speed'), course: t('gps-course'),
        },
        driver_level: t('driver-level'),
        counters: document.getElementById('driver-counters').rows.length,
      };
    });
    for (let i = 0; i < 12; i++) {
      out.samples.push(await readDom());
      await sleep(500);
    }
    // /api/state beside the page, for the record (the test compares the page with truth)
    out.api_state = await page.evaluate(async () => (await fetch('/api/state')).json());

    // Refresh rate: messages per second received at 1 Hz and at 50 Hz.
    const measure = async (seconds) => {
      const a = await page.evaluate(() => ({ s: window.groundStation.states, r: window.groundStation.renders, t: performance.now() }));
      const m0 = await cdp.send('Performance.getMetrics');
      await sleep(seconds * 1000);
      const b = await page.evaluate(() => ({ s: window.groundStation.states, r: window.groundStation.renders, t: performance.now() }));
      const m1 = await cdp.send('Performance.getMetrics');
      const metric = (m, name) => (m.metrics.find((x) => x.name === name) || {}).value;
      const dt = (b.t - a.t) / 1000;
      return {
        states_per_s: (b.s - a.s) / dt,
        renders_per_s: (b.r - a.r) / dt,
        main_thread_busy: (metric(m1, 'TaskDuration') - metric(m0, 'TaskDuration')) / dt,
        js_heap_used_mb: metric(m1, 'JSHeapUsedSize') / 1048576,
      };
    };
    await page.selectOption('#rate', '1');
    await sleep(2500);
    out.rates.hz1 = await measure(5);
    await page.selectOption('#rate', '50');
    await sleep(1500);
    out.rates.hz50 = await measure(5);
    out.perf.fps_at_50hz = out.rates.hz50.renders_per_s;
    out.perf.js_heap_used_mb = out.rates.hz50.js_heap_used_mb;
    out.perf.main_thread_busy_at_50hz = out.rates.hz50.main_thread_busy;
    await page.selectOption('#rate', '10');

    // Commands from the page: S0 (the board's "streaming stopped" comes back on the
    // console), then R1 alone on a quiet line (the board answers it with one D frame,
    // which the test counts on virtual_board/data_frames_sent), then S1 again.
    const results = () => page.evaluate(() => window.groundStation.commandResults.length);
    const click = async (frame) => {
      const n = await results();
      const at = wall();
      await page.click(`#command-panel button[data-frame="${frame}"]`);
      await page.waitForFunction((k) => window.groundStation.commandResults.length > k, n, { timeout: 10000 });
      const r = await page.evaluate(() => window.groundStation.commandResults.at(-1));
      return { clicked_wall: at, result_wall: wall(), result: r };
    };
    // Lines of the page's console that contain a text: counted before a click and waited
    // for after it (the node may replay older lines at connect).
    const consoleCount = (needle) => page.evaluate((s) => [...document.querySelectorAll('#console > div')]
      .filter((d) => d.textContent.includes(s)).length, needle);
    const consoleGrows = (needle, before, timeoutMs) => page.waitForFunction(
      ([s, k]) => [...document.querySelectorAll('#console > div')].filter((d) => d.textContent.includes(s)).length > k,
      [needle, before], { timeout: timeoutMs }).then(() => true, () => false);
    let before = await consoleCount('streaming stopped');
    out.commands.S0 = await click('S0');
    out.commands.S0.console_streaming_stopped = await consoleGrows('streaming stopped', before, 8000);
    await sleep(2500);  // frames in flight arrive, the board's 1 Hz count settles
    out.commands.quiet_from_wall = wall();
    out.commands.R1 = await click('R1');
    await sleep(2500);
    out.commands.quiet_to_wall = wall();
    before = await consoleCount('streaming 400Hz');
    out.commands.S1 = await click('S1');
    out.commands.S1.console_streaming = await consoleGrows('streaming 400Hz', before, 8000);
    out.commands.results_shown = await page.evaluate(() => document.getElementById('command-results').childElementCount);

    // R3 while streaming: the board's answer, decoded on the page.
    const answers = await page.evaluate(() => window.groundStation.commandAnswers.length);
    out.commands.R3 = await click('R3');
    out.commands.R3.answered = await page.waitForFunction(
      (k) => window.groundStation.commandAnswers.length > k, answers, { timeout: 8000 }).then(() => true, () => false);
    out.commands.R3.answer = await page.evaluate(() => window.groundStation.commandAnswers.at(-1) || null);
    out.commands.R3.shown = await page.evaluate(() => ({
      frame: document.getElementById('command-answer').dataset.frame || '',
      rpy: document.getElementById('answer-rpy').textContent,
      raw: document.getElementById('answer-raw').textContent,
    }));

    // The frame console: G, E, L ticked at first; ticking D shows data frames, unticking
    // hides them again while the GPS sentences stay.
    const visible = (code) => page.evaluate((c) => [...document.querySelectorAll(`#frames .code-${c}`)]
      .filter((d) => d.offsetParent !== null).length, code);
    out.frames = { d_before: await visible('D') };
    await page.check('input[name="frame-code"][value="D"]');
    out.frames.d_shown = await page.waitForFunction(() => document.querySelectorAll('#frames .code-D').length > 10,
      null, { timeout: 8000 }).then(() => true, () => false);
    out.frames.d_visible = await visible('D');
    out.frames.g_shown = await page.waitForFunction(() => document.querySelectorAll('#frames .code-G').length > 0,
      null, { timeout: 8000 }).then(() => true, () => false);
    out.frames.sample_d = await page.evaluate(() => (document.querySelector('#frames .code-D') || {}).textContent || '');
    await page.uncheck('input[name="frame-code"][value="D"]');
    await sleep(1000);
    out.frames.d_visible_after = await visible('D');
    out.frames.g_visible_after = await visible('G');
    out.frames.received = await page.evaluate(() => window.groundStation.frames);

    // Record start and stop.
    const recordClick = async () => {
      const n = await page.evaluate(() => window.groundStation.recordResults.length);
      await page.click('#record');
      await page.waitForFunction((k) => window.groundStation.recordResults.length > k, n, { timeout: 15000 });
      return page.evaluate(() => window.groundStation.recordResults.at(-1));
    };
    out.record.start = await recordClick();
    await sleep(6000);  // rosbag record (Python) takes a few seconds to subscribe on a busy machine
    out.record.button_while_on = await page.textContent('#record');
    out.record.stop = await recordClick();

    // Everything updating again, then the screenshot.
    await sleep(3000);
    out.samples_after = [await readDom()];
    out.console_lines = await page.evaluate(() => document.getElementById('console').childElementCount);
    out.perf.js_heap_used_mb_end = (await cdp.send('Performance.getMetrics')).metrics
      .find((x) => x.name === 'JSHeapUsedSize').value / 1048576;
    // the horizon is drawn (not one flat colour)
    out.horizon_colours = await page.evaluate(() => {
      const c = document.getElementById('horizon-filtered');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      const seen = new Set();
      for (let i = 0; i < d.length; i += 4 * 7) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      return seen.size;
    });
    out.screenshot = join(outDir, 'ground_station.png');
    await page.screenshot({ path: out.screenshot, fullPage: true });

    if (process.argv.includes('--restart-handshake')) {
      phase = 'reconnect';
      out.reconnect = { console_errors: [] };
      const connects = await page.evaluate(() => window.groundStation.connects);
      await handshake('STOP_NODE');
      await page.waitForFunction(() => document.getElementById('conn').textContent.startsWith('disconnected'), null, { timeout: 10000 });
      out.reconnect.badge_down = await page.textContent('#conn');
      await handshake('START_NODE');
      const t = performance.now();
      await page.waitForFunction((k) => window.groundStation.connects > k
        && document.getElementById('conn').textContent === 'connected', connects, { timeout: 20000 });
      const renders = await page.evaluate(() => window.groundStation.renders);
      await page.waitForFunction((k) => window.groundStation.renders > k + 5, renders, { timeout: 10000 });
      out.reconnect.seconds = (performance.now() - t) / 1000;
      out.reconnect.connects = await page.evaluate(() => window.groundStation.connects);
    }
  } finally {
    await browser.close();
  }
}

let code = 0;
try {
  await main();
} catch (e) {
  out.error = String(e && e.stack ? e.stack : e);
  code = 1;
}
const json = JSON.stringify(out);
writeFileSync(join(outDir, 'page_test.json'), json + '\n');
process.stdout.write(json + '\n');
process.exit(code);
