// tumbleweed replay: the run embedded in this page (#replay-data), drawn with WebGL 1
// written directly, no library. Frames (SPEC §1): z up; q = (ε1, ε2, ε3, η) scalar last;
// C(q) maps inertial components to body ones, so the body-to-world rotation drawn here is
// R(q) = C(q)ᵀ; the pendulum's is R(q_si) R(q_ps), q_ps = (0, ε2, 0, η).
(function () {
  'use strict';

  // ---- page state, read by tests and by anyone in the console ------------------------
  const state = (window.replayState = {
    ready: false, errors: [], t: 0, duration: 0, playing: false, speed: 1, follow: true,
    run: 0, frames: 0, r_s: null, r_w: null, a: null, b: null, q_si: null,
    payload: null, swing_deg: null, renderer: null, terrain: null,
  });
  window.addEventListener('error', (e) => state.errors.push(String(e.message || e)));
  const $ = (id) => document.getElementById(id);

  function fail(message) {
    state.errors.push(message);
    const m = $('message');
    m.textContent = message;
    m.hidden = false;
  }

  // ---- data ---------------------------------------------------------------------------
  function floats(b64) {
    const s = atob(b64);
    const bytes = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
    return new Float32Array(bytes.buffer); // little-endian, as every current browser host
  }

  const DATA = JSON.parse($('replay-data').textContent);
  const COLORS = [[0.86, 0.15, 0.15], [0.16, 0.45, 0.9], [0.1, 0.62, 0.3], [0.85, 0.5, 0.05],
    [0.55, 0.3, 0.8], [0.0, 0.6, 0.65], [0.8, 0.3, 0.55], [0.45, 0.45, 0.45]];

  const runs = DATA.runs.map((r, k) => {
    const F = r.fields.length;
    const col = {};
    r.fields.forEach((name, i) => (col[name] = i));
    const d = floats(r.data);
    const get = (i, name) => d[i * F + col[name]];
    return { name: r.name, n: r.n, F, col, d, get, geometry: r.geometry, wind: r.wind,
      color: COLORS[k % COLORS.length],
      t0: r.n ? get(0, 't') : 0, t1: r.n ? get(r.n - 1, 't') : 0 };
  });
  const tMin = Math.min(...runs.map((r) => r.t0));
  const tMax = Math.max(...runs.map((r) => r.t1));
  state.duration = tMax;

  // The interval [i, i+1] holding t (clamped to the run).
  function segment(run, t) {
    let lo = 0, hi = run.n - 1;
    if (t <= run.get(0, 't')) return [0, 0];
    if (t >= run.get(hi, 't')) return [hi, 0];
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (run.get(mid, 't') <= t) lo = mid; else hi = mid;
    }
    const t0 = run.get(lo, 't'), t1 = run.get(lo + 1, 't');
    return [lo, t1 > t0 ? (t - t0) / (t1 - t0) : 0];
  }

  function vec(run, i, a, b, c) { return [run.get(i, a), run.get(i, b), run.get(i, c)]; }
  function quat(run, i) { return [run.get(i, 'q_e1'), run.get(i, 'q_e2'), run.get(i, 'q_e3'), run.get(i, 'q_eta')]; }
  function qps(run, i) { return [0, run.get(i, 'qps_e2'), 0, run.get(i, 'qps_eta')]; }

  function slerp(a, b, s) {
    let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if (dot < 0) { b = b.map((v) => -v); dot = -dot; }
    let wa, wb;
    if (dot > 0.9995) { wa = 1 - s; wb = s; } else {
      const th = Math.acos(Math.min(dot, 1)), sn = Math.sin(th);
      wa = Math.sin((1 - s) * th) / sn; wb = Math.sin(s * th) / sn;
    }
    const q = [0, 1, 2, 3].map((k) => wa * a[k] + wb * b[k]);
    const len = Math.hypot(q[0], q[1], q[2], q[3]) || 1;
    return q.map((v) => v / len);
  }

  // Cubic Hermite between p0 and p1 with velocities v0, v1 over an interval of h seconds.
  function hermite(p0, v0, p1, v1, h, s) {
    const s2 = s * s, s3 = s2 * s;
    const h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    return [0, 1, 2].map((k) => h00 * p0[k] + h10 * h * v0[k] + h01 * p1[k] + h11 * h * v1[k]);
  }

  // The pose and readouts of a run at time t.
  function poseAt(run, t) {
    const [i, s] = segment(run, t);
    const j = Math.min(i + 1, run.n - 1);
    const lerp = (name) => run.get(i, name) * (1 - s) + run.get(j, name) * s;
    const h = run.get(j, 't') - run.get(i, 't');
    const r_s = s === 0 ? vec(run, i, 'rs_x', 'rs_y', 'rs_z') : hermite(
      vec(run, i, 'rs_x', 'rs_y', 'rs_z'), vec(run, i, 'vs_x', 'vs_y', 'vs_z'),
      vec(run, j, 'rs_x', 'rs_y', 'rs_z'), vec(run, j, 'vs_x', 'vs_y', 'vs_z'), h, s);
    const r_w = [lerp('rw_x'), lerp('rw_y'), lerp('rw_z')];
    const q = s === 0 ? quat(run, i) : slerp(quat(run, i), quat(run, j), s);
    const qp = s === 0 ? qps(run, i) : slerp(qps(run, i), qps(run, j), s);
    const R = rot(q);
    const Rp = mul3(R, rot(qp));
    return { t, r_s, r_w, q, R, Rp, speed: lerp('speed'), roll: lerp('roll_deg'),
      swing: lerp('swing_deg'), normal: lerp('normal_force'), mu: lerp('mu_req'),
      harvested: lerp('harvested') };
  }

  // ---- small linear algebra (column-major 4×4 as WebGL wants; 3×3 row-major arrays) ---
  function rot(q) {
    const [x, y, z, w] = q;
    return [
      [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ];
  }
  function mul3(A, B) {
    return A.map((row) => [0, 1, 2].map((c) => row[0] * B[0][c] + row[1] * B[1][c] + row[2] * B[2][c]));
  }
  function apply3(A, v) { return A.map((row) => row[0] * v[0] + row[1] * v[1] + row[2] * v[2]); }
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const scale = (a, k) => [a[0] * k, a[1] * k, a[2] * k];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return scale(a, 1 / l); };

  // A model matrix from a 3×3 linear part (columns = images of the unit axes) and origin.
  function model(cols, o) {
    return new Float32Array([cols[0][0], cols[0][1], cols[0][2], 0, cols[1][0], cols[1][1], cols[1][2], 0,
      cols[2][0], cols[2][1], cols[2][2], 0, o[0], o[1], o[2], 1]);
  }
  // The model matrix of R (row-major 3×3) scaled by (sx, sy, sz) along its own axes, at o.
  function modelR(R, sx, sy, sz, o) {
    const c = (k, s) => [R[0][k] * s, R[1][k] * s, R[2][k] * s];
    return model([c(0, sx), c(1, sy), c(2, sz)], o);
  }
  // Maps the unit mesh's +y segment [0, 1] onto a → b with radius w.
  function segmentModel(a, b, w) {
    const d = sub(b, a);
    const len = Math.hypot(d[0], d[1], d[2]);
    const y = len > 0 ? scale(d, 1 / len) : [0, 0, 1];
    const helper = Math.abs(y[2]) < 0.9 ? [0, 0, 1] : [1, 0, 0];
    const x = norm(cross(helper, y));
    const z = cross(x, y);
    return model([scale(x, w), scale(y, len), scale(z, w)], a);
  }
  function normalMatrix(m) {
    // Inverse transpose of the upper 3×3 of a column-major 4×4.
    const a = [[m[0], m[4], m[8]], [m[1], m[5], m[9]], [m[2], m[6], m[10]]];
    const c = [cross(a.map((r) => r[1]), a.map((r) => r[2])), cross(a.map((r) => r[2]), a.map((r) => r[0])),
      cross(a.map((r) => r[0]), a.map((r) => r[1]))];
    const det = dot(a.map((r) => r[0]), c[0]) || 1;
    // Columns of the inverse transpose are the cofactor columns over det.
    return new Float32Array([c[0][0] / det, c[0][1] / det, c[0][2] / det, c[1][0] / det, c[1][1] / det,
      c[1][2] / det, c[2][0] / det, c[2][1] / det, c[2][2] / det]);
  }
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0]);
  }
  function lookAt(eye, target, up) {
    const z = norm(sub(eye, target));
    const x = norm(cross(up, z));
    const y = cross(z, x);
    return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
      -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
  }
  function mul4(a, b) {
    const o = new Float32Array(16);
    for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      o[c * 4 + r] = s;
    }
    return o;
  }
  const IDENTITY = model([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0, 0, 0]);

  // ---- WebGL ---------------------------------------------------------------------------
  const canvas = $('scene');
  const gl = canvas.getContext('webgl', { antialias: true, preserveDrawingBuffer: true });
  if (!gl) { fail('This browser has no WebGL: the 3D view cannot be drawn.'); return; }
  const uintIndex = !!gl.getExtension('OES_element_index_uint');
  const dbg = gl.getExtension('WEBGL_debug_renderer_info');
  state.renderer = dbg ? gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);

  function program(vs, fs) {
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error('shader: ' + gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error('program: ' + gl.getProgramInfoLog(p));
    const loc = {};
    const na = gl.getProgramParameter(p, gl.ACTIVE_ATTRIBUTES);
    for (let i = 0; i < na; i++) { const n = gl.getActiveAttrib(p, i).name; loc[n] = gl.getAttribLocation(p, n); }
    const nu = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
    for (let i = 0; i < nu; i++) { const n = gl.getActiveUniform(p, i).name; loc[n] = gl.getUniformLocation(p, n); }
    return { p, loc };
  }

  const lit = program(`
    attribute vec3 aPos; attribute vec3 aNormal; attribute vec3 aColor;
    uniform mat4 uModel, uViewProj; uniform mat3 uNormalMat; uniform float uVertexColor; uniform vec3 uColor;
    varying vec3 vN; varying vec3 vC; varying vec3 vW;
    void main() {
      vec4 w = uModel * vec4(aPos, 1.0);
      vW = w.xyz;
      gl_Position = uViewProj * w;
      vN = uNormalMat * aNormal;
      vC = mix(uColor, aColor, uVertexColor);
    }`, `
    precision mediump float;
    uniform vec3 uLight; uniform float uAlpha; uniform float uTwoSided; uniform float uGrid;
    varying vec3 vN; varying vec3 vC; varying vec3 vW;
    void main() {
      float d = dot(normalize(vN), uLight);
      d = mix(max(d, 0.0), abs(d), uTwoSided);
      vec3 c = vC * (0.38 + 0.62 * d);
      if (uGrid > 0.0) {
        // Grid lines every uGrid metres on the ground, so motion over it reads.
        vec2 g = abs(fract(vW.xy / uGrid + 0.5) - 0.5) * uGrid;
        c *= 1.0 - 0.22 * (1.0 - smoothstep(0.005 * uGrid, 0.012 * uGrid, min(g.x, g.y)));
      }
      gl_FragColor = vec4(c, uAlpha);
    }`);
  const line = program(`
    attribute vec4 aPosT; uniform mat4 uModel, uViewProj; varying float vT;
    void main() { gl_Position = uViewProj * uModel * vec4(aPosT.xyz, 1.0); vT = aPosT.w; }`, `
    precision mediump float;
    uniform vec4 uColor; uniform float uNow; uniform float uFuture; varying float vT;
    void main() { gl_FragColor = vT <= uNow ? uColor : vec4(uColor.rgb, uColor.a * uFuture); }`);

  function buffer(data, target) {
    const b = gl.createBuffer();
    gl.bindBuffer(target || gl.ARRAY_BUFFER, b);
    gl.bufferData(target || gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    return b;
  }
  // A triangle mesh: positions, normals, optional colours, indices.
  function mesh(pos, nrm, col, idx) {
    const big = pos.length / 3 > 65535; // only the terrain, and only with OES_element_index_uint
    const I = big ? new Uint32Array(idx) : new Uint16Array(idx);
    return { pos: buffer(new Float32Array(pos)), nrm: buffer(new Float32Array(nrm)),
      col: col ? buffer(new Float32Array(col)) : null,
      idx: buffer(I, gl.ELEMENT_ARRAY_BUFFER), count: I.length, type: big ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT };
  }
  function lines(posT, mode) { return { buf: buffer(new Float32Array(posT)), count: posT.length / 4, mode }; }

  function sphereMesh(nLat, nLon) {
    const pos = [], idx = [];
    for (let i = 0; i <= nLat; i++) {
      const th = (Math.PI * i) / nLat;
      for (let j = 0; j <= nLon; j++) {
        const ph = (2 * Math.PI * j) / nLon;
        pos.push(Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph));
      }
    }
    for (let i = 0; i < nLat; i++) for (let j = 0; j < nLon; j++) {
      const a = i * (nLon + 1) + j, b = a + nLon + 1;
      idx.push(a, b, a + 1, a + 1, b, b + 1);
    }
    return mesh(pos, pos, null, idx);
  }
  // A unit cylinder along +y from 0 to 1, radius 1 (open), or a cone when `cone`.
  function cylinderMesh(n, cone) {
    const pos = [], nrm = [], idx = [];
    for (let j = 0; j <= n; j++) {
      const ph = (2 * Math.PI * j) / n, c = Math.cos(ph), s = Math.sin(ph);
      pos.push(c, 0, s, cone ? 0 : c, 1, cone ? 0 : s);
      const ny = cone ? 0.5 : 0;
      nrm.push(c, ny, s, c, ny, s);
    }
    for (let j = 0; j < n; j++) { const a = 2 * j; idx.push(a, a + 1, a + 2, a + 1, a + 3, a + 2); }
    return mesh(pos, nrm, null, idx);
  }
  function boxMesh() {
    const pos = [], nrm = [], idx = [];
    for (let axis = 0; axis < 3; axis++) for (const sign of [1, -1]) {
      const u = (axis + 1) % 3, v = (axis + 2) % 3, base = pos.length / 3;
      for (const [du, dv] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
        const p = [0, 0, 0], n = [0, 0, 0];
        p[axis] = 0.5 * sign; p[u] = 0.5 * du; p[v] = 0.5 * dv; n[axis] = sign;
        pos.push(...p); nrm.push(...n);
      }
      idx.push(base, base + 1, base + 2, base, base + 2, base + 3);
    }
    return mesh(pos, nrm, null, idx);
  }
  // Meridians through the poles ±s2 and three parallels, on the unit sphere (body frame).
  function meridianLines() {
    const v = [];
    const seg = (a, b) => v.push(...a, -1e30, ...b, -1e30);
    const N = 64;
    for (let m = 0; m < 12; m++) {
      const ph = (Math.PI * m) / 6;
      for (let i = 0; i < N; i++) {
        const p = (k) => { const th = (Math.PI * k) / N; return [Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph)]; };
        seg(p(i), p(i + 1));
      }
    }
    for (const th of [Math.PI / 4, Math.PI / 2, (3 * Math.PI) / 4]) {
      for (let i = 0; i < N; i++) {
        const p = (k) => { const ph = (2 * Math.PI * k) / N; return [Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph)]; };
        seg(p(i), p(i + 1));
      }
    }
    return lines(v, gl.LINES);
  }
  // The annulus: the band |y| ≤ w/2 of the unit sphere, as a mesh.
  function bandMesh(halfWidth) {
    const pos = [], idx = [], n = 72, rows = 4;
    for (let i = 0; i <= rows; i++) {
      const y = -halfWidth + (2 * halfWidth * i) / rows, rr = Math.sqrt(Math.max(0, 1 - y * y));
      for (let j = 0; j <= n; j++) { const ph = (2 * Math.PI * j) / n; pos.push(rr * Math.cos(ph), y, rr * Math.sin(ph)); }
    }
    for (let i = 0; i < rows; i++) for (let j = 0; j < n; j++) {
      const a = i * (n + 1) + j, b = a + n + 1;
      idx.push(a, b, a + 1, a + 1, b, b + 1);
    }
    return mesh(pos, pos, null, idx);
  }

  // Height colours: a Martian palette from dark rust (low) to pale sand (high).
  const PALETTE = [[0, [0.32, 0.17, 0.11]], [0.3, [0.55, 0.29, 0.17]], [0.6, [0.76, 0.5, 0.3]],
    [0.85, [0.87, 0.7, 0.5]], [1, [0.95, 0.88, 0.76]]];
  function heightColor(u) {
    for (let k = 1; k < PALETTE.length; k++) {
      if (u <= PALETTE[k][0] || k === PALETTE.length - 1) {
        const [u0, c0] = PALETTE[k - 1], [u1, c1] = PALETTE[k];
        const s = Math.min(Math.max((u - u0) / (u1 - u0), 0), 1);
        return [0, 1, 2].map((i) => c0[i] + (c1[i] - c0[i]) * s);
      }
    }
    return PALETTE[0][1];
  }

  function terrainMesh(T) {
    const [x0, x1, y0, y1] = T.extent;
    const z = floats(T.z);
    // Without 32-bit indices, use every stride-th node so the mesh fits 16-bit ones.
    const stride = uintIndex ? 1 : Math.ceil(Math.sqrt((T.nx * T.ny) / 65000));
    const nx = Math.floor((T.nx - 1) / stride) + 1, ny = Math.floor((T.ny - 1) / stride) + 1;
    const zAt = (i, j) => z[j * stride * T.nx + i * stride];
    let lo = Infinity, hi = -Infinity;
    for (const v of z) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!Number.isFinite(lo)) { lo = 0; hi = 1; }
    const span = hi - lo || 1;
    const dx = ((x1 - x0) * stride) / (T.nx - 1), dy = ((y1 - y0) * stride) / (T.ny - 1);
    const pos = [], nrm = [], col = [], idx = [];
    for (let j = 0; j < ny; j++) for (let i = 0; i < nx; i++) {
      const h = zAt(i, j), ok = Number.isFinite(h);
      pos.push(x0 + i * dx, y0 + j * dy, ok ? h : lo);
      const zx = (a, b) => (Number.isFinite(a) && Number.isFinite(b) ? a - b : 0);
      const gx = zx(zAt(Math.min(i + 1, nx - 1), j), zAt(Math.max(i - 1, 0), j)) / (2 * dx);
      const gy = zx(zAt(i, Math.min(j + 1, ny - 1)), zAt(i, Math.max(j - 1, 0))) / (2 * dy);
      nrm.push(...norm([-gx, -gy, 1]));
      col.push(...heightColor(ok ? (h - lo) / span : 0));
    }
    for (let j = 0; j + 1 < ny; j++) for (let i = 0; i + 1 < nx; i++) {
      const a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      if ([a, b, c, d].every((k) => Number.isFinite(zAt(k % nx, Math.floor(k / nx))))) idx.push(a, b, d, a, d, c);
    }
    // Grid spacing: 1, 2 or 5 × 10^k m, about a twentieth of the extent.
    const raw = Math.max(x1 - x0, y1 - y0) / 20, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const grid = [1, 2, 5, 10].map((k) => k * mag).find((g) => g >= raw);
    return { mesh: mesh(pos, nrm, col, idx), grid, lo, hi, center: [(x0 + x1) / 2, (y0 + y1) / 2, (lo + hi) / 2],
      span: Math.max(x1 - x0, y1 - y0), nx, ny };
  }

  // Contact-point track of a run, lifted a little off the ground, with time in w.
  function trackLines(run) {
    const v = [];
    for (let i = 0; i < run.n; i++) {
      v.push(run.get(i, 'rw_x'), run.get(i, 'rw_y'), run.get(i, 'rw_z') + 0.03, run.get(i, 't'));
    }
    return lines(v, gl.LINE_STRIP);
  }

  let terrain, sphere, cylinder, cone, box, meridians, tracks, bands;
  try {
    terrain = terrainMesh(DATA.terrain);
    sphere = sphereMesh(24, 48);
    cylinder = cylinderMesh(16, false);
    cone = cylinderMesh(16, true);
    box = boxMesh();
    meridians = meridianLines();
    tracks = runs.map(trackLines);
    bands = runs.map((r) => (r.geometry.m_sa > 0 ? bandMesh(r.geometry.w_sa / 2 / r.geometry.r) : null));
  } catch (e) {
    fail('Cannot build the scene: ' + e.message);
    throw e;
  }
  state.terrain = { nx: terrain.nx, ny: terrain.ny, lo: terrain.lo, hi: terrain.hi };

  // ---- drawing -------------------------------------------------------------------------
  let viewProj = IDENTITY;
  const LIGHT = norm([-0.4, -0.5, 0.8]);

  function drawMesh(m, M, color, alpha, opts) {
    const L = lit.loc;
    gl.useProgram(lit.p);
    gl.uniformMatrix4fv(L.uModel, false, M);
    gl.uniformMatrix4fv(L.uViewProj, false, viewProj);
    gl.uniformMatrix3fv(L.uNormalMat, false, normalMatrix(M));
    gl.uniform3fv(L.uLight, LIGHT);
    gl.uniform3fv(L.uColor, color);
    gl.uniform1f(L.uAlpha, alpha);
    gl.uniform1f(L.uTwoSided, opts && opts.twoSided ? 1 : 0);
    gl.uniform1f(L.uVertexColor, m.col ? 1 : 0);
    gl.uniform1f(L.uGrid, opts && opts.grid ? opts.grid : 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, m.pos);
    gl.enableVertexAttribArray(L.aPos);
    gl.vertexAttribPointer(L.aPos, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, m.nrm);
    gl.enableVertexAttribArray(L.aNormal);
    gl.vertexAttribPointer(L.aNormal, 3, gl.FLOAT, false, 0, 0);
    if (L.aColor !== undefined) {
      if (m.col) {
        gl.bindBuffer(gl.ARRAY_BUFFER, m.col);
        gl.enableVertexAttribArray(L.aColor);
        gl.vertexAttribPointer(L.aColor, 3, gl.FLOAT, false, 0, 0);
      } else {
        gl.disableVertexAttribArray(L.aColor);
        gl.vertexAttrib3f(L.aColor, 0, 0, 0);
      }
    }
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, m.idx);
    gl.drawElements(gl.TRIANGLES, m.count, m.type, 0);
  }
  function drawLines(l, M, rgba, now, future) {
    const L = line.loc;
    gl.useProgram(line.p);
    gl.uniformMatrix4fv(L.uModel, false, M);
    gl.uniformMatrix4fv(L.uViewProj, false, viewProj);
    gl.uniform4fv(L.uColor, rgba);
    gl.uniform1f(L.uNow, now);
    gl.uniform1f(L.uFuture, future);
    gl.bindBuffer(gl.ARRAY_BUFFER, l.buf);
    gl.enableVertexAttribArray(L.aPosT);
    gl.vertexAttribPointer(L.aPosT, 4, gl.FLOAT, false, 0, 0);
    gl.drawArrays(l.mode, 0, l.count);
  }
  const ball = (p, radius) => model([[radius, 0, 0], [0, radius, 0], [0, 0, radius]], p);

  // The rover of a run at its pose: opaque parts first (rods, payload, markers), and the
  // translucent sphere, annulus and meridians later (after every opaque thing is drawn).
  function roverGeometry(run, P) {
    const g = run.geometry, R = P.R, Rp = P.Rp;
    const s2 = [R[0][1], R[1][1], R[2][1]];
    const p3 = [Rp[0][2], Rp[1][2], Rp[2][2]];
    const rodEnd = add(P.r_s, scale(p3, -g.l_pr));
    return {
      a: add(P.r_s, scale(s2, g.r)), b: sub(P.r_s, scale(s2, g.r)),
      rodA: add(P.r_s, scale(s2, g.l_cr / 2)), rodB: sub(P.r_s, scale(s2, g.l_cr / 2)),
      pendulumEnd: rodEnd,
    };
  }
  function drawRoverOpaque(run, P, G) {
    const g = run.geometry;
    drawMesh(cylinder, segmentModel(G.rodB, G.rodA, Math.max(g.w_cr / 2, 0.005)), [0.85, 0.85, 0.88], 1);
    drawMesh(cylinder, segmentModel(P.r_s, G.pendulumEnd, Math.max(g.w_pr / 2, 0.005)), [0.75, 0.75, 0.8], 1);
    // The payload: h_P tall along p3, centred on the rod's end (its width is illustrative).
    drawMesh(box, modelR(P.Rp, 0.25 * g.r, 0.25 * g.r, Math.max(g.h_p, 0.02), G.pendulumEnd), [0.95, 0.75, 0.2], 1);
    drawMesh(sphere, ball(P.r_s, 0.035 * g.r), [0.9, 0.9, 0.9], 1);
    drawMesh(sphere, ball(P.r_w, 0.07 * g.r), [0.9, 0.1, 0.1], 1);
    drawMesh(sphere, ball(G.a, 0.07 * g.r), [0.15, 0.45, 0.95], 1);
    drawMesh(sphere, ball(G.b, 0.07 * g.r), [1.0, 0.55, 0.1], 1);
  }
  function drawWind(run, P) {
    const w = run.wind, speed = Math.hypot(w[0], w[1], w[2]);
    if (!(speed > 0)) return;
    const g = run.geometry;
    const len = Math.min(Math.max(0.25 * speed, 0.8), 4) * g.r;
    const dir = scale(w, 1 / speed);
    const start = add(add(P.r_s, [0, 0, 1.9 * g.r]), scale(dir, -len / 2));
    const neck = add(start, scale(dir, len * 0.78));
    drawMesh(cylinder, segmentModel(start, neck, 0.04 * g.r), [0.55, 0.85, 1.0], 1);
    drawMesh(cone, segmentModel(neck, add(start, scale(dir, len)), 0.12 * g.r), [0.55, 0.85, 1.0], 1);
  }
  function drawRoverTranslucent(k, run, P) {
    const g = run.geometry;
    const M = modelR(P.R, g.r, g.r, g.r, P.r_s);
    gl.depthMask(false);
    drawLines(meridians, M, [0.92, 0.95, 1.0, 0.55], 0, 1);
    if (bands[k]) drawMesh(bands[k], M, [0.85, 0.65, 0.35], 0.45, { twoSided: true });
    drawMesh(sphere, M, [0.75, 0.85, 1.0], 0.16, { twoSided: true });
    gl.depthMask(true);
  }

  // ---- camera --------------------------------------------------------------------------
  const cam = { az: 0, el: 0, dist: 0, target: [0, 0, 0] };
  function resetView() {
    const r0 = runs[state.run];
    if (state.follow) {
      // Behind and above the rover, looking along its initial heading.
      let az = -Math.PI / 2;
      if (r0 && r0.n > 1) {
        const v = vec(r0, 0, 'vs_x', 'vs_y', 'vs_z');
        const e = [r0.get(r0.n - 1, 'rs_x') - r0.get(0, 'rs_x'), r0.get(r0.n - 1, 'rs_y') - r0.get(0, 'rs_y')];
        const h = Math.hypot(v[0], v[1]) > 1e-6 ? v : e;
        if (Math.hypot(h[0], h[1]) > 1e-9) az = Math.atan2(-h[1], -h[0]) + 0.5;
      }
      Object.assign(cam, { az, el: 0.55, dist: 10 * (r0 ? r0.geometry.r : 1) });
    } else {
      Object.assign(cam, { az: -2.2, el: 0.75, dist: 1.05 * terrain.span, target: terrain.center.slice() });
    }
    dirty = true;
  }
  function eye(target) {
    return add(target, scale([Math.cos(cam.el) * Math.cos(cam.az), Math.cos(cam.el) * Math.sin(cam.az), Math.sin(cam.el)], cam.dist));
  }

  let pointers = new Map(), pinch = null;
  canvas.addEventListener('pointerdown', (e) => { canvas.setPointerCapture(e.pointerId); pointers.set(e.pointerId, [e.clientX, e.clientY, e.button, e.shiftKey]); });
  const endPointer = (e) => { pointers.delete(e.pointerId); pinch = null; };
  canvas.addEventListener('pointerup', endPointer);
  canvas.addEventListener('pointercancel', endPointer);
  canvas.addEventListener('pointermove', (e) => {
    const prev = pointers.get(e.pointerId);
    if (!prev) return;
    const dx = e.clientX - prev[0], dy = e.clientY - prev[1];
    pointers.set(e.pointerId, [e.clientX, e.clientY, prev[2], prev[3]]);
    if (pointers.size === 2) {
      const [p, q] = [...pointers.values()];
      const d = Math.hypot(p[0] - q[0], p[1] - q[1]);
      if (pinch) cam.dist = Math.min(Math.max(cam.dist * (pinch / d), 1.5), 5 * terrain.span);
      pinch = d;
    } else if (prev[2] === 2 || prev[3] || e.shiftKey) {
      pan(dx, dy);
    } else {
      cam.az -= dx * 0.006;
      cam.el = Math.min(Math.max(cam.el + dy * 0.006, -0.2), 1.55);
    }
    dirty = true;
  });
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    cam.dist = Math.min(Math.max(cam.dist * Math.exp(e.deltaY * 0.0015), 1.5), 5 * terrain.span);
    dirty = true;
  }, { passive: false });
  function pan(dx, dy) {
    if (state.follow) return; // the followed rover stays in the middle
    const k = cam.dist * 0.0016;
    const right = [-Math.sin(cam.az), Math.cos(cam.az), 0], fwd = [-Math.cos(cam.az), -Math.sin(cam.az), 0];
    cam.target = add(cam.target, add(scale(right, -dx * k), scale(fwd, dy * k)));
  }

  // ---- time, controls, address ---------------------------------------------------------
  let dirty = true, last = null, hashWritten = 0;
  const slider = $('time'), playBtn = $('play');
  slider.min = String(tMin);
  slider.max = String(tMax);

  function setTime(t, fromSlider) {
    state.t = Math.min(Math.max(Number.isFinite(t) ? t : tMin, tMin), tMax);
    if (!fromSlider) slider.value = String(state.t);
    dirty = true;
  }
  function setPlaying(p) {
    if (p && state.t >= tMax) setTime(tMin);
    state.playing = p;
    playBtn.textContent = p ? '❚❚' : '▶';
    last = null;
    if (!p) writeHash();
  }
  function writeHash() {
    const h = '#t=' + state.t.toFixed(2);
    if (location.hash === h) return;
    try { history.replaceState(null, '', h); } catch (e) { location.hash = h; }
    hashWritten = performance.now();
  }
  function readHash() {
    const m = /(?:^#|&)t=([-+0-9.eE]+)/.exec(location.hash);
    if (!m) return false;
    state.playing = false;
    playBtn.textContent = '▶';
    setTime(parseFloat(m[1]));
    return true;
  }
  window.addEventListener('hashchange', readHash);
  slider.addEventListener('input', () => { setTime(parseFloat(slider.value), true); writeHash(); });
  playBtn.addEventListener('click', () => setPlaying(!state.playing));
  $('speed').addEventListener('change', (e) => { state.speed = parseFloat(e.target.value); });
  $('follow').addEventListener('change', (e) => { state.follow = e.target.checked; resetView(); });
  $('reset').addEventListener('click', resetView);
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== 'range' && e.target.type !== 'checkbox') return;
    if (e.key === ' ') { e.preventDefault(); setPlaying(!state.playing); }
  });
  if (runs.length > 1) {
    $('run-label').hidden = false;
    runs.forEach((r, k) => { const o = document.createElement('option'); o.value = String(k); o.textContent = r.name; $('run').appendChild(o); });
    $('run').addEventListener('change', (e) => { state.run = Number(e.target.value); drawStrips(); resetView(); });
  }
  $('legend').innerHTML = runs.length > 1 ? runs.map((r) => `<span style="background:rgb(${r.color.map((c) => Math.round(c * 255))})"></span>${escapeHtml(r.name)}`).join('')
    : '<span style="background:#e51a1a"></span>contact<span style="background:#2673f2"></span>A<span style="background:#ff8c1a"></span>B';
  function escapeHtml(s) { return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]); }

  // ---- readouts and strips -------------------------------------------------------------
  const fmt = (v, d) => (Number.isFinite(v) ? v.toFixed(d) : '–');
  function readouts(P, run) {
    $('r-t').textContent = fmt(P.t, 2) + ' s';
    $('r-speed').textContent = fmt(P.speed, 2) + ' m/s';
    $('r-roll').textContent = fmt(P.roll, 1) + '°';
    $('r-swing').textContent = fmt(P.swing, 1) + '°';
    $('r-normal').textContent = fmt(P.normal, 1) + ' N';
    $('r-mu').textContent = fmt(P.mu, 3);
    $('r-harvested').textContent = fmt(P.harvested, 1) + ' J';
    const w = run.wind;
    $('r-wind').textContent = fmt(Math.hypot(w[0], w[1], w[2]), 1) + ' m/s';
    $('clock').textContent = fmt(P.t, 2) + ' s';
  }
  const STRIPS = [['speed', 'speed', 'm/s'], ['roll_deg', 'roll β', '°'], ['swing_deg', 'swing', '°'],
    ['normal_force', 'N', 'N'], ['mu_req', 'μ_req', ''], ['harvested', 'harvested', 'J']];
  const strips = STRIPS.map(([field, label, unit]) => {
    const c = document.createElement('canvas');
    c.title = label;
    $('strips').appendChild(c);
    const seek = (e) => {
      const r = c.getBoundingClientRect();
      setPlaying(false);
      setTime(tMin + ((e.clientX - r.left) / r.width) * (tMax - tMin));
      writeHash();
    };
    c.addEventListener('pointerdown', (e) => { c.setPointerCapture(e.pointerId); seek(e); });
    c.addEventListener('pointermove', (e) => { if (e.buttons) seek(e); });
    return { c, field, label, unit, bg: null };
  });
  function drawStrips() {
    const run = runs[state.run];
    for (const s of strips) {
      const dpr = window.devicePixelRatio || 1;
      const w = Math.max(1, Math.round(s.c.clientWidth * dpr)), h = Math.max(1, Math.round(s.c.clientHeight * dpr));
      s.c.width = w; s.c.height = h;
      const bg = document.createElement('canvas');
      bg.width = w; bg.height = h;
      const g = bg.getContext('2d');
      g.fillStyle = '#1b1d22'; g.fillRect(0, 0, w, h);
      let lo = Infinity, hi = -Infinity;
      for (let i = 0; i < run.n; i++) { const v = run.get(i, s.field); if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
      if (!Number.isFinite(lo)) { lo = 0; hi = 1; }
      if (hi - lo < 1e-12) { lo -= 0.5; hi += 0.5; }
      const pad = 14 * dpr, X = (t) => ((t - tMin) / (tMax - tMin || 1)) * w, Y = (v) => pad + (1 - (v - lo) / (hi - lo)) * (h - pad - 3 * dpr);
      g.strokeStyle = 'rgb(' + run.color.map((c) => Math.round(100 + c * 155)).join(',') + ')';
      g.lineWidth = 1.2 * dpr;
      g.beginPath();
      let pen = false;
      const step = Math.max(1, Math.floor(run.n / (2 * w)));
      for (let i = 0; i < run.n; i += step) {
        const v = run.get(i, s.field);
        if (!Number.isFinite(v)) { pen = false; continue; }
        if (pen) g.lineTo(X(run.get(i, 't')), Y(v)); else g.moveTo(X(run.get(i, 't')), Y(v));
        pen = true;
      }
      g.stroke();
      g.fillStyle = '#a9b0bb';
      g.font = `${11 * dpr}px system-ui, sans-serif`;
      const range = `${fmtNum(lo)} … ${fmtNum(hi)} ${s.unit}`;
      g.fillText(s.label, 4 * dpr, 11 * dpr);
      g.textAlign = 'right';
      g.fillText(range, w - 4 * dpr, 11 * dpr);
      s.bg = bg;
    }
    dirty = true;
  }
  function fmtNum(v) { const a = Math.abs(v); return a >= 1000 || (a > 0 && a < 0.01) ? v.toExponential(1) : v.toFixed(a >= 100 ? 0 : a >= 10 ? 1 : 2); }
  function drawCursors() {
    for (const s of strips) {
      if (!s.bg) continue;
      const g = s.c.getContext('2d');
      g.drawImage(s.bg, 0, 0);
      const x = ((state.t - tMin) / (tMax - tMin || 1)) * s.c.width;
      g.fillStyle = '#ffffff';
      g.fillRect(Math.round(x) - 1, 0, 2, s.c.height);
    }
  }

  // ---- frame ---------------------------------------------------------------------------
  function resize() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; dirty = true; }
  }
  window.addEventListener('resize', () => { resize(); drawStrips(); });

  function render() {
    resize();
    const run = runs[state.run];
    const poses = runs.map((r) => poseAt(r, state.t));
    const P = poses[state.run];
    const target = state.follow ? P.r_s : cam.target;
    const E = eye(target);
    const far = 4 * terrain.span + cam.dist;
    viewProj = mul4(perspective(Math.PI / 4, canvas.width / canvas.height, Math.max(0.02, cam.dist / 200), far), lookAt(E, target, [0, 0, 1]));

    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(0.62, 0.7, 0.8, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    gl.disable(gl.CULL_FACE);
    drawMesh(terrain.mesh, IDENTITY, [1, 1, 1], 1, { grid: terrain.grid });
    const geoms = runs.map((r, k) => roverGeometry(r, poses[k]));
    runs.forEach((r, k) => drawRoverOpaque(r, poses[k], geoms[k]));
    drawWind(run, P);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    runs.forEach((r, k) => drawLines(tracks[k], IDENTITY, [...r.color, 1], state.t, 0.28));
    runs.forEach((r, k) => drawRoverTranslucent(k, r, poses[k]));

    readouts(P, run);
    drawCursors();
    const G = geoms[state.run];
    Object.assign(state, { r_s: P.r_s, r_w: P.r_w, a: G.a, b: G.b, q_si: P.q, payload: G.pendulumEnd,
      swing_deg: P.swing, roll_deg: P.roll, frames: state.frames + 1 });
  }

  function frame(now) {
    if (state.playing) {
      if (last !== null) {
        const t = state.t + ((now - last) / 1000) * state.speed;
        if (t >= tMax) { setTime(tMax); setPlaying(false); } else setTime(t);
      }
      last = now;
      if (now - hashWritten > 500) writeHash();
    }
    if (dirty) {
      dirty = false;
      try { render(); } catch (e) { fail('Drawing failed: ' + e.message); throw e; }
    }
    requestAnimationFrame(frame);
  }

  if (!runs.length || runs.every((r) => r.n === 0)) { fail('This replay has no samples.'); return; }
  resize();
  drawStrips();
  resetView();
  if (!readHash()) { setTime(tMin); setPlaying(true); }
  render();
  dirty = false;
  state.readyMs = performance.now(); // since navigation started
  state.ready = true;
  requestAnimationFrame(frame);
})();
