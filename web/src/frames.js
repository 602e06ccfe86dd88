// The latest frame of every channel, in its dye's false colour, with a
// contrast (black and white point) the user sets per channel.
import { call } from './api.js';
import { emissionColour } from './colour.js';

const POLL_MS = 500; // at most two frames a second per channel, however fast the scan

export class FramePanel {
  constructor(root) {
    this.root = root;
    this.channels = new Map();
    // Frames of a background tab are not fetched; shown again, it fetches what it missed.
    document.addEventListener('visibilitychange', () => {
      for (const [name, state] of this.channels) this.fetchSoon(name, state);
    });
  }

  // A scan's channels: {name: {dye, emission_nm}}.
  reset(scanId, channels, dyes) {
    this.scanId = scanId;
    this.root.replaceChildren();
    this.channels.clear();
    for (const name of channels) {
      const dye = dyes?.[name] ?? {};
      const box = document.createElement('div');
      box.className = 'frame';
      box.dataset.channel = name;
      const caption = document.createElement('div');
      const title = `${name}${dye.dye ? ` (${dye.dye})` : ''}`;
      caption.textContent = title;
      const canvas = document.createElement('canvas');
      canvas.width = canvas.height = 1;
      const black = slider('black', 0);
      const white = slider('white', 255);
      box.append(caption, canvas, black.label, white.label);
      this.root.append(box);
      const state = { canvas, black: black.input, white: white.input, colour: emissionColour(dye.emission_nm),
                      grey: null, fresh: false, busy: false, last: 0, wanted: null,
                      caption, title };
      black.input.addEventListener('input', () => this.paint(state));
      white.input.addEventListener('input', () => this.paint(state));
      this.channels.set(name, state);
    }
  }

  // A slice of this channel was acquired (its grid index, when an event said
  // which): its frame is worth fetching.
  frameArrived(channel, gridIndex = null) {
    const state = this.channels.get(channel);
    if (!state) return;
    state.fresh = true;
    if (gridIndex != null) state.wanted = gridIndex;
    this.fetchSoon(channel, state);
  }

  fetchSoon(channel, state) {
    if (state.busy || !state.fresh || document.hidden) return;
    const wait = Math.max(0, state.last + POLL_MS - performance.now());
    state.busy = true;
    setTimeout(async () => {
      state.fresh = false;
      state.last = performance.now();
      try {
        const res = await call(`/api/v1/scans/${this.scanId}/frames/latest?channel=${encodeURIComponent(channel)}`);
        if (res.ok) {
          // The daemon encodes a channel a few times a second for all its clients:
          // an older frame than the newest slice means another look soon.
          if (state.wanted != null && res.headers.get('X-Pinhole-Grid-Index') !== String(state.wanted)) {
            state.fresh = true;
          }
          // Where the frame is: a dark frame above or below the object then reads as what it is.
          const z = Number(res.headers.get('X-Pinhole-Z-Um'));
          if (Number.isFinite(z)) state.caption.textContent = `${state.title} · z ${z.toFixed(2)} µm`;
          const bitmap = await createImageBitmap(await res.blob());
          const scratch = new OffscreenCanvas(bitmap.width, bitmap.height);
          const ctx = scratch.getContext('2d');
          ctx.drawImage(bitmap, 0, 0);
          state.grey = ctx.getImageData(0, 0, bitmap.width, bitmap.height);
          this.paint(state);
        }
      } finally {
        state.busy = false;
        this.fetchSoon(channel, state);
      }
    }, wait);
  }

  // Grey to the dye's colour through the contrast window.
  paint(state) {
    if (!state.grey) return;
    const { width, height, data } = state.grey;
    if (state.canvas.width !== width) { state.canvas.width = width; state.canvas.height = height; }
    const lo = Number(state.black.value);
    const hi = Math.max(lo + 1, Number(state.white.value));
    const lut = new Uint8ClampedArray(256 * 3);
    for (let v = 0; v < 256; ++v) {
      const t = Math.max(0, Math.min(1, (v - lo) / (hi - lo)));
      for (let c = 0; c < 3; ++c) lut[v * 3 + c] = t * state.colour[c];
    }
    const out = new ImageData(width, height);
    for (let i = 0; i < data.length; i += 4) {
      const v = data[i] * 3;
      out.data[i] = lut[v]; out.data[i + 1] = lut[v + 1]; out.data[i + 2] = lut[v + 2]; out.data[i + 3] = 255;
    }
    state.canvas.getContext('2d').putImageData(out, 0, 0);
  }
}

function slider(name, value) {
  const label = document.createElement('label');
  const input = document.createElement('input');
  input.type = 'range'; input.min = 0; input.max = 255; input.value = value;
  input.setAttribute('aria-label', name);
  label.append(name, input);
  return { label, input };
}
