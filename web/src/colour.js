// A dye's false colour: its emission peak as the eye sees that wavelength
// (a piecewise-linear approximation of the visible spectrum).
export function emissionColour(nm) {
  if (!nm) return [255, 255, 255];
  let r = 0, g = 0, b = 0;
  if (nm < 440) { r = (440 - nm) / 60; b = 1; }
  else if (nm < 490) { g = (nm - 440) / 50; b = 1; }
  else if (nm < 510) { g = 1; b = (510 - nm) / 20; }
  else if (nm < 580) { r = (nm - 510) / 70; g = 1; }
  else if (nm < 645) { r = 1; g = (645 - nm) / 65; }
  else { r = 1; }
  const clamp = (v) => Math.round(255 * Math.max(0, Math.min(1, v)));
  return [clamp(r), clamp(g), clamp(b)];
}
