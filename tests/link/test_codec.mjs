// The simulator's MAVLink 2 codec (lib/morpheus/link/mavlink.hpp) against node-mavlink, an
// independent implementation (tools/mavlink, pinned by its package-lock.json; docs/px4.md):
//   - the message tables: id, CRC_EXTRA (node's calculateCrcExtra over node's own field list, and
//     node's generated MAGIC_NUMBER), payload length;
//   - node -> us: CASES random messages of each type serialised by node-mavlink are the bytes our
//     encoder writes from the same values, and our parser (fed the frames as one stream in random
//     chunks) decodes them to the same values;
//   - us -> node: CASES random messages of each type from our encoder split, checked (CRC) and
//     decoded by node-mavlink's MavLinkPacketSplitter / MavLinkPacketParser to the same values,
//     and node serialises those values to our bytes.
// Values: each element zero with probability 1/4 (so that payloads end in zeros and are trimmed),
// else random bits (floats any non-NaN bit pattern). The only difference allowed: a payload that is
// all zeros, which node-mavlink trims to length 0 and MAVLink (and we) to length 1 ("the first byte
// is never truncated"); both readers accept both forms, and that is checked too.
//
//   node test_codec.mjs --tool PATH/mavlink_tool --repo REPO [--cases N]
import { spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { PassThrough } from 'node:stream';
import path from 'node:path';

const args = Object.fromEntries(process.argv.slice(2).reduce((a, v, i, all) => (v.startsWith('--') ? [...a, [v.slice(2), all[i + 1]]] : a), []));
const CASES = Number(args.cases || 3000);
const require = createRequire(path.resolve(args.repo, 'tools/mavlink/package.json'));
const mav = require('node-mavlink');
const REG = { ...mav.minimal.REGISTRY, ...mav.common.REGISTRY };
const CLASSES = [0, 93, 107, 113, 115].map((id) => REG[id]);

let failures = 0;
function check(ok, what) {
  if (!ok) {
    failures += 1;
    if (failures <= 20) console.error('FAIL:', what);
  }
}

function tool(mode, input, extra = []) {
  const r = spawnSync(args.tool, [mode, ...extra], { input, maxBuffer: 1 << 30, encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`mavlink_tool ${mode}: exit ${r.status}: ${r.stderr}`);
  return r.stdout.split('\n').filter((l) => l.length);
}

// Field elements in wire order, as (field, element index).
function elements(clazz) {
  const out = [];
  for (const f of clazz.FIELDS) for (let e = 0; e < (f.length || 1); e += 1) out.push([f, e]);
  return out;
}
const isFloat = (f) => f.type.startsWith('float');
const scratch = Buffer.alloc(8);
function floatOfBits(bits) { scratch.writeUInt32LE(Number(bits)); return scratch.readFloatLE(0); }
function bitsOfFloat(x) { scratch.writeFloatLE(x); return BigInt(scratch.readUInt32LE(0)); }

// Value-line tokens (mavlink_tool's format) of a node message, and back.
function tokensOf(clazz, msg) {
  return elements(clazz).map(([f, e]) => {
    const v = f.length ? msg[f.name][e] : msg[f.name];
    return isFloat(f) ? bitsOfFloat(v).toString() : BigInt(v).toString();
  });
}
function messageOf(clazz, tokens) {
  const msg = new clazz();
  elements(clazz).forEach(([f, e], i) => {
    const t = tokens[i];
    const big = f.type.startsWith('uint64') || f.type.startsWith('int64');
    const v = isFloat(f) ? floatOfBits(BigInt(t)) : big ? BigInt(t) : Number(t);
    if (f.length) {
      if (e === 0) msg[f.name] = [];
      msg[f.name].push(v);
    } else msg[f.name] = v;
  });
  return msg;
}

function nodeFrame(clazz, msg, seq, sysid, compid) {
  return new mav.MavLinkProtocolV2(sysid, compid).serialize(msg, seq);
}

// A random element: zero 1/4 of the time, else random bits of the type (floats non-NaN).
function randomTokens(clazz, allZero) {
  return elements(clazz).map(([f]) => {
    if (allZero || Math.random() < 0.25) return '0';
    const bytes = f.size;
    let u = 0n;
    for (let b = 0; b < bytes; b += 1) u = (u << 8n) | BigInt(Math.floor(Math.random() * 256));
    if (isFloat(f) && ((u >> 23n) & 0xffn) === 0xffn && (u & 0x7fffffn) !== 0n) u &= ~0x7fffffn;
    if (f.type.startsWith('int') && (u >> BigInt(8 * bytes - 1)) & 1n) u -= 1n << BigInt(8 * bytes);
    return u.toString();
  });
}

// An all-zero payload: node trims it to 0 bytes, MAVLink to 1. Same frame otherwise.
function allZeroPayload(hex) { return parseInt(hex.slice(2, 4), 16) <= 1 && /^0*$/.test(hex.slice(20, 20 + 2 * parseInt(hex.slice(2, 4), 16))); }

function checkTables() {
  const defs = tool('defs', '').map((l) => l.split(' '));
  for (const clazz of CLASSES) {
    const d = defs.find((x) => Number(x[0]) === clazz.MSG_ID);
    check(d && d[1] === clazz.MSG_NAME, `${clazz.MSG_NAME}: name`);
    const fields = clazz.FIELDS.map((f) => ({ extension: f.extension, fieldSize: f.size, itemType: f.type.replace('[]', '').replace('uint8_t_mavlink_version', 'uint8_t'), arrayLength: f.length, source: { type: f.type.replace('[]', ''), name: f.source } }));
    const crc = mav.calculateCrcExtra(clazz.MSG_NAME, fields);
    check(d && Number(d[2]) === clazz.MAGIC_NUMBER && crc === clazz.MAGIC_NUMBER, `${clazz.MSG_NAME}: CRC_EXTRA ours ${d && d[2]}, node ${clazz.MAGIC_NUMBER} / ${crc}`);
    check(d && Number(d[3]) === clazz.PAYLOAD_LENGTH, `${clazz.MSG_NAME}: payload length ours ${d && d[3]}, node ${clazz.PAYLOAD_LENGTH}`);
  }
}

// node -> us, bytes and values.
function nodeToUs() {
  const lines = [];
  const frames = [];
  let zeroMessages = 0;
  for (const clazz of CLASSES) {
    for (let c = 0; c < CASES; c += 1) {
      const seq = c % 256, sysid = (c * 7 + 1) % 256, compid = (c * 13 + 2) % 256;
      const tokens = randomTokens(clazz, c < 3);
      if (tokens.every((t) => t === '0')) zeroMessages += 1;
      const frame = nodeFrame(clazz, messageOf(clazz, tokens), seq, sysid, compid);
      lines.push([clazz.MSG_ID, seq, sysid, compid, ...tokens].join(' '));
      frames.push(frame.toString('hex'));
    }
  }
  const ours = tool('encode', lines.join('\n') + '\n');
  check(ours.length === frames.length, `encode: ${ours.length} frames for ${frames.length}`);
  let zeroForms = 0;
  frames.forEach((hex, i) => {
    if (ours[i] === hex) return;
    if (allZeroPayload(hex) && allZeroPayload(ours[i])) { zeroForms += 1; return; }
    check(false, `encode differs: ${lines[i]}\n  node ${hex}\n  ours ${ours[i]}`);
  });
  const decoded = tool('decode', frames.join('\n') + '\n');
  const stats = decoded.pop();
  check(stats.startsWith(`stats frames ${frames.length} bad_crc 0 unknown_id 0`), `decode of node's frames: ${stats}`);
  decoded.forEach((l, i) => check(l === lines[i], `decode differs:\n  sent ${lines[i]}\n  got  ${l}`));
  check(zeroForms === zeroMessages && zeroMessages >= 3 * CLASSES.length, `all-zero payloads: ${zeroForms}, all-zero messages ${zeroMessages}`);
  console.log(`node -> us: ${frames.length} frames, ${frames.length - zeroForms} byte-identical, ${zeroForms} all-zero payloads (1 byte ours, 0 node's), all decoded equal`);
}

// us -> node: split, CRC-checked and parsed by node-mavlink; re-serialised by node.
async function usToNode() {
  const rows = tool('random', '', [String(CASES), '12345']).map((l) => l.split('\t'));
  const splitter = new mav.MavLinkPacketSplitter({}, { onCrcError: () => check(false, 'node: CRC error on our frame') });
  const parser = new mav.MavLinkPacketParser();
  const input = new PassThrough();
  const packets = [];
  input.pipe(splitter).pipe(parser).on('data', (p) => packets.push(p));
  const done = new Promise((resolve) => parser.on('end', resolve));
  for (const [, hex] of rows) input.write(Buffer.from(hex, 'hex'));
  input.end();
  await done;
  check(packets.length === rows.length, `node parsed ${packets.length} of our ${rows.length} frames`);
  let same = 0;
  packets.forEach((p, i) => {
    const [line, hex] = rows[i];
    const clazz = REG[p.header.msgid];
    const msg = p.protocol.data(p.payload, clazz);
    const got = [p.header.msgid, p.header.seq, p.header.sysid, p.header.compid, ...tokensOf(clazz, msg)].join(' ');
    check(got === line, `node decoded differently:\n  ours ${line}\n  node ${got}`);
    const again = nodeFrame(clazz, msg, p.header.seq, p.header.sysid, p.header.compid).toString('hex');
    if (again === hex) same += 1;
    else check(allZeroPayload(again) && allZeroPayload(hex), `node re-serialises differently:\n  ours ${hex}\n  node ${again}`);
  });
  console.log(`us -> node: ${packets.length} frames decoded equal, ${same} re-serialised byte-identical`);
}

checkTables();
nodeToUs();
await usToNode();
if (failures) {
  console.error(`${failures} failure(s)`);
  process.exit(1);
}
console.log('codec equal to node-mavlink');
