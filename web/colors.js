// The scaled-Jacobian color scale shared by the histograms, the 3D view and
// its legend. sj_color(sj) -> [r, g, b] in [0, 1]: inverted or degenerate
// hexes (SJ <= 0) are purple; 0 -> red, 0.5 -> yellow, 1 -> green. Pure
// function, constant cost.

const STOPS = [
  [0.0, [0.85, 0.12, 0.1]],
  [0.3, [0.95, 0.5, 0.12]],
  [0.6, [0.95, 0.85, 0.25]],
  [1.0, [0.2, 0.68, 0.38]],
];
const INVERTED = [0.55, 0.1, 0.65];

export function sj_color(sj) {
  if (!(sj > 0)) return INVERTED;
  const t = Math.min(1, sj);
  for (let i = 1; i < STOPS.length; i++) {
    const [t1, c1] = STOPS[i];
    if (t <= t1) {
      const [t0, c0] = STOPS[i - 1];
      const u = (t - t0) / (t1 - t0);
      return [c0[0] + u * (c1[0] - c0[0]), c0[1] + u * (c1[1] - c0[1]), c0[2] + u * (c1[2] - c0[2])];
    }
  }
  return STOPS[STOPS.length - 1][1];
}

export function css_color(sj) {
  const [r, g, b] = sj_color(sj);
  return `rgb(${Math.round(255 * r)}, ${Math.round(255 * g)}, ${Math.round(255 * b)})`;
}
