// draw_histogram(canvas, histogram, options): the 20-bin scaled-Jacobian
// histogram of the core (bin i = [-1 + 0.1 i, -1 + 0.1 (i + 1)), the last bin
// holds 1) as colored bars on a 2D canvas.
//
// options: {title: string, max_count: number (shared y scale so that two
// histograms compare; default the largest bin), min_sj: number (marked with a
// line)}. Bars are drawn on a square-root scale so that a few bad hexes next
// to thousands of good ones stay visible; each non-empty bar is labelled with
// its count. Cost: constant (20 bars), redraws the whole canvas.
import { css_color } from './colors.js';

export function draw_histogram(canvas, histogram, options = {}) {
  const dpr = window.devicePixelRatio || 1;
  const css_w = canvas.clientWidth || 360;
  const css_h = canvas.clientHeight || 180;
  canvas.width = Math.round(css_w * dpr);
  canvas.height = Math.round(css_h * dpr);
  const g = canvas.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, css_w, css_h);

  const left = 8, right = 8, top = options.title ? 22 : 8, bottom = 20;
  const w = css_w - left - right, h = css_h - top - bottom;
  const max_count = Math.max(1, options.max_count || Math.max(...histogram));
  const scale = (c) => Math.sqrt(c / max_count);

  g.font = '12px system-ui, sans-serif';
  g.fillStyle = '#222';
  if (options.title) g.fillText(options.title, left, 14);

  const bw = w / 20;
  for (let i = 0; i < 20; i++) {
    const c = histogram[i];
    const x = left + i * bw;
    g.fillStyle = i % 2 ? '#f4f4f4' : '#fafafa';
    g.fillRect(x, top, bw, h);
    if (c <= 0) continue;
    const bh = Math.max(1, h * scale(c));
    g.fillStyle = css_color(-1 + 0.1 * i + 0.05);
    g.fillRect(x + 1, top + h - bh, bw - 2, bh);
    g.fillStyle = '#333';
    g.font = '10px system-ui, sans-serif';
    const label = c >= 10000 ? `${Math.round(c / 1000)}k` : String(c);
    const tw = g.measureText(label).width;
    g.fillText(label, x + (bw - tw) / 2, Math.max(top + 10, top + h - bh - 3));
  }
  // x axis: -1, -0.5, 0, 0.5, 1
  g.strokeStyle = '#888';
  g.beginPath();
  g.moveTo(left, top + h + 0.5);
  g.lineTo(left + w, top + h + 0.5);
  g.stroke();
  g.fillStyle = '#444';
  g.font = '11px system-ui, sans-serif';
  for (const t of [-1, -0.5, 0, 0.5, 1]) {
    const x = left + ((t + 1) / 2) * w;
    const label = String(t);
    const tw = g.measureText(label).width;
    g.fillText(label, Math.min(css_w - tw - 2, Math.max(2, x - tw / 2)), top + h + 14);
  }
  if (Number.isFinite(options.min_sj)) {
    const x = left + ((Math.max(-1, Math.min(1, options.min_sj)) + 1) / 2) * w;
    g.strokeStyle = '#c00';
    g.setLineDash([3, 3]);
    g.beginPath();
    g.moveTo(x + 0.5, top);
    g.lineTo(x + 0.5, top + h);
    g.stroke();
    g.setLineDash([]);
  }
}
