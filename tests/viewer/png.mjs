// A minimal PNG reader for the tests (8-bit RGB or RGBA, non-interlaced: what Chromium's
// canvas.toDataURL and page.screenshot write), independent of the browser that wrote the file.
import { readFileSync } from 'node:fs';
import { inflateSync } from 'node:zlib';

export function readPng(file) {
  const buf = readFileSync(file);
  if (buf.readUInt32BE(0) !== 0x89504e47) throw new Error(`${file}: not a PNG`);
  let off = 8, width = 0, height = 0, depth = 0, type = 0, interlace = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off), kind = buf.toString('latin1', off + 4, off + 8);
    const body = buf.subarray(off + 8, off + 8 + len);
    if (kind === 'IHDR') { width = body.readUInt32BE(0); height = body.readUInt32BE(4); depth = body[8]; type = body[9]; interlace = body[12]; }
    if (kind === 'IDAT') idat.push(body);
    off += 12 + len;
  }
  if (depth !== 8 || (type !== 2 && type !== 6) || interlace) throw new Error(`${file}: PNG depth ${depth} colour type ${type} interlace ${interlace} not supported`);
  const bpp = type === 6 ? 4 : 3, stride = width * bpp;
  const raw = inflateSync(Buffer.concat(idat));
  const px = new Uint8Array(width * height * 4);
  let prev = new Uint8Array(stride);
  for (let y = 0; y < height; ++y) {
    const f = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const cur = new Uint8Array(stride);
    for (let i = 0; i < stride; ++i) {
      const a = i >= bpp ? cur[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
      const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
      const pred = [0, a, b, (a + b) >> 1, pa <= pb && pa <= pc ? a : pb <= pc ? b : c][f];
      cur[i] = (line[i] + pred) & 255;
    }
    for (let x = 0; x < width; ++x) {
      for (let k = 0; k < 3; ++k) px[(y * width + x) * 4 + k] = cur[x * bpp + k];
      px[(y * width + x) * 4 + 3] = bpp === 4 ? cur[x * bpp + 3] : 255;
    }
    prev = cur;
  }
  return { width, height, px };
}

// The centroid (u right from the left edge, v down from the top; pixel centres at half-integers,
// the camera model's convention) of the pixels that pass pred(r, g, b).
export function centroid(img, pred) {
  let n = 0, su = 0, sv = 0;
  for (let y = 0; y < img.height; ++y) {
    for (let x = 0; x < img.width; ++x) {
      const i = (y * img.width + x) * 4;
      if (pred(img.px[i], img.px[i + 1], img.px[i + 2])) { ++n; su += x + 0.5; sv += y + 0.5; }
    }
  }
  return { n, u: su / n, v: sv / n };
}

export function distinctColours(img) {
  const s = new Set();
  for (let i = 0; i < img.px.length; i += 4) s.add((img.px[i] << 16) | (img.px[i + 1] << 8) | img.px[i + 2]);
  return s.size;
}
