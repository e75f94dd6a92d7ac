// The preview's plots: per joint q, qd, qdd and the nominal torque over
// time against their limits, each path (the flange's, a tree's other
// leaves) from above and from the side with the floor and the box, and the
// closest link pairs' capsule distances. Drawn from the page's embedded
// data by plot.js, so that every number can be read back.
import {plot} from './plot.js';

const data = JSON.parse(document.getElementById('data').textContent);
const joints = document.getElementById('joints');
const t = data.t;
data.joints.forEach((j, i) => {
  const row = document.createElement('div');
  row.className = 'row';
  joints.appendChild(row);
  const n = i + 1, lim = j.limits, unit = j.prismatic ? 'm' : 'rad';
  const sym = v => (v === null ? [] : [-v, v]);
  const time = {xs: t, xLabel: 't [s]'};
  plot(row, {...time, title: j.name + ': position', series: 'q' + n,
             ys: j.q, yLabel: 'q [' + unit + ']',
             lines: lim.q.filter(v => v !== null)});
  plot(row, {...time, title: j.name + ': velocity', series: 'qd' + n,
             ys: j.qd, yLabel: 'qd [' + unit + '/s]', lines: sym(lim.qd)});
  plot(row, {...time, title: j.name + ': acceleration', series: 'qdd' + n,
             ys: j.qdd, yLabel: 'qdd [' + unit + '/s\u00b2]',
             lines: sym(lim.qdd)});
  if (j.tau) {
    const off = lim.tau !== null && Math.max(...j.tau.map(Math.abs)) < lim.tau;
    plot(row, {...time, series: 'tau' + n, ys: j.tau,
               title: j.name + ': nominal torque' +
                   (lim.tau === null ? '' : ' (limit \u00b1' +
                    lim.tau.toPrecision(3) + (off ? ', off the scale)' : ')')),
               yLabel: j.prismatic ? 'force [N]' : 'tau [N m]',
               lines: sym(lim.tau), fitLines: false});
  }
});
const path = document.getElementById('path');
const box = data.box;
const floor = data.floor === undefined ? [] : [data.floor];
// A path seen from above and from the side, the box and floor with it.
function views(name, series, p) {
  plot(path, {title: name + ' from above', series: series + '_xy',
              xs: p.x, ys: p.y, xLabel: 'x [m]', yLabel: 'y [m]',
              rects: box ? [[box.min[0], box.min[1], box.max[0], box.max[1]]] : [],
              equal: true});
  plot(path, {title: name + ' from the side, floor dashed',
              series: series + '_xz', xs: p.x, ys: p.z, xLabel: 'x [m]',
              yLabel: 'z [m]', lines: floor,
              rects: box ? [[box.min[0], box.min[2], box.max[0], box.max[2]]] : [],
              equal: true});
}
views('flange', 'flange', data.flange);
// A tree's other leaves, each as the flange.
data.tips.forEach(tip => views(tip.link, 'tip' + tip.joint, tip));
const links = document.getElementById('links');
(data.link_pairs || []).forEach(p => {
  const [a, b] = p.bodies;
  const shapes = p.shape_distance === undefined || p.shape_distance === null
      ? '' : ' (meshes at least ' + p.shape_distance.toFixed(4) + ' m)';
  plot(links, {title: p.links[0] + ' to ' + p.links[1] + shapes,
               series: 'link_distance_' + a + '_' + b, xs: t, ys: p.distance,
               xLabel: 't [s]', yLabel: 'capsules apart [m]',
               lines: [data.min_link_distance]});
});
document.body.setAttribute('data-rendered', 'yes');
