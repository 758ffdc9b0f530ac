// Helpers of the browser tests: argument parsing, running morpheus-sim, reading the CSV here.
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';

export function args(argv) {
  const a = {};
  for (let i = 0; i < argv.length; i += 2) a[argv[i].replace(/^--/, '')] = argv[i + 1];
  for (const k of ['sim', 'repo', 'out']) if (!a[k]) throw new Error(`missing --${k}`);
  if (!existsSync(join(a.repo, 'tools/viewer/node_modules/playwright-core'))) {
    console.error('FAIL tools/viewer/node_modules is missing: run tools/setup.sh (npm ci in tools/viewer)');
    process.exit(1);
  }
  return a;
}

// Runs a scenario; exit 0 or 1 (an expectation failed) both leave complete outputs.
export function simulate(sim, scenario, out, sets = []) {
  const r = spawnSync(sim, [scenario, '--out', out, '--quiet', ...sets.flatMap((s) => ['--set', s])], { encoding: 'utf8' });
  if (r.status !== 0 && r.status !== 1) throw new Error(`${sim} ${scenario}: exit ${r.status}: ${r.stderr}`);
  return r.status;
}

export function readCsv(file) {
  const lines = readFileSync(file, 'utf8').trim().split('\n');
  const cols = lines[0].split(',');
  const rows = lines.slice(1).map((l) => l.split(','));
  const col = (c) => { const j = cols.indexOf(c); if (j < 0) throw new Error(`${file}: no column ${c}`); return rows.map((r) => Number(r[j])); };
  return { cols, rows, col };
}

let failures = 0;
export function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}
export function finish() {
  console.log(failures ? `${failures} check(s) failed` : 'all checks passed');
  process.exit(failures ? 1 : 0);
}

// R(q / |q|) for a quaternion [w, x, y, z] (logged ones are unit to ~1e-11 only), row-major.
export function rotation(q) {
  const m = Math.hypot(...q);
  const [w, x, y, z] = q.map((c) => c / m);
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
}
