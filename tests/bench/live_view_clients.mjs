// What twenty open live-view pages cost a scan: the same plan scanned by one
// pinholed with no clients and with N clients, alternating (A B B A ...), and
// the ratio of each pair's wall time (the daemon's started_at to finished_at).
//   node live_view_clients.mjs --pinholed BIN --source DIR [--rounds 6] [--clients 20]
//        [--plan config/scans/bead-quick.yaml] [--unpaced] [--requests events,frames,polling]
//        [--out FILE.json] [--pages --node-modules DIR [--chromium BIN]]
// A client asks what a page asks (web/src/): the scan's event stream; after a
// slice event, the channel's latest frame, at most every 500 ms; the scan list
// and health every 3 s. The clients run at nice 19, standing in for browsers on
// other computers, so what the scan loses is the daemon's work for them. The
// simulator is paced like the instrument (realtime: true) unless --unpaced.
// With --pages the N followers are the live page itself, open in headless
// Chromium (playwright-core from DIR, the system browser), at nice 19 too.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import { cpSync, existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const arg = (name, fallback) => {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? process.argv[i + 1] : fallback;
};
const flag = (name) => process.argv.includes(`--${name}`);
const pinholed = arg('pinholed');
const source = arg('source');
const rounds = Number(arg('rounds', '6'));
const clientCount = Number(arg('clients', '20'));
const planFile = path.resolve(source, arg('plan', 'config/scans/bead-quick.yaml'));
// Which of a page's requests the clients make (all by default): to see what each costs.
const asks = new Set(arg('requests', 'events,frames,polling').split(','));
const realPages = flag('pages');
if (!pinholed || !source || (realPages && !arg('node-modules'))) {
  console.error('usage: node live_view_clients.mjs --pinholed BIN --source DIR [--rounds N] [--clients N]' +
                ' [--pages --node-modules DIR]');
  process.exit(2);
}

const state = mkdtempSync(path.join(os.tmpdir(), 'pinhole-live-clients-'));
const config = path.join(state, 'config');
cpSync(path.join(source, 'config'), config, { recursive: true });
const profile = path.join(config, 'hardware/sim.yaml');
if (!flag('unpaced')) {
  writeFileSync(profile, readFileSync(profile, 'utf8').replace('realtime: false', 'realtime: true'));
}
// The plan names its hardware relative to itself: read it from the copy, so it finds the paced profile.
const plan = readFileSync(path.join(config, path.relative(path.join(source, 'config'), planFile)), 'utf8')
  .replace(/^hardware: .*$/m, `hardware: ${profile}`);

const portFile = path.join(state, 'port');
const daemon = spawn(pinholed, ['--hardware', profile, '--listen', '127.0.0.1:0', '--port-file', portFile,
                                '--state-dir', path.join(state, 'daemon'), '--log-level', 'warn'],
                     { stdio: ['ignore', 'inherit', 'inherit'] });
for (let i = 0; i < 400 && !existsSync(portFile); ++i) await new Promise((r) => setTimeout(r, 50));
if (!existsSync(portFile)) throw new Error('pinholed did not start: its messages are above');
const base = `http://127.0.0.1:${readFileSync(portFile, 'utf8').trim()}`;
// From here this process (the clients) yields to the daemon.
os.setPriority(process.pid, 19);

const api = async (p, options) => (await fetch(base + p, { signal: AbortSignal.timeout(30000), ...options })).json();
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const daemonCpuS = () => {
  const fields = readFileSync(`/proc/${daemon.pid}/stat`, 'utf8').split(') ')[1].split(' ');
  return (Number(fields[11]) + Number(fields[12])) / 100;
};

// One page's requests for scan `id`, until stopped.
function client(id, channels, abort) {
  const signal = abort.signal;
  const fresh = new Set();
  let wake = null;
  const events = (async () => {
    if (!asks.has('events')) return;
    const res = await fetch(`${base}/api/v1/scans/${id}/events`, { signal });
    const decoder = new TextDecoder();
    for await (const chunk of res.body) {
      for (const m of decoder.decode(chunk, { stream: true }).matchAll(/event: slice\ndata: .*"channel":"([^"]*)"/g)) {
        fresh.add(m[1]);
      }
      wake?.();
    }
  })().catch(() => {});
  const frames = (async () => {
    while (!signal.aborted && asks.has('frames')) {
      // Without the event stream, as if every channel had a new slice each time.
      if (!asks.has('events')) for (const c of channels) fresh.add(c);
      if (!fresh.size) await new Promise((r) => { wake = r; signal.addEventListener('abort', r, { once: true }); });
      for (const channel of [...fresh]) {
        fresh.delete(channel);
        await fetch(`${base}/api/v1/scans/${id}/frames/latest?channel=${encodeURIComponent(channel)}`, { signal })
          .then((r) => r.arrayBuffer()).catch(() => {});
      }
      await sleep(500);
    }
  })();
  const polling = (async () => {
    while (!signal.aborted && asks.has('polling')) {
      await Promise.all([fetch(`${base}/api/v1/scans?order=desc&limit=30`, { signal }).then((r) => r.json()),
                         fetch(`${base}/api/v1/health`, { signal }).then((r) => r.json())]).catch(() => {});
      await sleep(3000);
    }
  })();
  return Promise.all([events, frames, polling]);
}

// Headless Chromium, started once; each watched scan opens its pages in a fresh context.
let browser = null;
if (realPages) {
  const { chromium } = createRequire(path.join(path.resolve(arg('node-modules')), 'noop.js'))('playwright-core');
  browser = await chromium.launch({
    executablePath: arg('chromium', '/usr/bin/chromium'),
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking'],
  });
}
// `n` live pages, loaded and showing the daemon's state before the scan starts (they then
// follow the scan that runs); the returned function closes them.
async function openPages(n) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  await Promise.all(Array.from({ length: n }, async () => {
    const page = await context.newPage();
    await page.goto(base + '/');
    await page.waitForFunction(() => !document.getElementById('daemon').textContent.startsWith('connecting'));
  }));
  return () => context.close();
}

// One scan of the plan with `n` clients following it.
async function scan(n) {
  const closePages = realPages && n ? await openPages(n) : null;
  const cpu0 = daemonCpuS();
  const s = await api('/api/v1/scans', { method: 'POST', body: plan, headers: { 'Content-Type': 'application/yaml' } });
  if (!s.id) throw new Error(`the plan was refused: ${JSON.stringify(s)}`);
  const abort = new AbortController();
  const clients = realPages ? [] : Array.from({ length: n }, () => client(s.id, s.channels, abort));
  let done;
  for (;;) {
    done = await api(`/api/v1/scans/${s.id}`);
    if (['done', 'failed', 'cancelled'].includes(done.state)) break;
    await sleep(100);
  }
  abort.abort();
  await Promise.all(clients);
  await closePages?.();
  if (done.state !== 'done') throw new Error(`scan ${s.id} ${done.state}: ${done.reason}`);
  return { ms: Date.parse(done.finished_at) - Date.parse(done.started_at), cpu_s: daemonCpuS() - cpu0,
           numbers: JSON.stringify(done.measurements) };
}

const median = (xs) => { const s = [...xs].sort((a, b) => a - b); const m = s.length >> 1; return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2; };
const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
const sd = (xs) => Math.sqrt(xs.reduce((a, x) => a + (x - mean(xs)) ** 2, 0) / Math.max(1, xs.length - 1));
try {
  await scan(0);  // warm-up: first scan's page faults, thread starts
  const alone = [];
  const watched = [];
  for (let r = 0; r < rounds; ++r) {
    // A B then B A: a drift in the machine's load falls on both sides alike.
    const order = r % 2 ? [clientCount, 0] : [0, clientCount];
    for (const n of order) {
      const result = await scan(n);
      (n ? watched : alone).push(result);
      console.log(`round ${r + 1}: ${n} clients ${result.ms} ms, daemon CPU ${result.cpu_s.toFixed(2)} s`);
    }
  }
  const ratios = alone.map((a, i) => watched[i].ms / a.ms);
  const figures = {
    plan: path.relative(source, planFile), paced: !flag('unpaced'), clients: clientCount, rounds,
    followers: realPages ? 'chromium pages' : 'page-like clients',
    load_average: os.loadavg(),
    ms_alone: alone.map((r) => r.ms), ms_with_clients: watched.map((r) => r.ms),
    daemon_cpu_s_alone: alone.map((r) => r.cpu_s), daemon_cpu_s_with_clients: watched.map((r) => r.cpu_s),
    ratio_median: median(ratios), ratio_mean: mean(ratios), ratio_sd: sd(ratios),
    ratio_min: Math.min(...ratios), ratio_max: Math.max(...ratios),
    same_numbers: [...alone, ...watched].every((r) => r.numbers === alone[0].numbers),
  };
  const pct = (x) => `${(100 * (x - 1)).toFixed(2)} %`;
  console.log(`${clientCount} clients / none, per round pair: median ${pct(figures.ratio_median)}, ` +
              `mean ${pct(figures.ratio_mean)} ± ${(100 * figures.ratio_sd).toFixed(2)} % (sd), ` +
              `range ${pct(figures.ratio_min)} to ${pct(figures.ratio_max)}; daemon CPU per scan ` +
              `${mean(figures.daemon_cpu_s_alone).toFixed(2)} s alone, ${mean(figures.daemon_cpu_s_with_clients).toFixed(2)} s ` +
              `with clients; the same numbers: ${figures.same_numbers}`);
  if (arg('out')) writeFileSync(arg('out'), JSON.stringify(figures, null, 2) + '\n');
  if (!figures.same_numbers) process.exitCode = 1;
} finally {
  await browser?.close();
  const exited = new Promise((r) => (daemon.exitCode !== null ? r() : daemon.once('exit', r)));
  daemon.kill('SIGTERM');
  await Promise.race([exited, sleep(10000)]);
  rmSync(state, { recursive: true, force: true });
}
