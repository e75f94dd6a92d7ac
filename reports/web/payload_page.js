// The payload report's and the drive-gain report's tables, from the
// report JSON the page embeds: each estimated quantity with its value,
// sigma, %sigma and a bar, sorted by a click on a column's header.
import {parameterTable, percent} from './parameter_table.js';

const report = JSON.parse(document.getElementById('report').textContent);
const row = (index, name, value, std) =>
    ({index, name, value, std, std_percent: percent(value, std)});
const named = [{key: 'name', label: 'quantity', text: r => r.name, left: true}];

if (report.task === 'payload') {
  const p = report.payload;
  const rows = [row(1, 'mass [kg]', p.mass, p.mass_std)];
  ['x', 'y', 'z'].forEach((a, k) =>
    rows.push(row(rows.length + 1, 'com ' + a + ' [m]', p.com[k], p.com_std[k])));
  ['Ixx', 'Ixy', 'Iyy', 'Ixz', 'Iyz', 'Izz'].forEach((e, k) =>
    rows.push(row(rows.length + 1, e + ' about the com [kg m\u00b2]',
                  p.inertia[k], p.inertia_std[k])));
  parameterTable(document.getElementById('payload-parameters'), rows, named);
}
if (report.task === 'drive_gains') {
  // Its unknown payload parameters are among the base parameters below.
  parameterTable(
      document.getElementById('gains'),
      report.drive_gains.map((g, k) => ({
        ...row(k + 1, 'joint ' + g.joint + ' [N m per unit]', g.value, g.std),
        nominal: g.nominal})),
      [...named, {key: 'nominal', label: 'nominal', text: r => r.nominal.toPrecision(6)}]);
}
if (report.task === 'drive_gains') {
  parameterTable(
      document.getElementById('parameters'),
      report.base_parameters.map((b, k) => row(k + 1, b.expression, b.value, b.std)),
      [{key: 'name', label: 'combination', text: r => r.name, left: true}]);
}
document.body.setAttribute('data-rendered', 'yes');
