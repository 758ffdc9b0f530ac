// Validate glTF 2.0 files with the Khronos glTF-Validator (npm gltf-validator, pinned in
// package-lock.json; `npm ci` in this folder, as tools/setup.sh does).
//   node tools/gltf/validate.mjs FILE...
// Prints each file's issue counts and every error and warning; exits 1 if any file has an error
// (or cannot be read), 2 on a usage error.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

async function validate(file) {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,  // report all of them
    // A self-contained file references nothing outside it: any external resource is an error.
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource '${uri}' in a self-contained file`)),
  });
  const n = report.issues;
  console.log(`${file}: ${n.numErrors} errors, ${n.numWarnings} warnings, ${n.numInfos} infos, ${n.numHints} hints`);
  for (const m of n.messages) {
    if (m.severity > 1) continue;  // 0 error, 1 warning, 2 info, 3 hint
    console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} at ${m.pointer ?? ''}: ${m.message}`);
  }
  return n.numErrors;
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node tools/gltf/validate.mjs FILE...');
  process.exit(2);
}
let failed = 0;
for (const f of files) {
  try {
    if ((await validate(f)) > 0) ++failed;
  } catch (e) {
    console.log(`${f}: cannot validate: ${e?.message ?? e}`);
    ++failed;
  }
}
process.exit(failed > 0 ? 1 : 0);
