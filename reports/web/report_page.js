// The identification report's figures, drawn from the report JSON the
// page embeds (plot.js, so that every number can be read back): per log
// its clock and where samples were not fitted; per joint measured against
// predicted torque, the residual over time, its histogram against the noise
// model and its autocorrelation, and the validation log's torques; the
// base parameters as a table sorted by a click on its header.
import {parameterTable} from './parameter_table.js';
import {plot} from './plot.js';

const report = JSON.parse(document.getElementById('report').textContent);
const names = report.joints || report.residual_rms.map((_, i) => 'joint ' + (i + 1));

// Each log's clock (the largest step in each stretch of samples, with the
// median and the gap threshold) and the stretches not fitted, by reason.
const reasonColour = {
  'margin': '#bbbbbb', 'gap': '#d62728', 'short segment': '#9467bd',
  'reversal': '#ff7f0e', 'below min speed': '#2ca02c'};
const health = document.getElementById('health');
report.logs.forEach((log, i) => {
  const p = log.preparation;
  const row = document.createElement('div');
  row.className = 'row';
  health.appendChild(row);
  const gap = report.preparation.max_gap_steps * p.median_step;
  plot(row, {title: 'log ' + (i + 1) + ': clock, the largest step per stretch',
             series: 'clock' + (i + 1), xs: p.clock_profile.t,
             ys: p.clock_profile.largest_step, lines: [p.median_step, gap],
             xLabel: 't [s]', yLabel: 'step [s]', zeroY: true});
  const reasons = [...new Set(p.dropped.map(d => d.reason))];
  const legend = document.createElement('div');
  legend.className = 'legend';
  for (const reason of reasons) {
    const key = document.createElement('span');
    key.innerHTML = '<b style="background:' + reasonColour[reason] +
        '">&nbsp;&nbsp;&nbsp;</b> ' + reason + ' ';
    legend.appendChild(key);
  }
  plot(row, {title: 'log ' + (i + 1) + ': not fitted' +
                 (reasons.length ? ' (' + reasons.join(', ') + ')' : ': none'),
             series: 'dropped' + (i + 1), xs: [p.t_first, p.t_last], ys: [1, 1],
             zeroY: true, xLabel: 't [s]', yLabel: 'fitted',
             bands: p.dropped.map(d => ({
               from: d.from, to: d.to, color: reasonColour[d.reason],
               label: d.reason + ': ' + d.samples + ' samples, ' + d.from +
                   ' to ' + d.to + ' s'}))});
  row.appendChild(legend);
});

// Per joint.
const t = report.plot.t;
const column = (rows, i) => rows.map(r => r[i]);
const shape = report.residual_correlation;
const joints = document.getElementById('joints');
names.forEach((name, i) => {
  const n = i + 1;
  const heading = document.createElement('h3');
  heading.textContent = name + ': residual RMS ' +
      report.residual_rms[i].toPrecision(4) + ' N m, noise model sigma ' +
      report.joint_sigma[i].toPrecision(4) + ' N m';
  joints.appendChild(heading);
  const row = document.createElement('div');
  row.className = 'row';
  joints.appendChild(row);
  const measured = column(report.plot.measured, i);
  const predicted = column(report.plot.predicted, i);
  plot(row, {title: 'torque', series: 'tau' + n, xs: t, ys: measured,
             more: [{name: 'predicted', xs: t, ys: predicted, color: '#d62728'}],
             xLabel: 't [s]', yLabel: 'tau [N m]'});
  plot(row, {title: 'residual, measured - predicted', series: 'residual' + n,
             xs: t, ys: measured.map((m, k) => m - predicted[k]),
             xLabel: 't [s]', yLabel: 'residual [N m]'});
  if (shape && shape.histogram) {
    const h = shape.histogram, sigma = h.sigma[i], counts = h.counts[i];
    const bins = counts.length, width = 2 * h.sigmas * sigma / bins;
    const total = counts.reduce((a, b) => a + b, 0) + h.below[i] + h.above[i];
    const edge = k => -h.sigmas * sigma + k * width;
    // The noise model's Gaussian as expected counts per bin.
    const xs = [], ys = [];
    for (let k = 0; k <= 200; ++k) {
      const x = edge(0) + k * (edge(bins) - edge(0)) / 200;
      xs.push(x);
      ys.push(total * width * Math.exp(-0.5 * (x / sigma) ** 2) /
              (sigma * Math.sqrt(2 * Math.PI)));
    }
    plot(row, {title: 'residual histogram' +
                   (h.below[i] + h.above[i] ? ' (' + h.below[i] + ' below, ' +
                    h.above[i] + ' above)' : ''),
               series: 'histogram' + n,
               bars: counts.map((c, k) => ({x0: edge(k), x1: edge(k + 1), y: c})),
               more: [{name: 'noise model', xs: xs, ys: ys, color: '#d62728'}],
               xLabel: 'residual [N m]', yLabel: 'samples'});
    const acf = shape.autocorrelation[i];
    const lags = acf.map((_, k) => (shape.lag_step ? k * shape.lag_step : k));
    const band = 1.96 / Math.sqrt(report.samples);
    plot(row, {title: 'residual autocorrelation (white: inside the dashes)',
               series: 'autocorrelation' + n, xs: lags, ys: acf,
               lines: [-band, band], zeroY: true,
               xLabel: shape.lag_step ? 'lag [s]' : 'lag [samples]',
               yLabel: 'autocorrelation'});
  }
  const v = report.validation && report.validation.plot;
  if (v && v.t.length) {
    plot(row, {title: 'validation log', series: 'validation' + n, xs: v.t,
               ys: column(v.measured, i),
               more: [{name: 'predicted', xs: v.t, ys: column(v.predicted, i),
                       color: '#d62728'}],
               xLabel: 't [s]', yLabel: 'tau [N m]'});
  }
});

// The base parameters, sorted by a click on a column's header.
parameterTable(document.getElementById('parameters'),
               report.base_parameters.map((b, k) => ({...b, index: k + 1})),
               [{key: 'name', label: 'name', text: r => r.name, left: true},
                {key: 'expression', label: 'combination', text: r => r.expression,
                 left: true}]);
document.body.setAttribute('data-rendered', 'yes');
