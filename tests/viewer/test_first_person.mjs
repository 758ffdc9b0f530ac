// First-person frames of the corkscrew (ctest ViewerFirstPerson, LABELS browser): tools/render_frames
// renders the body camera's view at log-row times with the target as a small unlit magenta sphere
// (radius 0.02 m, drawn over the post it sits inside); the centroid of its pixels must agree with
// the run's cam_u cam_v (model/camera.cpp's pinhole: u right from the left edge, v down from the
// top, principal point at the image centre, f_u from hfov and f_v from vfov separately).
// Tolerance 0.5 px: the sphere's image is a near-circular disc (16-160 pixels here) whose exact
// centroid is the projected centre to (r/d)^2 x its offset from the image centre (< 0.01 px);
// counting whole pixels (a pixel is in when its centre is covered) moves the centroid by a fraction
// of a pixel at these sizes (measured up to 0.19 px); the CSV's pose has 17 digits.
// Two runs: the corkscrew as shipped (camera locked on the target: near the image centre), and
// with the camera moved off the optical axis through the centre of mass (position [0.15, 0.3,
// 0.2]): the target then sits ~60-170 px off centre, so u's direction, v's direction and both
// focal lengths are exercised.
import { spawnSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { args, simulate, readCsv, check, finish } from './common.mjs';
import { readPng, centroid } from './png.mjs';

const a = args(process.argv.slice(2));
rmSync(a.out, { recursive: true, force: true });
mkdirSync(a.out, { recursive: true });
const magenta = (r, g, b) => r > 200 && g < 80 && b > 200;

function frames(label, sets, rows) {
  const run = join(a.out, label);
  simulate(a.sim, join(a.repo, 'scenarios/corkscrew.yaml'), run, sets);
  const csv = readCsv(join(run, 'trajectory.csv'));
  const t = csv.col('t'), u = csv.col('cam_u'), v = csv.col('cam_v');
  const times = rows.map((i) => t[i]);
  const r = spawnSync(join(a.repo, 'tools/render_frames'), [run, '--out', join(run, 'frames'), '--times', times.join(',')], { encoding: 'utf8' });
  check(r.status === 0, `${label}: render_frames exit ${r.status} ${r.stderr.trim()}`);
  if (r.status !== 0) return;
  const list = JSON.parse(readFileSync(join(run, 'frames', 'frames.json'), 'utf8'));
  let worst = 0, offCentre = 0, sizes = true;
  rows.forEach((i, k) => {
    const img = readPng(join(run, 'frames', list.frames[k].file));
    sizes &&= img.width === 640 && img.height === 480;
    const c = centroid(img, magenta);
    const e = Math.hypot(c.u - u[i], c.v - v[i]);
    console.log(`  ${label} t = ${t[i]} s: marker ${c.n} px at (${c.u.toFixed(2)}, ${c.v.toFixed(2)}), CSV (${u[i].toFixed(2)}, ${v[i].toFixed(2)}), error ${e.toFixed(3)} px`);
    worst = Math.max(worst, c.n > 0 ? e : Infinity);
    offCentre = Math.max(offCentre, Math.hypot(u[i] - 320, v[i] - 240));
  });
  check(sizes, `${label}: frames are 640 x 480 px (the camera's image size)`);
  check(worst <= 0.5, `${label}: target centroid vs cam_u cam_v, max error ${worst.toFixed(3)} px <= 0.5 px over ${rows.length} frames (up to ${offCentre.toFixed(0)} px off centre)`);
  return offCentre;
}

// The corkscrew with its export (the camera from replay.json's camera node, the scene from
// flight.glb); the offset camera without (from summary.json's world.camera and the mesh files).
frames('corkscrew', ['output.export=true'], [0, 60, 200, 333, 480, 560, 640]);
const off = frames('offset_camera', ['vehicle.camera.position=[0.15,0.3,0.2]'], [0, 80, 200, 333, 480, 600]);
check(off > 50, `offset_camera: the target is far from the image centre (${off?.toFixed(0)} px), so the check sees the conventions`);
finish();
