// Small SVG line plots for the evaluation panel: one x axis (time), one or more series, a
// legend, and a vertical marker for the timeline's current time. No chart library.
const NS = 'http://www.w3.org/2000/svg';
export const SERIES_COLOURS = ['#1e6fd9', '#d81b60', '#2e9d50', '#f08c00', '#7a3fc0'];

function el(name, attributes = {}, parent = null) {
  const node = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attributes)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function niceRange(lo, hi) {
  if (!Number.isFinite(lo) || !Number.isFinite(hi)) return [0, 1];
  if (hi - lo < 1e-9) return [lo - 0.5, hi + 0.5];
  const pad = (hi - lo) * 0.05;
  return [lo - pad, hi + pad];
}

const fmt = (v) => (Math.abs(v) >= 100 ? v.toFixed(0) : Math.abs(v) >= 10 ? v.toFixed(1) : v.toFixed(2));

/** Draws into `container` (emptied): x [..], series [{name, y: [..]}], options {title, unit,
 *  yMin, yMax, step: true for a staircase (scores)}. Returns {setMarker(x)}. */
export function linePlot(container, x, series, options = {}) {
  container.textContent = '';
  const width = 300;
  const height = options.height || 110;
  const m = { l: 34, r: 6, t: 16, b: 16 };
  const svg = el('svg', { viewBox: `0 0 ${width} ${height}`, class: 'plot', role: 'img' }, container);
  if (options.title) el('text', { x: m.l, y: 11, class: 'plot-title' }, svg).textContent = options.title;
  const values = series.flatMap((s) => s.y).filter(Number.isFinite);
  let [y0, y1] = niceRange(Math.min(...values), Math.max(...values));
  if (options.yMin != null) y0 = options.yMin;
  if (options.yMax != null) y1 = options.yMax;
  const x0 = x.length ? x[0] : 0;
  const x1 = x.length > 1 ? x[x.length - 1] : x0 + 1;
  const px = (v) => m.l + ((v - x0) / (x1 - x0 || 1)) * (width - m.l - m.r);
  const py = (v) => height - m.b - ((v - y0) / (y1 - y0 || 1)) * (height - m.t - m.b);
  el('rect', { x: m.l, y: m.t, width: width - m.l - m.r, height: height - m.t - m.b, class: 'plot-frame' }, svg);
  for (const v of [y0, (y0 + y1) / 2, y1]) {
    el('text', { x: m.l - 3, y: py(v) + 3, class: 'plot-tick', 'text-anchor': 'end' }, svg).textContent = fmt(v);
  }
  el('text', { x: m.l, y: height - 3, class: 'plot-tick' }, svg).textContent = `${fmt(x0)} s`;
  el('text', { x: width - m.r, y: height - 3, class: 'plot-tick', 'text-anchor': 'end' }, svg).textContent = `${fmt(x1)} s`;
  if (options.unit) {
    el('text', { x: width - m.r, y: 11, class: 'plot-tick', 'text-anchor': 'end' }, svg).textContent = options.unit;
  }
  series.forEach((s, k) => {
    let d = '';
    const n = Math.min(x.length, s.y.length);
    for (let i = 0; i < n; i++) {
      if (!Number.isFinite(s.y[i])) continue;
      const cmd = d ? 'L' : 'M';
      if (options.step && d) d += `L${px(x[i]).toFixed(1)},${py(s.y[i - 1]).toFixed(1)}`;
      d += `${cmd}${px(x[i]).toFixed(1)},${py(s.y[i]).toFixed(1)}`;
    }
    const colour = s.colour || SERIES_COLOURS[k % SERIES_COLOURS.length];
    el('path', { d, fill: 'none', stroke: colour, 'stroke-width': 1.5 }, svg);
  });
  if (series.length > 1) {
    const legend = document.createElement('div');
    legend.className = 'legend';
    series.forEach((s, k) => {
      const item = document.createElement('span');
      item.style.color = s.colour || SERIES_COLOURS[k % SERIES_COLOURS.length];
      item.textContent = `\u25A0 ${s.name}`;
      legend.appendChild(item);
    });
    container.appendChild(legend);
  }
  const marker = el('line', { y1: m.t, y2: height - m.b, class: 'plot-marker', visibility: 'hidden' }, svg);
  return {
    setMarker(t) {
      if (t == null || !Number.isFinite(t)) { marker.setAttribute('visibility', 'hidden'); return; }
      const X = px(Math.min(Math.max(t, x0), x1));
      marker.setAttribute('x1', X);
      marker.setAttribute('x2', X);
      marker.setAttribute('visibility', 'visible');
    },
  };
}
