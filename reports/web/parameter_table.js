// A table of estimated parameters (value, sigma, %sigma and a bar full at
// 50 %), sorted by a click on a column's header. Each row carries
// data-index (its number in the report), so tests can read the order.
// Shared by the identification and the payload (drive-gain) reports.

// The first order a table takes: the page's hash may ask for one
// (#sort=std_percent&down), which tests and links use.
const hash = new URLSearchParams(location.hash.slice(1));

// rows: [{index, value, std, std_percent, ...}]; columns: [{key, label,
// text(row), left}] before the numbers.
export function parameterTable(table, rows, columns) {
  const all = [{key: 'index', label: '#', text: r => r.index}, ...columns,
    {key: 'value', label: 'value',
     text: r => (r.value === null ? 'undetermined' : r.value.toPrecision(6))},
    {key: 'std', label: '\u03c3',
     text: r => (r.std === null ? '-' : r.std.toPrecision(3))},
    {key: 'std_percent', label: '%\u03c3',
     text: r => (r.std_percent === null ? '-' : r.std_percent.toPrecision(3))},
    {key: 'bar', label: '%\u03c3 (full bar: 50 %)'}];
  let order = {key: hash.get('sort') || 'index', up: !hash.has('down')};
  function fill() {
    const key = order.key === 'bar' ? 'std_percent' : order.key;
    const sorted = rows.slice().sort((a, b) => {
      const x = a[key], y = b[key];
      const c = (x === null) - (y === null) || (x === null ? 0 :
          typeof x === 'string' ? x.localeCompare(y) : x - y);
      return order.up ? c : -c;
    });
    table.textContent = '';
    const head = table.insertRow();
    for (const c of all) {
      const th = document.createElement('th');
      th.textContent = c.label +
          (order.key === c.key ? (order.up ? ' \u25b2' : ' \u25bc') : '');
      th.addEventListener('click', () => {
        order = {key: c.key, up: order.key === c.key ? !order.up : true};
        fill();
      });
      head.appendChild(th);
    }
    for (const r of sorted) {
      const tr = table.insertRow();
      tr.dataset.index = r.index;
      for (const c of all.slice(0, -1)) {
        const td = tr.insertCell();
        td.textContent = c.text(r);
        if (c.left) td.className = 'l';
      }
      const bar = tr.insertCell();
      bar.className = 'l';
      const p = r.std_percent;
      const width = p === null ? 0 : Math.min(200, 4 * p);
      bar.innerHTML = '<svg width="200" height="10"><rect class="sigma" width="' +
          width.toFixed(1) + '" height="10" fill="' +
          (p !== null && p > 10 ? '#d62728' : '#2ca02c') + '"/></svg>';
    }
  }
  fill();
}

// 100 sigma / |value|, or null when either is missing or the value is 0.
export function percent(value, std) {
  return value === null || std === null || value === 0 ? null
                                                       : 100 * std / Math.abs(value);
}
