// The live view end to end: a real pinholed on a loopback port, the page in
// headless Chromium (playwright-core driving the system's browser).
//   node live_view_e2e.mjs --pinholed BIN --source DIR --node-modules DIR --out DIR [--chromium BIN]
// Screenshots and figures.json go to --out. Exits non-zero on the first failed check.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import { cpSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const arg = (name, fallback) => {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? process.argv[i + 1] : fallback;
};
const pinholed = arg('pinholed');
const source = arg('source');
const out = arg('out');
const chromiumPath = arg('chromium', '/usr/bin/chromium');
// A sanitizer build (make test-asan): every step and every check of the numbers runs, and the
// daemon must exit clean; the bounds on wall time are speed claims of the plain build, so there
// they are measured and logged but not held (an ASan daemon needs several times the CPU).
const sanitized = process.argv.includes('--sanitized');
const checkSpeed = (ok, what) => (sanitized ? log(`${ok ? 'ok' : 'over'}: ${what} (figure only: sanitizer build)`)
                                             : check(ok, what));
const { chromium } = createRequire(path.join(path.resolve(arg('node-modules')), 'noop.js'))('playwright-core');
mkdirSync(out, { recursive: true });

const figures = {};
const started = Date.now();
const log = (...a) => console.log(`[${((Date.now() - started) / 1000).toFixed(1)} s]`, ...a);
function check(ok, what) {
  if (!ok) throw new Error(`check failed: ${what}`);
  log(`ok: ${what}`);
}

// pinholed on any free port, in a state dir of its own.
const state = mkdtempSync(path.join(os.tmpdir(), 'pinhole-live-view-'));
const daemons = [];
async function startDaemon(name, profile, extra = []) {
  const portFile = path.join(state, `${name}.port`);
  daemons.push(spawn(pinholed, ['--hardware', profile, '--listen', '127.0.0.1:0', '--port-file', portFile,
                                '--state-dir', path.join(state, name), '--log-level', 'warn', ...extra],
                     { stdio: ['ignore', 'inherit', 'inherit'] }));
  for (let i = 0; i < 400 && !existsSync(portFile); ++i) await new Promise((r) => setTimeout(r, 50));
  if (!existsSync(portFile)) throw new Error(`pinholed (${name}) did not start: its messages are above`);
  return `http://127.0.0.1:${readFileSync(portFile, 'utf8').trim()}`;
}
let browser;
let watchers;
const launch = () => chromium.launch({
  executablePath: chromiumPath,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking'],
});
try {
  const base = await startDaemon('fast', path.join(source, 'config/hardware/sim.yaml'));
  // Every API call of the test gives up after 30 s, so a daemon that stops answering fails it at once.
  const api = async (p, options, at = base) =>
    (await fetch(at + p, { signal: AbortSignal.timeout(30000), ...options })).json();
  const submit = (text, at = base) => api('/api/v1/scans', { method: 'POST', body: text,
                                                             headers: { 'Content-Type': 'application/yaml' } }, at);
  const waitFor = async (what, predicate, timeoutMs = 120000) => {
    const until = Date.now() + timeoutMs;
    for (;;) {
      const value = await predicate();
      if (value) return value;
      if (Date.now() > until) throw new Error(`timed out waiting for ${what}`);
      await new Promise((r) => setTimeout(r, 100));
    }
  };

  browser = await launch();
  // First load: bytes over the wire, and the time from the navigation's start until the page
  // shows the daemon's state (the page's own mark; the browser's renderer is started beforehand).
  // Three first loads, each in a fresh context (nothing cached): the best of them, so that a
  // moment of other work on the machine is not taken for the page's time.
  let context;
  let page;
  figures.first_render_ms_each = [];
  for (let i = 0; i < 3; ++i) {
    await context?.close();
    context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    page = await context.newPage();
    await page.goto('about:blank');
    await page.goto(base + '/');
    await page.waitForFunction(() => performance.getEntriesByName('pinhole-first-state').length > 0);
    await page.waitForFunction(() => document.getElementById('daemon').textContent.includes('sim-confocal'));
    figures.first_render_ms_each.push(
      await page.evaluate(() => performance.getEntriesByName('pinhole-first-state')[0].startTime));
  }
  figures.first_render_ms = Math.min(...figures.first_render_ms_each);
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  let firstLoadBytes = 0;
  figures.first_contentful_paint_ms = await page.evaluate(
    () => performance.getEntriesByType('paint').find((p) => p.name === 'first-contentful-paint')?.startTime);
  await page.waitForLoadState('networkidle');
  // What the browser fetched: the page, its assets and the API's first answers.
  const timings = await page.evaluate(() => [...performance.getEntriesByType('navigation'),
                                             ...performance.getEntriesByType('resource')].map((e) => ({
    name: e.name.replace(location.origin, ''), bytes: e.transferSize, start: Math.round(e.startTime),
    end: Math.round(e.responseEnd) })));
  figures.first_load = timings;
  figures.first_load_bytes = timings.reduce((sum, t) => sum + t.bytes, 0);
  firstLoadBytes = figures.first_load_bytes;
  check(figures.first_load_bytes < 1024 * 1024, `first load ${firstLoadBytes} bytes < 1 MB`);
  checkSpeed(figures.first_render_ms < 1000,
        `rendered with the daemon's state in ${figures.first_render_ms.toFixed(0)} ms < 1 s (best of three first loads)`);
  await page.screenshot({ path: path.join(out, '01-empty.png') });

  // The dual-pass example, its channel writing meshes for the 3-D view, and settling 25 ms
  // instead of 2 at each slice: the simulator renders a pass in a second, too fast for a
  // click to be sure to land in pass 1 on a busy machine.
  const dual = readFileSync(path.join(source, 'config/scans/bead-dual-pass.yaml'), 'utf8')
    .replace('      iso: auto\n', '      iso: auto\n      mesh: true\n')
    .replace('settle: {time_ms: 2,', 'settle: {time_ms: 25,');
  await page.fill('#plan-text', dual);
  await page.click('#plan-submit');
  await page.waitForFunction(() => document.getElementById('scan-state').textContent === 'running');
  const progress = () => page.textContent('#progress-text');
  const frameOf = (t) => Number(/frame (\d+) of/.exec(t)?.[1] ?? 0);
  const p1 = await waitFor('progress in pass 1', async () => {
    const t = await progress();
    return frameOf(t) > 0 && t.includes('pass 1 of 2') ? t : null;
  });
  // Past the bead's lower half in pass 1, the page pauses the scan: the provisional
  // measurement takes only idle cores, and a paused engine leaves one free on any machine.
  const p2 = await waitFor('pass 1 past the bead\'s middle', async () => {
    const t = await progress();
    return frameOf(t) >= 16 ? t : null;
  });
  await page.click('#pause');
  await page.waitForFunction(() => document.getElementById('scan-state').textContent === 'paused');
  check((await progress()).includes('pass 1 of 2'), 'paused in pass 1');
  check(frameOf(p2) > frameOf(p1), `progress advances (${p1} -> ${p2})`);
  const liveInPass1 = await waitFor('live volumes in pass 1', async () => page.evaluate(() => {
    const row = document.querySelector('#objects tbody tr[data-provisional="true"]');
    const text = document.getElementById('progress-text').textContent;
    return row && Number(row.dataset.volume) > 0 && text.includes('pass 1 of 2') ? { volume: row.dataset.volume, text } : null;
  }), 60000);
  check(true, `provisional live volume ${Number(liveInPass1.volume).toFixed(1)} um3 during pass 1 (${liveInPass1.text})`);
  // While paused it catches up (every slice seen measured) as fast as idle cores let it:
  // a few seconds alone on the machine; the figure says how far it got.
  const provisional = () => page.evaluate(() => {
    const t = document.getElementById('objects').dataset;
    const row = document.querySelector('#objects tbody tr[data-provisional="true"]');
    return { volume: Number(row?.dataset.volume), slabs: Number(t.provisionalSlabs), slices: Number(t.provisionalSlices) };
  });
  await waitFor('the provisional measurement to catch up', async () => {
    const p = await provisional();
    return p.slabs >= p.slices - 1;
  }, 15000).catch(() => {});
  Object.assign(figures, { provisional_when_paused: await provisional() });
  log(`provisional while paused: ${JSON.stringify(figures.provisional_when_paused)}`);
  await page.screenshot({ path: path.join(out, '02-pass-1-provisional.png') });
  await page.click('#resume');
  await page.waitForFunction(() => document.getElementById('scan-state').textContent === 'running');
  await waitFor('pass 2', async () => (await progress()).includes('pass 2 of 2'));
  await page.screenshot({ path: path.join(out, '03-pass-2.png') });

  // Done: the table's final numbers are the API's, to the bit.
  await page.waitForFunction(() => document.getElementById('scan-state').textContent === 'done', null,
                             { timeout: 180000 });
  await page.waitForSelector('#objects tbody tr[data-final="true"]');
  const id = await page.textContent('#scan-title');
  const status = await api(`/api/v1/scans/${id}`);
  const finals = status.measurements.red.final.objects;
  const rows = await page.$$eval('#objects tbody tr[data-final="true"]',
                                 (rs) => rs.map((r) => ({ id: Number(r.dataset.object), volume: Number(r.dataset.volume),
                                                          area: Number(r.dataset.area) })));
  check(rows.length === finals.length && finals.length > 0, `${rows.length} final rows for ${finals.length} objects`);
  for (const o of finals) {
    const row = rows.find((r) => r.id === o.id);
    check(row && row.volume === o.volume_um3 && row.area === o.area_um2,
          `object ${o.id}: page ${row?.volume} um3 ${row?.area} um2 = API ${o.volume_um3} um3 ${o.area_um2} um2`);
  }
  figures.dual_pass_volume_um3 = finals[0].volume_um3;
  await page.screenshot({ path: path.join(out, '04-done.png') });

  // The 3-D view of the surfaces.
  await page.click('#open-3d');
  await page.waitForSelector('#view3d[data-ready="true"] canvas', { timeout: 30000 });
  const box = await page.locator('#view3d canvas').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 80, box.y + box.height / 2 + 20, { steps: 5 });
  await page.mouse.up();
  await page.screenshot({ path: path.join(out, '05-surfaces.png') });
  // A small laptop's screen: the same page at 1024 x 640.
  await page.setViewportSize({ width: 1024, height: 640 });
  await page.screenshot({ path: path.join(out, '05-surfaces-1024x640.png') });
  await page.setViewportSize({ width: 1280, height: 800 });

  // A plan with an error: shown at its line and column.
  const bad = dual.replace('slices: 140', 'slices: lots');
  const badLine = bad.split('\n').findIndex((l) => l.includes('slices: lots')) + 1;
  await page.fill('#plan-text', bad);
  await page.click('#plan-submit');
  await page.waitForSelector('#plan-error:not([hidden])');
  const shown = await page.textContent('#plan-error .error-where');
  check(shown.startsWith(`line ${badLine}, column`), `error shown at its line: "${shown}"`);
  check(await page.$eval('#plan-error mark', (m) => m.textContent.includes('slices: lots')), 'the bad line is marked');
  await page.screenshot({ path: path.join(out, '06-plan-error.png') });

  // A second scan, cancelled from the page.
  await page.fill('#plan-text', readFileSync(path.join(source, 'config/scans/bead-single-pass.yaml'), 'utf8'));
  await page.click('#plan-submit');
  await page.waitForFunction(() => document.getElementById('scan-state').textContent === 'running' &&
                                   document.getElementById('scan-title').textContent.includes('bead-single-pass'));
  await page.click('#cancel');
  await page.waitForFunction(() => document.getElementById('scan-state').textContent === 'cancelled', null,
                             { timeout: 60000 });
  check(true, 'second scan cancelled');
  await page.screenshot({ path: path.join(out, '07-cancelled.png') });
  check(errors.length === 0, `no script errors on the page (${errors.join('; ')})`);

  // A daemon with a token: the page asks once, keeps it for the tab, never puts it in a URL.
  const tokenFile = path.join(state, 'token.txt');
  writeFileSync(tokenFile, 'a-token-for-the-test\n', { mode: 0o600 });
  const guarded = await startDaemon('token', path.join(source, 'config/hardware/sim.yaml'), ['--token-file', tokenFile]);
  const tab = await context.newPage();
  const urls = [];
  tab.on('request', (r) => urls.push(r.url()));
  await tab.goto(guarded + '/');
  await tab.waitForSelector('#token-dialog:not([hidden])');
  await tab.screenshot({ path: path.join(out, '07-token.png') });
  await tab.fill('#token-input', 'a-token-for-the-test');
  await tab.click('#token-form button');
  await tab.waitForFunction(() => document.getElementById('daemon').textContent.includes('sim-confocal'));
  await tab.reload();
  await tab.waitForFunction(() => document.getElementById('daemon').textContent.includes('sim-confocal'));
  check(await tab.$eval('#token-dialog', (d) => d.hidden), 'the token is asked once per tab');
  check(urls.every((u) => !u.includes('a-token-for-the-test')), 'the token is in no URL');
  await tab.close();

  // Twenty open pages: the same numbers, the scan no slower. On a simulator paced like the
  // instrument (a frame takes as long as on the real one), so the scan leaves the cores to the
  // pages as a real scan does: a copy of config/ whose sim.yaml says realtime: true.
  const paced = path.join(state, 'config');
  cpSync(path.join(source, 'config'), paced, { recursive: true });
  const profile = path.join(paced, 'hardware/sim.yaml');
  writeFileSync(profile, readFileSync(profile, 'utf8').replace('realtime: false', 'realtime: true'));
  const pacedBase = await startDaemon('paced', profile);
  // The clients stand in for browsers on other computers: this process and the browser it
  // starts for them run at nice 19 from here on, the daemons (started before) at the usual
  // priority, so what the scan loses is the daemon's own work for them, not the clients' CPU.
  os.setPriority(process.pid, 19);
  const quick = readFileSync(path.join(source, 'config/scans/bead-quick.yaml'), 'utf8');
  // CPU time (user + system, s) the paced daemon has used so far, from /proc.
  const pacedPid = daemons[daemons.length - 1].pid;
  const daemonCpuS = () => {
    const fields = readFileSync(`/proc/${pacedPid}/stat`, 'utf8').split(') ')[1].split(' ');
    return (Number(fields[11]) + Number(fields[12])) / 100;
  };
  const timed = async (watchers = () => {}) => {
    const cpu0 = daemonCpuS();
    const s = await submit(quick, pacedBase);
    const stop = watchers(s.id);
    const done = await waitFor('the quick scan', async () => {
      const st = await api(`/api/v1/scans/${s.id}`, undefined, pacedBase);
      return ['done', 'failed', 'cancelled'].includes(st.state) ? st : null;
    });
    await stop?.();
    return { ms: Date.parse(done.finished_at) - Date.parse(done.started_at), cpu_s: daemonCpuS() - cpu0,
             objects: JSON.stringify(done.measurements.red.final.objects) };
  };
  const alone = [await timed(), await timed()];
  const best = (runs) => Math.min(...runs.map((r) => r.ms));
  // First twenty clients that ask what a page asks (its event stream, the latest frame twice a
  // second, the list and health every 3 s) without a browser: what serving them costs the daemon.
  const pageLike = (id) => {
    const abort = new AbortController();
    const loops = [];
    for (let i = 0; i < 20; ++i) {
      loops.push((async () => {
        const events = await fetch(`${pacedBase}/api/v1/scans/${id}/events`, { signal: abort.signal });
        for await (const _ of events.body) { /* read as a page does */ }
      })().catch(() => {}));
      loops.push((async () => {
        for (let n = 0; !abort.signal.aborted; ++n) {
          await fetch(`${pacedBase}/api/v1/scans/${id}/frames/latest?channel=red`, { signal: abort.signal })
            .then((r) => r.arrayBuffer()).catch(() => {});
          if (n % 6 === 0) {
            await fetch(`${pacedBase}/api/v1/scans?order=desc&limit=30`, { signal: abort.signal })
              .then((r) => r.json()).catch(() => {});
            await fetch(`${pacedBase}/api/v1/health`, { signal: abort.signal }).then((r) => r.json()).catch(() => {});
          }
          await new Promise((r) => setTimeout(r, 500));
        }
      })());
    }
    return async () => { abort.abort(); await Promise.all(loops); };
  };
  const clients = [await timed(pageLike), await timed(pageLike)];
  figures.quick_scan_ms_twenty_clients = clients.map((r) => r.ms);
  figures.daemon_cpu_s_alone = alone.map((r) => r.cpu_s);
  figures.daemon_cpu_s_twenty_clients = clients.map((r) => r.cpu_s);
  figures.twenty_clients_slowdown_pct = 100 * (best(clients) / best(alone) - 1);
  log(`twenty page-like clients: ${figures.twenty_clients_slowdown_pct.toFixed(1)} %`);
  check(clients.every((r) => r.objects === alone[0].objects), 'twenty clients: the same numbers to the bit');
  // On a machine of its own the figure is the daemon's work for the clients; beside other
  // work (a parallel build) it is mostly the share of the cores that work takes, hence the bound.
  checkSpeed(figures.twenty_clients_slowdown_pct < 15, 'twenty page-like clients slow the paced scan by less than 15 %');
  await browser.close();
  browser = null;
  watchers = await launch();
  const watching = await watchers.newContext({ viewport: { width: 1280, height: 800 } });
  const pages = [];
  for (let i = 0; i < 20; ++i) {
    const p = await watching.newPage();
    await p.goto(pacedBase + '/');
    pages.push(p);
  }
  const watched = [await timed(), await timed()];
  figures.quick_scan_ms_alone = alone.map((r) => r.ms);
  figures.quick_scan_ms_twenty_pages = watched.map((r) => r.ms);
  figures.daemon_cpu_s_twenty_pages = watched.map((r) => r.cpu_s);
  figures.twenty_pages_slowdown_pct = 100 * (best(watched) / best(alone) - 1);
  check([...alone, ...watched].every((r) => r.objects === alone[0].objects), 'twenty pages: the same numbers to the bit');
  await pages[0].screenshot({ path: path.join(out, '08-one-of-twenty.png') });
  log(`twenty pages: ${figures.twenty_pages_slowdown_pct.toFixed(1)} % (best of two each)`);
  // Twenty browsers on the instrument's own two cores take CPU from it; the bound is loose.
  checkSpeed(figures.twenty_pages_slowdown_pct < 15, 'twenty headless pages on the same machine slow the paced scan by less than 15 %');
} catch (e) {
  for (const p of browser?.contexts()[0]?.pages().slice(0, 1) ?? []) {
    await p.screenshot({ path: path.join(out, 'failure.png') }).catch(() => {});
  }
  throw e;
} finally {
  writeFileSync(path.join(out, 'figures.json'), JSON.stringify(figures, null, 2) + '\n');
  log('figures', JSON.stringify(figures));
  // Each step bounded, so a browser or daemon that does not go cannot hold the test up.
  const within = async (ms, what, promise) => {
    let timer;
    await Promise.race([promise, new Promise((r) => {
      timer = setTimeout(() => { log(`${what}: not done in ${ms} ms`); r(); }, ms);
    })]);
    clearTimeout(timer);
  };
  await within(15000, 'closing the browser', browser?.close());
  await within(15000, 'closing the twenty pages\' browser', watchers?.close());
  for (const d of daemons) {
    const exited = new Promise((r) => (d.exitCode !== null || d.signalCode !== null ? r() : d.once('exit', r)));
    d.kill('SIGTERM');
    await within(10000, `pinholed ${d.pid} to stop`, exited);
    if (d.exitCode === null && d.signalCode === null) d.kill('SIGKILL');
  }
  rmSync(state, { recursive: true, force: true });
}
// A daemon stopped by SIGTERM exits 0; anything else (a sanitizer's report under
// make test-asan, a crash, a hang) fails the test, with its messages above.
for (const d of daemons) {
  check(d.exitCode === 0, `pinholed ${d.pid} exited 0 on SIGTERM (exit ${d.exitCode}, signal ${d.signalCode})`);
}
console.log('1 passed, 0 failed');
