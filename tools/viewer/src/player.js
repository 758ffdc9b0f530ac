// Driving the scene graph from the CSV at a time t: linear interpolation between the two rows around
// t for positions, shortest-arc interpolation for angles, slerp for the body quaternion; at a row's
// time the row itself (bit for bit, up to the double arithmetic of three.js's matrices).
import * as THREE from 'three';

export function rowIndex(ts, t) {
  if (t <= ts[0]) return [0, 0];
  const n = ts.length;
  if (t >= ts[n - 1]) return [n - 1, 0];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] <= t) lo = mid; else hi = mid;
  }
  return [lo, (t - ts[lo]) / (ts[lo + 1] - ts[lo])];
}

const lerp = (col, i, s) => (s === 0 ? col[i] : col[i] + s * (col[i + 1] - col[i]));
const wrap = (a) => a - 2 * Math.PI * Math.round(a / (2 * Math.PI));

// Spin angles: the integral of the rotor speed (trapezoid rule), so a rotor turns as logged.
function spinAngles(ts, omega) {
  const a = new Float64Array(ts.length);
  for (let i = 1; i < ts.length; ++i) a[i] = a[i - 1] + 0.5 * (omega[i] + omega[i - 1]) * (ts[i] - ts[i - 1]);
  return a;
}

export class Player {
  constructor(csv, nodes, warn) {
    this.csv = csv;
    this.nodes = nodes;
    this.ts = csv.data.t;
    this.drives = [];
    for (const [name, g] of nodes) {
      const d = g.userData.spec.drive;
      if (!d) continue;
      const need = [].concat(d.translation || [], d.rotation || [], d.angle || [], d.spin || []);
      const missing = need.filter((c) => !(csv.data[c] instanceof Float64Array));
      if (missing.length) { warn(`node ${name}: column(s) ${missing.join(' ')} not in the CSV; the node is not driven`); continue; }
      const entry = { g, d, axis: new THREE.Vector3(...(g.userData.spec.axis || [0, 0, 1])).normalize() };
      if (d.spin) entry.spin = spinAngles(this.ts, csv.data[d.spin]);
      this.drives.push(entry);
    }
    this.q0 = new THREE.Quaternion();
    this.q1 = new THREE.Quaternion();
  }

  get t0() { return this.ts[0]; }
  get t1() { return this.ts[this.ts.length - 1]; }

  value(col, t) {
    const [i, s] = rowIndex(this.ts, t);
    return lerp(this.csv.data[col], i, s);
  }

  apply(t) {
    const [i, s] = rowIndex(this.ts, t);
    const D = this.csv.data;
    for (const { g, d, axis, spin } of this.drives) {
      if (d.translation) g.position.set(...d.translation.map((c) => lerp(D[c], i, s)));
      if (d.rotation) {
        const [w, x, y, z] = d.rotation.map((c) => D[c]);
        this.q0.set(x[i], y[i], z[i], w[i]);
        if (s > 0) { this.q1.set(x[i + 1], y[i + 1], z[i + 1], w[i + 1]); this.q0.slerp(this.q1, s); }
        g.quaternion.copy(this.q0);
      }
      if (d.angle) {
        const a = D[d.angle];
        g.quaternion.setFromAxisAngle(axis, s === 0 ? a[i] : a[i] + s * wrap(a[i + 1] - a[i]));
      }
      if (spin) g.quaternion.setFromAxisAngle(axis, lerp(spin, i, s));
    }
  }
}
