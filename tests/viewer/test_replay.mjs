// End-to-end browser test of the replay viewer (ctest ViewerReplay, LABELS browser): morpheus-sim
// runs the corkscrew, tools/view serves it, Debian's Chromium loads the page, plays it, and the
// vehicle's pose read back from the page's scene graph is compared with trajectory.csv:
//  - at a row's time: the row itself, to double precision (|dp| <= 1e-12 m: a 4 m coordinate
//    through a few products of the 4x4 matrices, each rounding at 2.2e-16 relative, is ~1e-15 off;
//    R elementwise <= 1e-12 likewise);
//  - between rows the page interpolates linearly (positions) and by slerp (attitude): it must equal
//    the test's own interpolation of the two rows to 1e-12, and be within the linear interpolation
//    error s(1-s) dt^2/2 max|a| of the cubic Hermite interpolant built from the rows' velocities
//    (max|a| from the rows' velocity differences, doubled for the peak inside an interval);
//  - gimbal arm 1: the inner stage's thrust axis equals R_WB [sin a cos b, -sin b, cos a cos b].
// Bad input: a directory without a run, a truncated CSV and a missing mesh each give a message on
// the page and the console, never a blank page. Screenshots go to --out.
import { cpSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { args, simulate, readCsv, check, finish, rotation } from './common.mjs';
import { readPng, distinctColours } from './png.mjs';

const a = args(process.argv.slice(2));
const { startServer, launchBrowser, openPage } = await import(join(a.repo, 'tools/viewer/lib/browser.mjs'));
rmSync(a.out, { recursive: true, force: true });
mkdirSync(a.out, { recursive: true });
// The corkscrew twice: with the export (the page builds the scene from flight.glb + replay.json)
// and without (from summary.json and the mesh files); the CSVs are the same.
const run = join(a.out, 'corkscrew');
simulate(a.sim, join(a.repo, 'scenarios/corkscrew.yaml'), run, ['output.export=true']);
const plain = join(a.out, 'corkscrew_plain');
simulate(a.sim, join(a.repo, 'scenarios/corkscrew.yaml'), plain);
check(readFileSync(join(run, 'trajectory.csv'), 'utf8') === readFileSync(join(plain, 'trajectory.csv'), 'utf8'), 'the CSV is the same with and without the export');
const csv = readCsv(join(run, 'trajectory.csv'));
const C = Object.fromEntries(['t', 'px', 'py', 'pz', 'vx', 'vy', 'vz', 'qw', 'qx', 'qy', 'qz', 'alpha1', 'beta1'].map((c) => [c, csv.col(c)]));
const n = C.t.length;
const { browser, close } = await launchBrowser();

const maxAbs = (u, v) => Math.max(...u.map((x, i) => Math.abs(x - v[i])));
const maxAbsM = (A, B) => Math.max(...A.map((r, i) => maxAbs(r, B[i])));
const matvec = (R, v) => R.map((r) => r[0] * v[0] + r[1] * v[1] + r[2] * v[2]);

async function poseAt(page, t) {
  return page.evaluate((tt) => { window.morpheusViewer.seek(tt); return { body: window.morpheusViewer.bodyWorldPose(), beta1: window.morpheusViewer.nodeWorldPose('arm1_beta'), alpha1: window.morpheusViewer.nodeWorldPose('arm1_alpha') }; }, t);
}

function slerp(qa, qb, s) {
  const unit = (q) => q.map((c) => c / Math.hypot(...q));
  const q0 = unit(qa), q1 = unit(qb);
  let d = q0.reduce((acc, x, i) => acc + x * q1[i], 0);
  const b = d < 0 ? q1.map((x) => -x) : q1;
  d = Math.abs(d);
  const th = Math.acos(Math.min(1, d));
  if (th < 1e-12) return q0;
  const k0 = Math.sin((1 - s) * th) / Math.sin(th), k1 = Math.sin(s * th) / Math.sin(th);
  return q0.map((x, i) => k0 * x + k1 * b[i]);
}

async function checkRun(server, source, full) {
  const { page, consoleLines } = await openPage(browser, server.url);
  check(await page.evaluate(() => window.morpheusViewer.status()) === 'ready', `${source}: page ready (errors: ${await page.evaluate(() => window.morpheusViewer.errors().join('; '))})`);
  const info = await page.evaluate(() => [window.morpheusViewer.source(), window.morpheusViewer.warnings(), window.morpheusViewer.nodeNames().length]);
  check(info[0] === source && info[1].length === 0 && info[2] === 18, `scene from ${info[0]} (expected ${source}), 18 vehicle nodes (${info[2]}), no warnings ${JSON.stringify(info[1])}`);
  const range = await page.evaluate(() => window.morpheusViewer.range());
  check(range[0] === C.t[0] && range[1] === C.t[n - 1], `time range ${range} is the CSV's ${C.t[0]}..${C.t[n - 1]}`);
  // Play: the cursor moves forward, and the pose where it stops is the CSV's there.
  await page.evaluate(() => { window.morpheusViewer.seek(0); window.morpheusViewer.play(4); });
  await page.waitForFunction(() => window.morpheusViewer.time() > 1.0, null, { timeout: 60000 });
  const tPlay = await page.evaluate(() => { window.morpheusViewer.pause(); return window.morpheusViewer.time(); });
  check(tPlay > 1.0, `playing advanced the cursor to t = ${tPlay.toFixed(3)} s`);
  let worstP = 0, worstR = 0, worstAxis = 0;
  for (const i of [0, 1, 137, 200, 400, 555, n - 2, n - 1]) {
    const { body, beta1, alpha1 } = await poseAt(page, C.t[i]);
    const p = [C.px[i], C.py[i], C.pz[i]], R = rotation([C.qw[i], C.qx[i], C.qy[i], C.qz[i]]);
    worstP = Math.max(worstP, maxAbs(body.p, p), maxAbs(alpha1.p, p.map((x, k) => x + matvec(R, [0.2, 0.2, 0])[k])));
    worstR = Math.max(worstR, maxAbsM(body.R, R));
    const al = C.alpha1[i], be = C.beta1[i];
    const axis_W = matvec(R, [Math.sin(al) * Math.cos(be), -Math.sin(be), Math.cos(al) * Math.cos(be)]);
    worstAxis = Math.max(worstAxis, maxAbs(beta1.R.map((r) => r[2]), axis_W));
  }
  check(worstP <= 1e-12, `${source}: at row times: body and arm-1 gimbal positions = CSV, max error ${worstP.toExponential(2)} m <= 1e-12 m`);
  check(worstR <= 1e-12, `${source}: at row times: R_WB = R(qw..qz), max element error ${worstR.toExponential(2)} <= 1e-12`);
  check(worstAxis <= 1e-12, `${source}: arm 1 thrust axis = R_WB [sin a cos b, -sin b, cos a cos b], max error ${worstAxis.toExponential(2)}`);
  if (!full) { await page.close(); return; }
  // Between rows.
  let aMax = 0;
  for (let i = 1; i < n; ++i) aMax = Math.max(aMax, Math.hypot(C.vx[i] - C.vx[i - 1], C.vy[i] - C.vy[i - 1], C.vz[i] - C.vz[i - 1]) / (C.t[i] - C.t[i - 1]));
  let worstLerp = 0, worstSlerp = 0, hermiteOk = true, worstHermite = 0, bound = 0;
  for (const [i, s] of [[10, 0.37], [150, 0.5], [300, 0.81], [500, 0.13], [Math.floor(tPlay * 20), 0.5]]) {
    const dt = C.t[i + 1] - C.t[i], t = C.t[i] + s * dt;
    const { body } = await poseAt(page, t);
    const lin = ['px', 'py', 'pz'].map((c) => C[c][i] + s * (C[c][i + 1] - C[c][i]));
    worstLerp = Math.max(worstLerp, maxAbs(body.p, lin));
    const q = slerp([C.qw[i], C.qx[i], C.qy[i], C.qz[i]], [C.qw[i + 1], C.qx[i + 1], C.qy[i + 1], C.qz[i + 1]], s);
    worstSlerp = Math.max(worstSlerp, maxAbsM(body.R, rotation(q)));
    const h00 = 2 * s ** 3 - 3 * s ** 2 + 1, h10 = s ** 3 - 2 * s ** 2 + s, h01 = -2 * s ** 3 + 3 * s ** 2, h11 = s ** 3 - s ** 2;
    const herm = ['x', 'y', 'z'].map((k) => h00 * C[`p${k}`][i] + h10 * dt * C[`v${k}`][i] + h01 * C[`p${k}`][i + 1] + h11 * dt * C[`v${k}`][i + 1]);
    const tol = s * (1 - s) * dt * dt / 2 * 2 * aMax + 1e-9;
    const err = Math.hypot(...body.p.map((x, k) => x - herm[k]));
    worstHermite = Math.max(worstHermite, err);
    bound = Math.max(bound, tol);
    hermiteOk &&= err <= tol;
  }
  check(worstLerp <= 1e-12, `between rows: position = linear interpolation of the rows, max error ${worstLerp.toExponential(2)} m`);
  check(worstSlerp <= 1e-12, `between rows: attitude = slerp of the rows, max element error ${worstSlerp.toExponential(2)}`);
  check(hermiteOk, `between rows: within the interpolation bound of the Hermite interpolant: max ${worstHermite.toExponential(2)} m (bound up to ${bound.toExponential(2)} m, max|a| ${aMax.toFixed(3)} m/s^2)`);
  await page.evaluate(() => window.morpheusViewer.seek(12.0));
  await page.waitForTimeout(300);
  await page.screenshot({ path: join(a.out, 'replay.png') });
  const img = readPng(join(a.out, 'replay.png'));
  check(distinctColours(img) > 100, `screenshot replay.png ${img.width} x ${img.height}: ${distinctColours(img)} distinct colours (not blank)`);
  check(!consoleLines.some((l) => l.startsWith('error') || l.startsWith('pageerror')), `no console errors (${consoleLines.filter((l) => l.startsWith('error')).join(' | ')})`);
  await page.close();
}

// Bad input: the page shows a message (and logs it), the status says so.
async function badInput(dir, expect, label, wantStatus) {
  const server = await startServer(dir);
  try {
    const { page, consoleLines } = await openPage(browser, server.url);
    const st = await page.evaluate(() => ({ s: window.morpheusViewer.status(), e: window.morpheusViewer.errors(), w: window.morpheusViewer.warnings() }));
    const shown = await page.evaluate(() => document.getElementById('messages').innerText);
    const msgs = [...st.e, ...st.w];
    check(st.s === wantStatus && msgs.some((m) => expect.test(m)) && expect.test(shown) && consoleLines.some((l) => expect.test(l)),
      `${label}: status ${st.s}, message on the page and console: ${msgs.join(' | ')}`);
    await page.screenshot({ path: join(a.out, `bad_${label.replace(/\W+/g, '_')}.png`) });
    await page.close();
  } finally { server.stop(); }
}

try {
  const server = await startServer(run);
  try { await checkRun(server, 'flight.glb', true); } finally { server.stop(); }
  const server2 = await startServer(plain);
  try { await checkRun(server2, 'mesh files', false); } finally { server2.stop(); }
  const empty = join(a.out, 'empty');
  mkdirSync(empty);
  await badInput(empty, /no run here/, 'directory without a run', 'error');
  const trunc = join(a.out, 'truncated');
  cpSync(run, trunc, { recursive: true });
  const text = readFileSync(join(run, 'trajectory.csv'), 'utf8');
  const cut = text.indexOf('\n', Math.floor(text.length / 2)) + 40;   // 40 characters into a row
  writeFileSync(join(trunc, 'trajectory.csv'), text.slice(0, cut));
  const line = text.slice(0, cut).split('\n').length;
  await badInput(trunc, new RegExp(`trajectory\\.csv:${line}: .*truncated`), 'truncated CSV', 'ready');
  const badglb = join(a.out, 'bad_glb');
  cpSync(run, badglb, { recursive: true });
  writeFileSync(join(badglb, 'flight.glb'), readFileSync(join(run, 'flight.glb')).subarray(0, 1000));
  await badInput(badglb, /flight\.glb: cannot load.*using the mesh files/, 'truncated flight.glb', 'ready');
  const nomesh = join(a.out, 'missing_mesh');
  cpSync(plain, nomesh, { recursive: true });
  const summary = JSON.parse(readFileSync(join(plain, 'summary.json'), 'utf8'));
  summary.world.meshes[0].file = 'meshes/no_such_mesh.glb';
  writeFileSync(join(nomesh, 'summary.json'), JSON.stringify(summary));
  await badInput(nomesh, /no_such_mesh\.glb/, 'missing mesh', 'ready');
  // A batch directory: its runs listed, one opened by ?run=.
  const batch = join(a.out, 'batch');
  cpSync(plain, join(batch, 'a', 'corkscrew'), { recursive: true });
  cpSync(trunc, join(batch, 'b'), { recursive: true });
  const bs = await startServer(batch);
  try {
    const { page } = await openPage(browser, bs.url);
    const runs = await page.evaluate(() => [window.morpheusViewer.status(), window.morpheusViewer.state.runs.map((r) => r.dir)]);
    check(runs[0] === 'batch' && JSON.stringify(runs[1]) === '["a/corkscrew","b"]', `batch directory listed as ${JSON.stringify(runs)}`);
    await page.close();
    const { page: p2 } = await openPage(browser, `${bs.url}?run=a%2Fcorkscrew`);
    const one = await p2.evaluate(() => [window.morpheusViewer.status(), window.morpheusViewer.range()]);
    check(one[0] === 'ready' && one[1][1] === C.t[n - 1], `a batch's run opens: ${JSON.stringify(one)}`);
    await p2.close();
  } finally { bs.stop(); }
  const badjson = join(a.out, 'bad_summary');
  cpSync(run, badjson, { recursive: true });
  writeFileSync(join(badjson, 'summary.json'), '{"name": "x", ');
  await badInput(badjson, /summary\.json.*not valid JSON/, 'broken summary.json', 'error');
} finally {
  await close();
}
finish();
