// Strip plots of the key columns on canvases, with a cursor at the playback time; a click seeks.
const UNITS = { ep: 'm', psi: '-', fc_n: 'N', clearance: 'm', cam_err: 'deg' };
const SCALE = { cam_err: 180 / Math.PI };

export class Plots {
  constructor(container, csv, columns, onSeek) {
    this.items = [];
    const ts = csv.data.t;
    this.t0 = ts[0];
    this.t1 = ts[ts.length - 1];
    for (const c of columns) {
      const col = csv.data[c];
      if (!(col instanceof Float64Array)) continue;
      const canvas = document.createElement('canvas');
      canvas.className = 'plot';
      canvas.width = 420;
      canvas.height = 90;
      canvas.dataset.column = c;
      container.appendChild(canvas);
      const k = SCALE[c] ?? 1;
      let lo = Infinity, hi = -Infinity;
      for (const v of col) if (Number.isFinite(v)) { lo = Math.min(lo, v * k); hi = Math.max(hi, v * k); }
      if (!(hi > lo)) { hi = (Number.isFinite(lo) ? lo : 0) + 1; lo = hi - 2; }
      const item = { c, col, k, lo, hi, canvas, ctx: canvas.getContext('2d'), ts };
      item.background = this.drawSeries(item);
      canvas.addEventListener('click', (ev) => {
        const r = canvas.getBoundingClientRect();
        onSeek(this.t0 + (ev.clientX - r.left) / r.width * (this.t1 - this.t0));
      });
      this.items.push(item);
    }
  }

  x(item, t) { return (t - this.t0) / (this.t1 - this.t0 || 1) * item.canvas.width; }
  y(item, v) { const h = item.canvas.height; return h - 14 - (v - item.lo) / (item.hi - item.lo) * (h - 24); }

  drawSeries(item) {
    const { ctx, canvas, col, ts, k } = item;
    ctx.fillStyle = '#15181d';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.strokeStyle = '#5fb3ff';
    ctx.beginPath();
    let pen = false;
    for (let i = 0; i < ts.length; ++i) {
      const v = col[i] * k;
      if (!Number.isFinite(v)) { pen = false; continue; }
      const X = this.x(item, ts[i]), Y = this.y(item, v);
      if (pen) ctx.lineTo(X, Y); else ctx.moveTo(X, Y);
      pen = true;
    }
    ctx.stroke();
    ctx.fillStyle = '#aab';
    ctx.font = '11px sans-serif';
    ctx.fillText(`${item.c} [${UNITS[item.c] ?? ''}]  ${fmt(item.lo)} .. ${fmt(item.hi)}`, 4, canvas.height - 3);
    return ctx.getImageData(0, 0, canvas.width, canvas.height);
  }

  cursor(t, valueAt) {
    for (const item of this.items) {
      const { ctx, canvas } = item;
      ctx.putImageData(item.background, 0, 0);
      const X = this.x(item, t);
      ctx.strokeStyle = '#ffcc33';
      ctx.beginPath();
      ctx.moveTo(X, 0);
      ctx.lineTo(X, canvas.height - 12);
      ctx.stroke();
      ctx.fillStyle = '#ffcc33';
      ctx.fillText(fmt(valueAt(item.c, t) * item.k), Math.min(X + 3, canvas.width - 60), 11);
    }
  }
}

function fmt(v) {
  if (!Number.isFinite(v)) return String(v);
  const a = Math.abs(v);
  return a !== 0 && (a < 1e-3 || a >= 1e4) ? v.toExponential(2) : v.toFixed(3);
}
