// One SVG plot, drawn so that what it shows can be read back: each
// <svg class='plot'> carries data-series, its axis ranges (data-x0/x1/y0/y1)
// and its plot area in pixels (data-left/top/width/height); each polyline
// its data-name, each axis tick a <g class='tick'> with data-axis and
// data-value, each limit line class 'limit', each histogram bar class
// 'bar'. Shared by the preview and the report (esbuild inlines it).
const ns = 'http://www.w3.org/2000/svg';
const W = 460, H = 190, L = 60, R = 10, T = 20, B = 34;

export function el(name, attrs, parent) {
  const e = document.createElementNS(ns, name);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}

// Round steps (1, 2 or 5 times a power of ten), about five per axis.
export function ticks(lo, hi) {
  const raw = (hi - lo) / 5;
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map(m => m * p).find(s => s >= raw);
  const out = [];
  for (let k = Math.ceil(lo / step); k * step <= hi + 1e-9 * step; ++k) {
    out.push(Number((k * step).toPrecision(12)));
  }
  return out;
}

const minOf = v => v.reduce((a, b) => Math.min(a, b), Infinity);
const maxOf = v => v.reduce((a, b) => Math.max(a, b), -Infinity);

// opt: title, series (the plot's name), xs, ys (the main line, drawn
// blue), more: [{name, xs, ys, color}] (further lines), bars: [{x0, x1, y}]
// (a histogram), bands: [{from, to, color, label}] (shaded x ranges),
// lines (horizontal limits), rects (boxes), equal (same units per pixel on
// both axes), xLabel, yLabel, zeroY (the y axis from 0), and fitLines:
// false to scale to the data alone, drawing only the lines inside.
export function plot(container, opt) {
  const xs = opt.xs || [], ys = opt.ys || [];
  const lines = opt.lines || [], rects = opt.rects || [];
  const more = opt.more || [], bars = opt.bars || [], bands = opt.bands || [];
  const fit = opt.fitLines !== false;
  let x0 = minOf(xs), x1 = maxOf(xs), y0 = minOf(ys), y1 = maxOf(ys);
  for (const m of more) {
    x0 = Math.min(x0, minOf(m.xs)); x1 = Math.max(x1, maxOf(m.xs));
    y0 = Math.min(y0, minOf(m.ys)); y1 = Math.max(y1, maxOf(m.ys));
  }
  for (const b of bars) {
    x0 = Math.min(x0, b.x0); x1 = Math.max(x1, b.x1);
    y0 = Math.min(y0, 0, b.y); y1 = Math.max(y1, b.y);
  }
  for (const b of bands) { x0 = Math.min(x0, b.from); x1 = Math.max(x1, b.to); }
  if (opt.zeroY) y0 = Math.min(y0, 0);
  if (fit) for (const v of lines) { y0 = Math.min(y0, v); y1 = Math.max(y1, v); }
  for (const r of rects) {
    x0 = Math.min(x0, r[0]); x1 = Math.max(x1, r[2]);
    y0 = Math.min(y0, r[1]); y1 = Math.max(y1, r[3]);
  }
  if (!fit) {  // a margin so that the curve does not touch the frame
    const pad = 0.05 * (y1 - y0);
    y0 -= pad; y1 += pad;
  }
  if (!(x1 > x0)) x1 = x0 + 1;
  if (!(y1 > y0)) { y0 -= 0.5; y1 += 0.5; }
  const w = W - L - R, h = H - T - B;
  if (opt.equal) {
    const s = Math.max((x1 - x0) / w, (y1 - y0) / h);
    const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    x0 = cx - s * w / 2; x1 = cx + s * w / 2;
    y0 = cy - s * h / 2; y1 = cy + s * h / 2;
  }
  const px = v => L + (v - x0) / (x1 - x0) * w;
  const py = v => T + (y1 - v) / (y1 - y0) * h;
  const svg = el('svg', {width: W, height: H, class: 'plot',
    'data-series': opt.series, 'data-x0': x0, 'data-x1': x1, 'data-y0': y0,
    'data-y1': y1, 'data-left': L, 'data-top': T, 'data-width': w,
    'data-height': h}, container);
  for (const b of bands) {
    const band = el('rect', {x: px(b.from), y: T,
                             width: Math.max(px(b.to) - px(b.from), 1), height: h,
                             fill: b.color, class: 'band',
                             'data-from': b.from, 'data-to': b.to}, svg);
    el('title', {}, band).textContent = b.label;
  }
  el('rect', {x: L, y: T, width: w, height: h, fill: 'none', stroke: '#999'}, svg);
  el('text', {x: L, y: 14, 'font-size': 12}, svg).textContent = opt.title;
  for (const v of ticks(x0, x1)) {
    const g = el('g', {class: 'tick', 'data-axis': 'x', 'data-value': v}, svg);
    el('line', {x1: px(v), x2: px(v), y1: T + h, y2: T + h + 4, stroke: '#666'}, g);
    el('text', {x: px(v), y: T + h + 14, 'font-size': 10,
                'text-anchor': 'middle'}, g).textContent = String(v);
  }
  for (const v of ticks(y0, y1)) {
    const g = el('g', {class: 'tick', 'data-axis': 'y', 'data-value': v}, svg);
    el('line', {x1: L - 4, x2: L, y1: py(v), y2: py(v), stroke: '#666'}, g);
    el('text', {x: L - 6, y: py(v) + 3, 'font-size': 10,
                'text-anchor': 'end'}, g).textContent = String(v);
  }
  el('text', {x: L + w / 2, y: H - 4, 'font-size': 11,
              'text-anchor': 'middle'}, svg).textContent = opt.xLabel || '';
  el('text', {x: 10, y: T + h / 2, 'font-size': 11, 'text-anchor': 'middle',
              transform: 'rotate(-90 10 ' + (T + h / 2) + ')'},
     svg).textContent = opt.yLabel || '';
  for (const b of bars) {
    el('rect', {x: px(b.x0), y: py(Math.max(b.y, 0)), width: px(b.x1) - px(b.x0),
                height: Math.abs(py(b.y) - py(0)), fill: '#9ecae1',
                stroke: '#6baed6', class: 'bar'}, svg);
  }
  for (const v of lines) {
    if (v < y0 || v > y1) continue;
    el('line', {x1: L, x2: L + w, y1: py(v), y2: py(v), stroke: '#d62728',
                'stroke-dasharray': '4 3', class: 'limit'}, svg);
  }
  for (const r of rects) {
    el('rect', {x: px(r[0]), y: py(r[3]), width: px(r[2]) - px(r[0]),
                height: py(r[1]) - py(r[3]), fill: 'none', stroke: '#d62728',
                'stroke-dasharray': '4 3', class: 'limit'}, svg);
  }
  const polyline = (name, xv, yv, color) => {
    let points = '';
    for (let k = 0; k < xv.length; ++k) {
      points += px(xv[k]).toFixed(3) + ',' + py(yv[k]).toFixed(3) + ' ';
    }
    el('polyline', {points: points, fill: 'none', stroke: color,
                    'stroke-width': 1, 'data-name': name}, svg);
  };
  if (xs.length) polyline(opt.series, xs, ys, '#1f77b4');
  more.forEach((m, k) => {
    polyline(m.name, m.xs, m.ys, m.color);
    el('text', {x: L + w - 4, y: T + 12 + 12 * k, 'font-size': 10,
                'text-anchor': 'end', fill: m.color}, svg).textContent = m.name;
  });
  return svg;
}
