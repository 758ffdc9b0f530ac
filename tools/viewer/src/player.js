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

// Exact slerp, q0 <- slerp(q0, q1, s). (three.js's Quaternion.slerp switches to a normalised lerp
// below 3.6 deg, which is what consecutive rows are apart: 6e-7 off at 20 Hz in the corkscrew.)
// The angle between the 4-vectors from atan2(|q1 - q0|, |q1 + q0|), well conditioned near 0.
export function slerp(q0, q1, s) {
  if (q0.dot(q1) < 0) q1.set(-q1.x, -q1.y, -q1.z, -q1.w);
  const d = Math.hypot(q1.x - q0.x, q1.y - q0.y, q1.z - q0.z, q1.w - q0.w);
  const a = Math.hypot(q1.x + q0.x, q1.y + q0.y, q1.z + q0.z, q1.w + q0.w);
  const th = 2 * Math.atan2(d, a);
  const k0 = th < 1e-9 ? 1 - s : Math.sin((1 - s) * th) / Math.sin(th);
  const k1 = th < 1e-9 ? s : Math.sin(s * th) / Math.sin(th);
  return q0.set(k0 * q0.x + k1 * q1.x, k0 * q0.y + k1 * q1.y, k0 * q0.z + k1 * q1.z, k0 * q0.w + k1 * q1.w).normalize();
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
        // The logged quaternion is unit only to the integrator's tolerance (|q| - 1 ~ 1e-11): the
        // attitude is R(q / |q|), as the simulator's rotationWB takes it.
        this.q0.set(x[i], y[i], z[i], w[i]).normalize();
        if (s > 0) slerp(this.q0, this.q1.set(x[i + 1], y[i + 1], z[i + 1], w[i + 1]).normalize(), s);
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
