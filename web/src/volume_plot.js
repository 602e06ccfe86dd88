// Measured volume (the largest object's) against slices acquired, per
// channel, with the ground truth as a flat line when the scan is simulated.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { emissionColour } from './colour.js';

const css = (rgb, a = 1) => `rgba(${rgb[0]},${rgb[1]},${rgb[2]},${a})`;

export class VolumePlot {
  constructor(root) {
    this.root = root;
    this.plot = null;
  }

  // channels: names; dyes: {name: {dye, emission_nm}}; truth: the status's list.
  // slices: how many each channel will acquire (the x axis' end).
  reset(channels, dyes, truth, slices) {
    this.channels = channels;
    // The axis' ends are points too (no measurement there), so the truth spans it.
    const end = Math.max(2, slices || 0);
    this.x = [0, end];
    // Per channel: at a provisional level, then at the final one (a new measurement from the first slab).
    this.ys = channels.flatMap(() => [[null, null], [null, null]]);
    this.truth = channels.map((name) => truthVolume(truth, dyes?.[name]?.dye));
    const series = [{ label: 'slices acquired' }];
    channels.forEach((name) => {
      // Dark enough to read on white: the dye's colour at two thirds.
      const colour = emissionColour(dyes?.[name]?.emission_nm).map((v) => Math.round(v * 0.66));
      series.push({ label: `${name} provisional`, stroke: css(colour, 0.55), width: 2, dash: [3, 3], spanGaps: true,
                    points: { show: false } });
      series.push({ label: `${name} µm³`, stroke: css(colour), width: 2, spanGaps: true, points: { show: false } });
    });
    channels.forEach((name, i) => {
      if (this.truth[i] == null) return;
      series.push({ label: `${name} truth`, stroke: css([90, 90, 90], 0.9), dash: [6, 4], width: 1.5,
                    points: { show: false } });
    });
    this.series = series;
    this.plot?.destroy();
    this.root.replaceChildren();
    const width = Math.max(280, this.root.clientWidth || 480);
    this.plot = new uPlot({ width, height: 210, series, legend: { live: false },
                            scales: { x: { time: false, range: [0, end] } },
                            axes: [{ label: 'slices acquired', size: 40 }, { label: 'volume µm³', size: 60 }] },
                          this.data(), this.root);
  }

  data() {
    const truthRows = this.truth.filter((t) => t != null).map((t) => this.x.map(() => t));
    return [this.x, ...this.ys, ...truthRows];
  }

  add(channel, slices, volume, provisional) {
    const i = this.channels?.indexOf(channel) ?? -1;
    if (i < 0 || !this.plot) return;
    // Kept in x order, before the axis' end.
    let at = this.x.length - 1;
    while (at > 1 && this.x[at - 1] > slices) --at;
    this.x.splice(at, 0, Math.min(slices, this.x[this.x.length - 1]));
    const row = 2 * i + (provisional ? 0 : 1);
    this.ys.forEach((y, k) => y.splice(at, 0, k === row ? volume : null));
    this.plot.setData(this.data());
  }

  resize() {
    if (this.plot && this.root.clientWidth) this.plot.setSize({ width: this.root.clientWidth, height: 210 });
  }
}

// The largest true volume imaged in the channel's dye.
function truthVolume(truth, dye) {
  if (!Array.isArray(truth) || !dye) return null;
  const mine = truth.filter((t) => t.dye === dye);
  return mine.length ? Math.max(...mine.map((t) => t.volume_um3)) : null;
}
