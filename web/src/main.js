// The live view: the queue on the left, the followed scan on the right.
import './style.css';
import { json, setTokenPrompt, hasToken } from './api.js';
import { setUpPlanForm } from './plan_form.js';
import { ScanView } from './scan_view.js';

const $ = (id) => document.getElementById(id);
let selected = null;   // the scan the user picked, else the newest running or latest
let following = null;

setTokenPrompt(() => new Promise((resolve) => {
  const dialog = $('token-dialog');
  dialog.hidden = false;
  $('token-input').focus();
  $('token-form').onsubmit = (e) => {
    e.preventDefault();
    dialog.hidden = true;
    $('token-button').hidden = false;
    resolve($('token-input').value.trim());
  };
}));
$('token-button').addEventListener('click', () => {
  sessionStorage.removeItem('pinhole-token');
  refresh();
});

const view = new ScanView({ onChanged: () => scheduleRefresh() });

setUpPlanForm({
  onSubmitted: (status) => {
    selected = status.id;
    refresh();
  },
});

async function refresh() {
  const [health, list] = await Promise.all([json('/api/v1/health'), json('/api/v1/scans?order=desc&limit=30')]);
  $('token-button').hidden = !hasToken();
  $('daemon').textContent = health.ok
    ? `${health.body.instrument} · pinholed ${health.body.version} · ${health.body.queue_depth} queued`
    : `pinholed: ${health.body.error ?? health.status}`;
  if (!list.ok) return;
  const scans = list.body.scans;
  const pick = selected ?? scans.find((s) => s.state === 'running')?.id ?? scans[0]?.id ?? null;
  const body = $('scan-list').querySelector('tbody');
  body.replaceChildren(...scans.map((s) => {
    const row = document.createElement('tr');
    row.dataset.id = s.id;
    if (s.id === pick) row.className = 'selected';
    const pct = s.progress.frames_planned ? Math.round((100 * s.progress.frames_done) / s.progress.frames_planned) : 0;
    row.innerHTML = `<td></td><td><span class="badge ${s.state}">${s.paused ? 'paused' : s.state}</span></td><td>${pct}%</td>`;
    row.firstChild.textContent = s.id;
    row.addEventListener('click', () => { selected = s.id; refresh(); });
    return row;
  }));
  if (pick !== following) {
    following = pick;
    view.show(pick);
  }
}

let timer = null;
function scheduleRefresh() {
  if (timer) return;
  timer = setTimeout(() => { timer = null; refresh(); }, 300);
}

// The mark says when the page first showed the daemon's state (the end-to-end test reads it).
refresh().then(() => performance.mark('pinhole-first-state'));
// A tab in the background asks nothing; shown again, it catches up at once.
setInterval(() => { if (!document.hidden) refresh(); }, 3000);
document.addEventListener('visibilitychange', () => { if (!document.hidden) refresh(); });
