// One scan followed through its event stream: state, progress, live numbers,
// latest frames, the volume plot, and once it ends its report (warnings,
// chondron volumes) and surfaces.
import { call, follow, json } from './api.js';
import { emissionColour } from './colour.js';
import { FramePanel } from './frames.js';
import { VolumePlot } from './volume_plot.js';

const $ = (id) => document.getElementById(id);
const fixed = (v, d = 2) => (typeof v === 'number' ? v.toFixed(d) : '');
const ended = (state) => ['done', 'failed', 'cancelled'].includes(state);

function clock(seconds) {
  if (!(seconds >= 0) || !Number.isFinite(seconds)) return '–';
  const s = Math.round(seconds);
  return `${Math.floor(s / 60)}:${String(s % 60).padStart(2, '0')}`;
}

export class ScanView {
  constructor({ onChanged }) {
    this.onChanged = onChanged;
    this.frames = new FramePanel($('frames'));
    this.plot = new VolumePlot($('plot'));
    this.abort = null;
    $('pause').addEventListener('click', () => this.control('pause'));
    $('resume').addEventListener('click', () => this.control('resume'));
    $('cancel').addEventListener('click', () => this.control('cancel'));
    $('open-3d').addEventListener('click', () => this.open3d());
    window.addEventListener('resize', () => this.plot.resize());
  }

  async control(action) {
    if (!this.id) return;
    const res = await json(`/api/v1/scans/${this.id}/${action}`, { method: 'POST' });
    if (res.ok) this.showState(res.body);
    this.onChanged();
  }

  // Follows scan `id` (or stops following when null).
  show(id) {
    if (id === this.id) return;
    this.abort?.abort();
    this.id = id;
    this.status = null;
    this.report = null;
    this.live = {};
    this.slices = {};
    $('no-scan').hidden = !!id;
    $('scan-body').hidden = !id;
    $('view3d').hidden = true;
    $('view3d').replaceChildren();
    $('view3d-note').textContent = '';
    $('warnings').hidden = true;
    $('chondrons').hidden = true;
    if (!id) return;
    const abort = (this.abort = new AbortController());
    const run = async () => {
      while (!abort.signal.aborted) {
        try {
          await follow(`/api/v1/scans/${id}/events`, (type, data) => this.onEvent(type, data), abort.signal);
        } catch (e) {
          if (abort.signal.aborted) return;
        }
        if (this.status && ended(this.status.state)) return;
        await new Promise((r) => setTimeout(r, 1000)); // the daemon restarted, or the network blinked
      }
    };
    run();
  }

  onEvent(type, data) {
    if (type === 'state') this.showState(data);
    else if (type === 'slice') this.showSlice(data);
    else if (type === 'live') this.showLive(data);
  }

  showState(s) {
    const first = !this.status || this.status.id !== s.id;
    const wasEnded = this.status && ended(this.status.state);
    this.status = { ...this.status, ...s };
    if (first) {
      this.frames.reset(s.id, s.channels, s.dyes);
      this.plot.reset(s.channels, s.dyes, s.truth, this.slicesPerChannel(s));
    } else if (s.truth?.length && !this.plot.truth?.some((t) => t != null)) {
      this.plot.reset(s.channels, s.dyes, s.truth, this.slicesPerChannel(s));
    }
    $('scan-title').textContent = `${s.id}`;
    const badge = $('scan-state');
    badge.textContent = s.paused ? 'paused' : s.state;
    badge.className = `badge ${s.state}`;
    $('pause').disabled = !(s.state === 'running' && !s.paused);
    $('resume').disabled = !(s.state === 'running' && s.paused);
    $('cancel').disabled = ended(s.state);
    this.progress = { ...this.progress, ...s.progress };
    this.showProgress();
    for (const [channel, live] of Object.entries(s.live ?? {})) this.showLive(live, true);
    this.showWarnings();
    if (ended(s.state)) {
      if (s.state !== 'done' && s.reason) $('live-note').textContent = `${s.state}: ${s.reason}`;
      if (!wasEnded) this.loadReport();
      for (const name of s.channels) this.frames.frameArrived(name);
    }
    this.onChanged();
  }

  slicesPerChannel(s) {
    return Math.round((s.progress?.frames_planned ?? 0) / Math.max(1, s.channels.length));
  }

  showSlice(e) {
    this.slices[e.channel] = (this.slices[e.channel] ?? 0) + 1;
    Object.assign(this.progress, { frames_done: e.frames_done, frames_planned: e.frames_planned, pass: e.pass,
                                   scan_time_s: e.scan_time_s, channel: e.channel, pass_slice: e.pass_slice });
    this.showProgress();
    this.frames.frameArrived(e.channel, e.grid_index);
  }

  showProgress() {
    const p = this.progress ?? {};
    const s = this.status;
    const done = p.frames_done ?? 0;
    const planned = p.frames_planned || 1;
    $('progress-bar').style.width = `${(100 * done) / planned}%`;
    const passes = p.passes ?? s?.progress?.passes ?? 1;
    const channels = s?.channels?.length || 1;
    const perPass = Math.ceil(planned / channels / passes);
    const eta = ended(s?.state) ? 0 : done ? (p.scan_time_s / done) * (planned - done) : NaN;
    const parts = [`frame ${done} of ${planned}`];
    if (p.pass_slice != null && done) parts.push(`slice ${p.pass_slice + 1} of ${perPass}`);
    parts.push(`pass ${(p.pass ?? 0) + 1} of ${passes}`);
    if (p.channel) parts.push(`channel ${p.channel}`);
    parts.push(`ETA ${clock(eta)}`);
    $('progress-text').textContent = parts.join(' · ');
  }

  showLive(live, fromState = false) {
    const previous = this.live[live.channel];
    this.live[live.channel] = live;
    if (!fromState || !previous) {
      const largest = Math.max(0, ...live.objects.map((o) => o.enclosed_volume_um3));
      const slices = live.slices_seen;
      if (live.objects.length && !(previous && previous.final)) this.plot.add(live.channel, slices, largest, live.provisional);
    }
    this.showObjects();
  }

  showObjects() {
    const body = $('objects').querySelector('tbody');
    body.replaceChildren();
    const notes = [];
    const table = $('objects');
    for (const live of Object.values(this.live)) {
      // How far the numbers have got, for whoever reads the page's state (the end-to-end test).
      table.dataset[`${live.provisional ? 'provisional' : 'level'}Slabs`] = live.slabs_measured;
      table.dataset[`${live.provisional ? 'provisional' : 'level'}Slices`] = live.slices_seen;
      if (live.provisional) {
        notes.push(`${live.channel}: provisional, level ${fixed(live.iso, 1)} estimated from ${live.slices_seen} of ` +
                   `${live.slices_planned} slices; the final level comes later`);
      } else if (!live.final) {
        notes.push(`${live.channel}: level ${fixed(live.iso, 1)}, ${live.slabs_measured} of ${live.slabs_total} slabs`);
      } else {
        notes.push(`${live.channel}: final, level ${fixed(live.iso, 2)}`);
      }
      if (live.objects_total > live.objects.length) notes.push(`(the ${live.objects.length} largest of ${live.objects_total} objects)`);
      for (const o of live.objects) {
        const row = document.createElement('tr');
        row.dataset.channel = live.channel;
        row.dataset.object = o.id;
        row.dataset.volume = String(o.volume_um3);
        row.dataset.area = String(o.area_um2);
        row.dataset.final = String(!!live.final);
        row.dataset.provisional = String(!!live.provisional);
        if (live.provisional) row.className = 'provisional';
        const tag = live.final ? '' : live.provisional ? 'provisional' : o.closed ? 'closed' : 'open';
        // An open surface has no centroid yet worth showing.
        const centroid = o.closed ? o.centroid_um.map((c) => fixed(c, 1)).join(', ') : '–';
        for (const text of [live.channel, o.id, fixed(o.volume_um3), fixed(o.area_um2), centroid, tag]) {
          const cell = document.createElement('td');
          cell.textContent = text;
          row.append(cell);
        }
        row.lastChild.className = 'open-tag';
        body.append(row);
      }
    }
    if (!Object.keys(this.live).length && this.status) {
      notes.push(ended(this.status.state) ? 'no objects measured' : 'waiting for the first slabs');
    }
    $('live-note').textContent = notes.join(' · ');
  }

  showWarnings() {
    const list = [...(this.status?.notes ?? []).filter((n) => n.startsWith('warning:')).map((n) => n.slice(9))];
    for (const w of this.report?.warnings ?? []) list.push(w);
    const box = $('warnings');
    box.hidden = !list.length;
    box.replaceChildren(...list.map((w) => Object.assign(document.createElement('div'), { textContent: `⚠ ${w}` })));
  }

  async loadReport() {
    const id = this.id;
    const res = await json(`/api/v1/scans/${id}/report`);
    if (id !== this.id) return;
    if (!res.ok) {
      $('view3d-note').textContent = res.body.error ?? '';
      return;
    }
    this.report = res.body;
    this.showWarnings();
    this.showChondrons();
    // One surface per listed object (object 0 is the whole channel's, every object in one file).
    const meshes = Object.entries(this.report.meshes ?? {}).flatMap(([channel, files]) =>
      files.filter((f) => f.object > 0).map((f) => ({ channel, object: f.object })));
    this.meshes = meshes;
    $('open-3d').disabled = !meshes.length;
    $('view3d-note').textContent = meshes.length ? `${meshes.length} surface${meshes.length > 1 ? 's' : ''}` :
      'no surfaces: the plan\'s channels write meshes with measure: {mesh: true}';
  }

  showChondrons() {
    const chondrons = this.report?.chondron?.chondrons ?? [];
    const box = $('chondrons');
    box.hidden = !chondrons.length;
    if (!chondrons.length) return;
    const rows = chondrons.map((c) => `<tr><td>${c.cell_object}/${c.capsule_object}</td>` +
      `<td>${fixed(c.cell_volume_um3, 1)}</td><td>${fixed(c.total_volume_um3, 1)}</td>` +
      `<td>${fixed(c.pericellular_volume_um3, 1)}</td>` +
      `<td>${c.truth ? `${fixed(c.truth.cell_volume_um3, 1)} / ${fixed(c.truth.total_volume_um3, 1)} / ` +
                       `${fixed(c.truth.pericellular_volume_um3, 1)}` : ''}</td></tr>`).join('');
    box.innerHTML = '<h2>Chondrons (µm³)</h2><table><thead><tr><th>cell/capsule</th><th>cell</th><th>total</th>' +
      `<th>pericellular</th><th>truth</th></tr></thead><tbody>${rows}</tbody></table>`;
  }

  async open3d() {
    const view = $('view3d');
    view.hidden = false;
    $('view3d-note').textContent = 'loading surfaces…';
    const [{ showSurfaces }, meshes] = await Promise.all([
      import('./surface_view.js'),
      Promise.all(this.meshes.map(async (m) => {
        const channel = /^[A-Za-z0-9_-]+$/.test(m.channel) ? `&channel=${m.channel}` : '';
        const res = await call(`/api/v1/scans/${this.id}/mesh?object=${m.object}${channel}`);
        return { buffer: await res.arrayBuffer(), rgb: emissionColour(this.status?.dyes?.[m.channel]?.emission_nm) };
      })),
    ]);
    this.view3d = showSurfaces(view, meshes);
    view.dataset.ready = 'true';
    $('view3d-note').textContent = `${meshes.length} surface${meshes.length > 1 ? 's' : ''}: drag to rotate, wheel to zoom`;
  }
}
