// sightline view: the page. It draws the clear scene in 3-D (WebGL2, no library) from the
// case geometry the server sends, and composites over it the line-of-sight smoke image that
// the server computes for the current camera and time:
//   pixel = T·clear + (1 − T)·smoke  (linear RGB, then sRGB), with 1 − T the server's opacity.
// It computes no physics: τ, opacity, visibility distance, targets and maps all come from the
// API. Frames: world coordinates in m, up = +z; images row 0 at the top.
'use strict';

(() => {
  const params = new URLSearchParams(location.search);
  const token = params.get('token') || '';
  const $ = (id) => document.getElementById(id);
  const canvas = $('view');
  const statusLine = $('status');

  // What tests and the user can read back.
  const viewer = {
    ready: false,
    framesShown: 0,
    sceneDraws: 0,      // times the scene (not only the smoke over it) was drawn
    twoStage: false,    // whether the scene's colour is kept between smoke images
    shown: null,        // {eye, look_at, t, ti, width, height, quality}
    timings: [],        // {quality, width, height, ms}: request sent → frame drawn
    errors: [],
    state: null,
    api: (path, query) => api(path, query),
  };
  window.sightlineViewer = viewer;

  function say(msg) { statusLine.textContent = msg; }
  function fail(msg) { viewer.errors.push(msg); say(msg); }

  function api(path, query = {}) {
    const q = new URLSearchParams({ token, ...query });
    return `/api/${path}?${q}`;
  }

  // ---- small vector helpers (m)
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.hypot(a[0], a[1], a[2]);
  const unit = (a) => scale(a, 1 / (norm(a) || 1));

  function fmt(x, digits = 3) {
    if (x === null || x === undefined || Number.isNaN(x)) return '–';
    return Number(x).toFixed(digits);
  }
  // A float as TOML writes it: always with a decimal point.
  function tomlFloat(x) {
    let s = Number(x).toFixed(4).replace(/0+$/, '');
    if (s.endsWith('.')) s += '0';
    return s === '-0.0' ? '0.0' : s;
  }

  // ---- state
  const S = {
    scene: null,
    times: [],
    ti: 0,
    eye: [0, 0, 0],
    look: [1, 0, 0],
    nav: 'orbit',
    fixHeight: true,
    display: 'view',
    map: '',
    playing: false,
    lastMove: 0,
    keys: new Set(),
    frame: null,          // the frame on screen (arrays and header)
    full: null,           // the header of the last full frame (targets, maps, visibility)
    targetsInfo: null,    // /api/targets answer for the shown camera
    targetsKey: '',
    stillAsked: '',
  };
  viewer.state = S;

  // ---- WebGL
  const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: true });
  if (!gl) {
    fail('this browser has no WebGL2');
    return;
  }

  function shader(type, src) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  function program(vs, fs) {
    const p = gl.createProgram();
    gl.attachShader(p, shader(gl.VERTEX_SHADER, vs));
    gl.attachShader(p, shader(gl.FRAGMENT_SHADER, fs));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    return p;
  }

  // Pass 1: which material (0: nothing) and which plane each canvas pixel shows.
  const idProgram = program(`#version 300 es
    layout(location = 0) in vec3 pos;
    layout(location = 1) in uint mat;
    layout(location = 2) in uint plane;
    uniform mat4 mvp;
    flat out uint vMat;
    flat out uint vPlane;
    void main() { vMat = mat; vPlane = plane; gl_Position = mvp * vec4(pos, 1.0); }`,
  `#version 300 es
    precision highp float; precision highp int;
    flat in uint vMat;
    flat in uint vPlane;
    out uvec2 outId;
    void main() { outId = uvec2(vMat + 1u, vPlane); }`);

  // Pass 2: colour, edge lines where the clear scene draws them (between pixels on different
  // planes: corners and silhouettes; around openings and signs; not where only the material
  // changes on one flat surface), the server's opacity composited over it, sRGB out. Where the
  // browser can render to float textures, the clear scene's colour is kept in one (pass 2a,
  // again only when the camera or the geometry changes) and a new smoke image is composited
  // over it alone (pass 2b): the same numbers, a fraction of the work per frame.
  const fullScreen = `#version 300 es
    void main() {
      vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
      gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
    }`;
  const sceneColour = `
    uniform usampler2D ids;
    uniform sampler2D mats;
    uniform vec3 edge;
    uniform int hasEdge;
    // A material's edge class (mats alpha): 0 surface, 1 opening, 2 sign, 3 target outline.
    int cls(uint id) { if (id == 0u) return -1; int m = int(id - 1u); return int(texelFetch(mats, ivec2(m % 1024, m / 1024), 0).a + 0.5); }
    bool edgeBetween(uvec2 a, uvec2 b) {
      int ca = cls(a.x), cb = cls(b.x);
      if (ca == 3 || cb == 3) return false;
      if ((a.x == 0u) != (b.x == 0u)) return true;
      if ((ca == 2 || cb == 2) && a.x != b.x) return true;
      if ((ca == 1) != (cb == 1)) return true;
      return a.y != b.y;
    }
    vec3 sceneColour(ivec2 p) {
      ivec2 size = textureSize(ids, 0);
      uvec2 here = texelFetch(ids, p, 0).rg;
      uint id = here.x;
      vec3 c = vec3(0.0);
      if (id > 0u) { int m = int(id - 1u); c = texelFetch(mats, ivec2(m % 1024, m / 1024), 0).rgb; }
      if (hasEdge == 1) {
        bool right = p.x + 1 < size.x && edgeBetween(here, texelFetch(ids, p + ivec2(1, 0), 0).rg);
        bool below = p.y > 0 && edgeBetween(here, texelFetch(ids, p - ivec2(0, 1), 0).rg);
        if (right || below) c = edge;
      }
      return c;
    }`;
  const smokeOver = `
    uniform sampler2D opac;
    uniform int mode;         // 0 view, 1 clear, 2 opacity
    uniform vec3 smoke;
    uniform int hasImage;
    uniform ivec2 image;      // the smoke image's size
    uniform ivec2 canvasSize;
    float enc(float v) { v = clamp(v, 0.0, 1.0); return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055; }
    vec4 smokeOver(vec3 c) {
      vec2 size = vec2(canvasSize);
      float o = 0.0;
      if (hasImage == 1) {
        // Image row 0 is the top; canvas rows count from the bottom.
        int col = clamp(int(floor(gl_FragCoord.x / size.x * float(image.x))), 0, image.x - 1);
        int row = clamp(int(floor((size.y - gl_FragCoord.y) / size.y * float(image.y))), 0, image.y - 1);
        o = texelFetch(opac, ivec2(col, row), 0).r;
      }
      if (mode == 2) return vec4(vec3(1.0 - clamp(o, 0.0, 1.0)), 1.0);
      if (mode == 1) o = 0.0;
      vec3 v = (1.0 - o) * c + o * smoke;
      return vec4(enc(v.r), enc(v.g), enc(v.b), 1.0);
    }`;
  const header = `#version 300 es
    precision highp float; precision highp int; precision highp usampler2D;`;
  // One pass: the scene's colour and the smoke over it.
  const showProgram = program(fullScreen, `${header}${sceneColour}${smokeOver}
    out vec4 colour;
    void main() { colour = smokeOver(sceneColour(ivec2(gl_FragCoord.xy))); }`);
  const twoStage = Boolean(gl.getExtension('EXT_color_buffer_float'));
  // Pass 2a: the clear scene's linear colour; pass 2b: the smoke over it.
  const sceneProgram = twoStage && program(fullScreen, `${header}${sceneColour}
    out vec4 colour;
    void main() { colour = vec4(sceneColour(ivec2(gl_FragCoord.xy)), 1.0); }`);
  const compositeProgram = twoStage && program(fullScreen, `${header}${smokeOver}
    uniform sampler2D sceneTex;
    out vec4 colour;
    void main() { colour = smokeOver(texelFetch(sceneTex, ivec2(gl_FragCoord.xy), 0).rgb); }`);
  viewer.twoStage = twoStage;

  // The canvas takes the camera's aspect ratio once the scene is known; the pass-1 targets
  // follow its size.
  const W = canvas.width;
  let H = canvas.height;
  const idTex = gl.createTexture();
  const depth = gl.createRenderbuffer();
  const fbo = gl.createFramebuffer();
  const sceneTex = gl.createTexture();
  const sceneFbo = gl.createFramebuffer();
  // What the scene texture was drawn for (camera, geometry state, size); null: nothing yet.
  let sceneKey = null;
  function makeTargets() {
    sceneKey = null;
    gl.bindTexture(gl.TEXTURE_2D, idTex);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RG32UI, W, H);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT24, W, H);
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, idTex, 0);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
    if (twoStage) {
      gl.bindTexture(gl.TEXTURE_2D, sceneTex);
      gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32F, W, H);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.bindFramebuffer(gl.FRAMEBUFFER, sceneFbo);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, sceneTex, 0);
    }
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }

  function floatTexture() {
    const t = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, t);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    return t;
  }
  const matTex = floatTexture();
  const opacTex = floatTexture();
  gl.bindTexture(gl.TEXTURE_2D, opacTex);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.R32F, 1, 1, 0, gl.RED, gl.FLOAT, new Float32Array([0]));
  let opacSize = null;

  const emptyVao = gl.createVertexArray();
  // One set of buffers per geometry state (FDS HIDE_OBST / SHOW_OBST: obstructions that
  // disappear or appear at a time); the state of the slider's time is drawn.
  const states = [];

  function uploadGeometry(buf) {
    const head = new Uint32Array(buf, 0, 3);
    const [nTri, nLine, nSurf] = head;
    let off = 12;
    const pos = new Float32Array(buf, off, nTri * 3); off += nTri * 12;
    const mat = new Uint32Array(buf, off, nTri); off += nTri * 4;
    const plane = new Uint32Array(buf, off, nTri); off += nTri * 4;
    const lpos = new Float32Array(buf, off, nLine * 3); off += nLine * 12;
    const lmat = new Uint32Array(buf, off, nLine);
    const attr = (loc, data, size, int) => {
      const b = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, b);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(loc);
      if (int) gl.vertexAttribIPointer(loc, size, gl.UNSIGNED_INT, 0, 0);
      else gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
    };
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    attr(0, pos, 3, false); attr(1, mat, 1, true); attr(2, plane, 1, true);
    const lineVao = gl.createVertexArray();
    gl.bindVertexArray(lineVao);
    attr(0, lpos, 3, false); attr(1, lmat, 1, true);
    // Lines lie on no plane (0).
    gl.disableVertexAttribArray(2);
    gl.vertexAttribI4ui(2, 0, 0, 0, 0);
    gl.bindVertexArray(null);
    return { vao, lineVao, triCount: nTri, surfaceCount: nSurf, lineCount: nLine };
  }
  const geometryState = () => (S.scene && S.scene.frame_states ? S.scene.frame_states[S.ti] || 0 : 0);

  function uploadMaterials(materials) {
    const n = Math.max(1, materials.length);
    const w = Math.min(1024, n), h = Math.ceil(n / 1024);
    const data = new Float32Array(w * h * 4);
    materials.forEach((m, i) => { data.set([m.colour[0], m.colour[1], m.colour[2], m.edge_class || 0], i * 4); });
    gl.bindTexture(gl.TEXTURE_2D, matTex);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, w, h, 0, gl.RGBA, gl.FLOAT, data);
    sceneKey = null;
  }

  // The projection of the scene's camera: x_ndc = (right·d)/(forward·d)/half_width, etc.,
  // the same pinhole as the server's rays. Column-major.
  function mvp(eye, look) {
    const [hw, hh] = S.scene.camera.half_extent;
    const f = unit(sub(look, eye));
    const r = unit(cross(f, [0, 0, 1]));
    const u = cross(r, f);
    const [lo, hi] = S.scene.bounds;
    const far = 4 * norm(sub(hi, lo)) + 1, near = 0.01;
    const a = -(far + near) / (far - near), b = -2 * far * near / (far - near);
    // rows of P·V
    const row0 = [r[0] / hw, r[1] / hw, r[2] / hw, -dot(r, eye) / hw];
    const row1 = [u[0] / hh, u[1] / hh, u[2] / hh, -dot(u, eye) / hh];
    const row2 = [-f[0] * a, -f[1] * a, -f[2] * a, dot(f, eye) * a + b];
    const row3 = [f[0], f[1], f[2], -dot(f, eye)];
    const m = new Float32Array(16);
    for (let c = 0; c < 4; c++) {
      m[c * 4 + 0] = row0[c]; m[c * 4 + 1] = row1[c]; m[c * 4 + 2] = row2[c]; m[c * 4 + 3] = row3[c];
    }
    return m;
  }

  // The scene (pass 1, and 2a where kept) is drawn again only when the camera, the geometry
  // state or the size changed; a new smoke image alone is only composited (pass 2b).
  function draw() {
    if (!S.scene) return;
    const key = `${camKey(S.eye, S.look)}|${geometryState()}|${W}x${H}`;
    if (!twoStage || key !== sceneKey) {
      drawIds();
      if (twoStage) {
        gl.bindFramebuffer(gl.FRAMEBUFFER, sceneFbo);
        gl.viewport(0, 0, W, H);
        gl.disable(gl.DEPTH_TEST);
        gl.useProgram(sceneProgram);
        bindScene(sceneProgram);
        gl.drawArrays(gl.TRIANGLES, 0, 3);
        sceneKey = key;
      }
      viewer.sceneDraws += 1;
    }
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, W, H);
    gl.disable(gl.DEPTH_TEST);
    const prog = twoStage ? compositeProgram : showProgram;
    gl.useProgram(prog);
    gl.bindVertexArray(emptyVao);
    if (twoStage) {
      gl.activeTexture(gl.TEXTURE3); gl.bindTexture(gl.TEXTURE_2D, sceneTex);
      gl.uniform1i(gl.getUniformLocation(prog, 'sceneTex'), 3);
    } else {
      bindScene(prog);
    }
    const loc = (n) => gl.getUniformLocation(prog, n);
    gl.activeTexture(gl.TEXTURE2); gl.bindTexture(gl.TEXTURE_2D, opacTex);
    gl.uniform1i(loc('opac'), 2);
    gl.uniform1i(loc('mode'), { view: 0, clear: 1, opacity: 2 }[S.display]);
    gl.uniform3fv(loc('smoke'), S.scene.smoke);
    gl.uniform1i(loc('hasImage'), opacSize ? 1 : 0);
    gl.uniform2i(loc('image'), opacSize ? opacSize[0] : 1, opacSize ? opacSize[1] : 1);
    gl.uniform2i(loc('canvasSize'), W, H);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    drawMap();
  }

  // Pass 1: material and plane ids of every canvas pixel.
  function drawIds() {
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.viewport(0, 0, W, H);
    gl.clearBufferuiv(gl.COLOR, 0, new Uint32Array([0, 0, 0, 0]));
    gl.clear(gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LEQUAL);
    gl.disable(gl.CULL_FACE);
    gl.useProgram(idProgram);
    gl.uniformMatrix4fv(gl.getUniformLocation(idProgram, 'mvp'), false, mvp(S.eye, S.look));
    const g = states[Math.min(states.length - 1, geometryState())];
    viewer.geometryState = states.indexOf(g);
    gl.bindVertexArray(g.vao);
    gl.drawArrays(gl.TRIANGLES, 0, g.surfaceCount);
    if (g.triCount > g.surfaceCount) {
      gl.enable(gl.POLYGON_OFFSET_FILL);
      gl.polygonOffset(-1, -4);
      gl.drawArrays(gl.TRIANGLES, g.surfaceCount, g.triCount - g.surfaceCount);
      gl.disable(gl.POLYGON_OFFSET_FILL);
    }
    if (g.lineCount > 0) {
      gl.bindVertexArray(g.lineVao);
      gl.drawArrays(gl.LINES, 0, g.lineCount);
    }
    gl.bindVertexArray(emptyVao);
  }

  // The scene-colour inputs of `prog` (ids, materials, edges).
  function bindScene(prog) {
    const loc = (n) => gl.getUniformLocation(prog, n);
    gl.activeTexture(gl.TEXTURE0); gl.bindTexture(gl.TEXTURE_2D, idTex);
    gl.activeTexture(gl.TEXTURE1); gl.bindTexture(gl.TEXTURE_2D, matTex);
    gl.uniform1i(loc('ids'), 0);
    gl.uniform1i(loc('mats'), 1);
    gl.uniform3fv(loc('edge'), S.scene.edges || [0, 0, 0]);
    gl.uniform1i(loc('hasEdge'), S.scene.edges ? 1 : 0);
  }

  // ---- frames from the server
  const aspect = () => S.scene.camera.half_extent[1] / S.scene.camera.half_extent[0];
  function sizeFor(quality) {
    const w = quality === 'still' ? W : Math.min(240, W);
    return [w, Math.max(1, Math.round(w * aspect()))];
  }

  function parseFrame(buf) {
    const n = new Uint32Array(buf, 0, 1)[0];
    const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 4, n)));
    let off = 4 + n;
    off += (4 - (off % 4)) % 4;
    const count = header.width * header.height;
    const arrays = {};
    for (const name of header.arrays) {
      arrays[name] = new Float32Array(buf, off, count);
      off += count * 4;
    }
    // Moving frames bring τ only: opacity = 1 − e^−τ, as the server computes it.
    if (!arrays.opacity && arrays.optical_depth) {
      const tau = arrays.optical_depth;
      const op = new Float32Array(count);
      for (let i = 0; i < count; i++) op[i] = -Math.expm1(-tau[i]);
      arrays.opacity = op;
    }
    return { header, arrays };
  }

  // Two lanes: frames while moving (reduced resolution, one in flight, the latest wanted
  // next) and the full-resolution frame once still, which a new move aborts. Only a frame
  // newer than the one on screen is shown.
  let seq = 0, shownSeq = 0;
  const lanes = { moving: { inflight: null, pending: null, abort: null }, still: { inflight: null, pending: null, abort: null } };
  const busy = () => Boolean(lanes.moving.inflight || lanes.moving.pending || lanes.still.inflight || lanes.still.pending);
  function want(quality) {
    const req = { eye: S.eye.slice(), look: S.look.slice(), ti: S.ti, quality, seq: ++seq };
    if (quality === 'moving') {
      lanes.still.pending = null;
      if (lanes.still.abort) {
        lanes.still.abort.abort();
        S.stillAsked = '';
      }
    }
    lanes[quality].pending = req;
    pump(quality);
  }
  const camKey = (eye, look) => eye.join(',') + ';' + look.join(',');

  async function pump(quality) {
    const lane = lanes[quality];
    if (lane.inflight || !lane.pending) return;
    const req = lane.pending;
    lane.pending = null;
    lane.inflight = req;
    const ctrl = new AbortController();
    lane.abort = ctrl;
    const [w, h] = sizeFor(req.quality);
    const t0 = performance.now();
    try {
      const r = await fetch(api('frame', {
        t: String(S.times[req.ti]), eye: req.eye.join(','), look_at: req.look.join(','), width: String(w), height: String(h), quality: req.quality,
      }), { signal: ctrl.signal });
      if (!r.ok) {
        let msg = `${r.status}`;
        try { msg = (await r.json()).error; } catch (e) { /* not JSON */ }
        say(`the server refused this view: ${msg}`);
      } else {
        const tArrived = performance.now();
        const body = await r.arrayBuffer();
        // This answer is in: the next request goes out before this frame is drawn, so the
        // server computes it meanwhile (still at most one in flight per lane).
        release(lane, req);
        const frame = parseFrame(body);
        if (req.seq > shownSeq) {
          shownSeq = req.seq;
          const tParsed = performance.now();
          showFrame(frame, req);
          gl.finish();
          const ms = performance.now() - t0;
          viewer.timings.push({
            quality: req.quality, width: w, height: h, ms, server: frame.header.server_ms, path: frame.header.path,
            // Where the time went on this side (ms): the answer's arrival, decoding, upload and drawing.
            arrive: tArrived - t0, decode: tParsed - tArrived, draw: performance.now() - tParsed,
            // From the answer leaving the server to its header here (same machine, same clock).
            transfer: frame.header.sent_epoch_ms ? performance.timeOrigin + tArrived - frame.header.sent_epoch_ms : null,
            // From the request leaving here to the server beginning on it.
            request: frame.header.received_epoch_ms ? frame.header.received_epoch_ms - (performance.timeOrigin + t0) : null,
            // The server's whole time, from beginning on the request to sending the answer.
            serverWall: frame.header.sent_epoch_ms && frame.header.received_epoch_ms ? frame.header.sent_epoch_ms - frame.header.received_epoch_ms : null,
          });
          if (viewer.timings.length > 200) viewer.timings.shift();
          say(`${req.quality === 'still' ? 'full' : 'moving'} ${w}×${h}: ${ms.toFixed(0)} ms`);
        }
      }
    } catch (e) {
      if (e.name !== 'AbortError') fail(`no answer from the server: ${e}`);
    }
    release(lane, req);
  }
  function release(lane, req) {
    if (lane.inflight !== req) return;
    lane.inflight = null;
    lane.abort = null;
    pump(req.quality);
  }

  function showFrame(frame, req) {
    const { header, arrays } = frame;
    gl.bindTexture(gl.TEXTURE_2D, opacTex);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.R32F, header.width, header.height, 0, gl.RED, gl.FLOAT, arrays.opacity);
    opacSize = [header.width, header.height];
    // Moving frames carry τ only (opacity derived here): targets, maps and visibility stay those of the
    // last full frame.
    if (header.quality !== 'moving') S.full = header;
    S.frame = frame;
    draw();
    viewer.framesShown += 1;
    viewer.shown = {
      eye: req.eye, look_at: req.look, t: header.time_s, ti: req.ti, width: header.width, height: header.height,
      quality: req.quality, current: camKey(req.eye, req.look) === camKey(S.eye, S.look) && req.ti === S.ti,
    };
    showStats(header);
    showTargets();
  }

  // ---- panels
  function showStats(h) {
    $('stat-t').textContent = `${fmt(h.time_s, 1)} s (frame ${h.frame})`;
    $('stat-mean').textContent = fmt(h.stats.mean_opacity, 4);
    $('stat-lambda').textContent = fmt(h.stats.lambda, 4);
    $('stat-obscured').textContent = `${fmt(100 * h.stats.obscured_fraction, 1)} % of pixels (opacity ≥ ${S.scene.obscured_threshold})`;
    $('stat-visibility').textContent = h.visibility ? `${fmt(h.visibility.mean_m, 1)} m (C = ${S.scene.visibility_factor})` : (h.quality === 'moving' ? '… (once still)' : 'not available for this table');
  }

  function showTargets() {
    const body = $('targets').querySelector('tbody');
    body.textContent = '';
    const now = S.full ? S.full.targets : [];
    const info = S.targetsInfo && S.targetsKey === camKey(S.eye, S.look) ? S.targetsInfo : null;
    S.scene.targets.forEach((t, i) => {
      const tr = document.createElement('tr');
      const cell = (text, cls) => { const td = document.createElement('td'); td.textContent = text; if (cls) td.className = cls; tr.appendChild(td); };
      cell(t.name + (t.drawn ? ' (sign)' : ''));
      const r = now[i];
      if (!r || r.visible === null) cell('not in view');
      else cell(r.visible ? 'visible' : 'lost', r.visible ? 'visible' : 'lost');
      cell(r && r.visible !== null ? fmt(r.mean_optical_depth, 2) : '–');
      if (!info) cell('…');
      else {
        const x = info.targets[i];
        if (x.pixels === 0 && x.lost_at_s === null) cell('not in view');
        else cell(x.lost_at_s === null ? 'never' : `${fmt(x.lost_at_s, 0)} s`, x.lost_at_s === null ? 'visible' : 'lost');
      }
      body.appendChild(tr);
    });
  }

  async function fetchTargets() {
    const key = camKey(S.eye, S.look);
    if (S.targetsKey === key && S.targetsInfo) return;
    try {
      const r = await fetch(api('targets', { eye: S.eye.join(','), look_at: S.look.join(',') }));
      if (!r.ok) return;
      const info = await r.json();
      if (camKey(S.eye, S.look) === key) {
        S.targetsInfo = info;
        S.targetsKey = key;
        showTargets();
      }
    } catch (e) { /* the next still view asks again */ }
  }

  // ---- floor map overlay
  // As the folder's map pictures: no data, blocked, seen, lost in smoke (sRGB).
  const MAP_COLOURS = ['rgba(255,255,255,0)', '#898989', '#3fc43f', '#e13f3f'];
  function drawMap() {
    const box = $('map-box');
    const i = S.scene.maps.findIndex((m) => m.name === S.map);
    if (i < 0 || !S.full) { box.hidden = true; return; }
    box.hidden = false;
    const spec = S.scene.maps[i];
    const mapStates = S.full.maps[i].states;
    const mc = $('map');
    const k = Math.max(1, Math.floor(240 / Math.max(spec.nx, spec.ny)));
    mc.width = spec.nx * k; mc.height = spec.ny * k;
    const ctx = mc.getContext('2d');
    ctx.clearRect(0, 0, mc.width, mc.height);
    for (let r = 0; r < spec.ny; r++) {
      for (let c = 0; c < spec.nx; c++) {
        ctx.fillStyle = MAP_COLOURS[mapStates[r * spec.nx + c]];
        ctx.fillRect(c * k, r * k, k, k);
      }
    }
    // The observer and where they look (row 0 is the largest y: north up).
    const px = (p) => [(p[0] - spec.min_xy[0]) / spec.spacing_m * k, (spec.max_xy[1] - p[1]) / spec.spacing_m * k];
    const [ex, ey] = px(S.eye);
    const d = unit([S.look[0] - S.eye[0], S.look[1] - S.eye[1], 0]);
    ctx.strokeStyle = '#1c7ed6'; ctx.fillStyle = '#1c7ed6'; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.arc(ex, ey, 4, 0, 2 * Math.PI); ctx.fill();
    ctx.beginPath(); ctx.moveTo(ex, ey); ctx.lineTo(ex + d[0] * 20, ey - d[1] * 20); ctx.stroke();
    const m = S.full.maps[i];
    $('map-caption').textContent = `${spec.name}: where "${spec.target}" is seen at ${spec.z_m} m, t = ${fmt(S.full.time_s, 0)} s — green seen (${fmt(100 * m.visible_fraction, 0)} %), red lost in smoke, grey blocked; blue: you. North up.`;
  }

  // ---- cursor readout
  canvas.addEventListener('mousemove', (e) => {
    const out = $('readout');
    if (!S.frame) { out.hidden = true; return; }
    const rect = canvas.getBoundingClientRect();
    const x = (e.clientX - rect.left) / rect.width, y = (e.clientY - rect.top) / rect.height;
    const { header, arrays } = S.frame;
    const col = Math.min(header.width - 1, Math.floor(x * header.width));
    const row = Math.min(header.height - 1, Math.floor(y * header.height));
    const p = row * header.width + col;
    const tau = arrays.optical_depth[p];
    const tr = 1 - arrays.opacity[p];
    const vis = arrays.visibility_distance_m ? `${fmt(arrays.visibility_distance_m[p], 1)} m` : '–';
    out.textContent = `τ ${fmt(tau, 3)} · transmission ${fmt(tr, 3)} · visibility ${vis}`;
    out.style.left = `${e.clientX - rect.left + 14}px`;
    out.style.top = `${e.clientY - rect.top + 14}px`;
    out.hidden = false;
  });
  canvas.addEventListener('mouseleave', () => { $('readout').hidden = true; });

  // ---- camera
  function clampEye(p) {
    const [lo, hi] = S.scene.bounds;
    const m = 0.05;
    return p.map((v, a) => Math.min(hi[a] - m, Math.max(lo[a] + m, v)));
  }
  // Input events come faster than frames: the scene is redrawn once per animation frame.
  let drawPending = false;
  function scheduleDraw() {
    if (drawPending) return;
    drawPending = true;
    requestAnimationFrame(() => { drawPending = false; draw(); });
  }
  function moved() {
    S.lastMove = performance.now();
    scheduleDraw();
    want('moving');
  }
  function setCamera(eye, look) {
    const e = clampEye(eye);
    const shift = sub(e, eye);
    S.eye = e;
    S.look = add(look, shift);
    moved();
  }
  function rotate(v, yaw, pitch) {
    // v around +z by yaw, then its elevation by pitch, kept within ±85°.
    const r = Math.hypot(v[0], v[1]);
    let az = Math.atan2(v[1], v[0]) + yaw;
    let el = Math.atan2(v[2], r) + pitch;
    const lim = 85 * Math.PI / 180;
    el = Math.max(-lim, Math.min(lim, el));
    const n = norm(v);
    return [n * Math.cos(el) * Math.cos(az), n * Math.cos(el) * Math.sin(az), n * Math.sin(el)];
  }
  let drag = null;
  canvas.addEventListener('mousedown', (e) => { drag = { x: e.clientX, y: e.clientY }; canvas.focus(); e.preventDefault(); });
  window.addEventListener('mouseup', () => { drag = null; });
  window.addEventListener('mousemove', (e) => {
    if (!drag || !S.scene) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag = { x: e.clientX, y: e.clientY };
    if (S.nav === 'orbit') {
      const v = rotate(sub(S.eye, S.look), -dx * 0.005, dy * 0.005);
      setCamera(add(S.look, v), S.look);
    } else {
      const v = rotate(sub(S.look, S.eye), -dx * 0.004, -dy * 0.004);
      S.look = add(S.eye, v);
      moved();
    }
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    const v = sub(S.eye, S.look);
    const k = Math.exp(Math.sign(e.deltaY) * 0.1);
    const n = Math.max(0.3, norm(v) * k);
    setCamera(add(S.look, scale(unit(v), n)), S.look);
  }, { passive: false });
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== 'radio' && e.target.type !== 'checkbox') return;
    const k = e.key.toLowerCase();
    if ('wasdqe'.includes(k) && k.length === 1) { S.keys.add(k); e.preventDefault(); }
    if (k === 'shift') S.keys.add('shift');
    if (k === ' ') { togglePlay(); e.preventDefault(); }
  });
  window.addEventListener('keyup', (e) => { S.keys.delete(e.key.toLowerCase()); });
  window.addEventListener('blur', () => S.keys.clear());

  let lastTick = performance.now();
  function tick(now) {
    const dt = Math.min(0.1, (now - lastTick) / 1000);
    lastTick = now;
    if (S.scene && S.keys.size) {
      const speed = (S.keys.has('shift') ? 6 : 2) * dt;
      const f = unit([S.look[0] - S.eye[0], S.look[1] - S.eye[1], 0]);
      const r = [f[1], -f[0], 0];
      let d = [0, 0, 0];
      if (S.keys.has('w')) d = add(d, f);
      if (S.keys.has('s')) d = sub(d, f);
      if (S.keys.has('d')) d = add(d, r);
      if (S.keys.has('a')) d = sub(d, r);
      if (!S.fixHeight && S.keys.has('e')) d = add(d, [0, 0, 1]);
      if (!S.fixHeight && S.keys.has('q')) d = sub(d, [0, 0, 1]);
      if (norm(d) > 0) {
        d = scale(unit(d), speed);
        setCamera(add(S.eye, d), add(S.look, d));
      }
    }
    // Still for a moment: the full-resolution view, the targets' times of loss, the URL.
    if (S.scene && !S.playing && performance.now() - S.lastMove > 300) {
      const sh = viewer.shown;
      const current = sh && camKey(sh.eye, sh.look_at) === camKey(S.eye, S.look) && sh.ti === S.ti;
      const key = `${camKey(S.eye, S.look)}@${S.ti}`;
      if (!(current && sh.quality === 'still') && !busy() && S.stillAsked !== key) {
        S.stillAsked = key;
        want('still');
      }
      // The targets' times of loss (every frame of the run) once the full view is shown, so
      // that they do not hold it back.
      if (current && sh.quality === 'still' && performance.now() - S.lastMove > 600) {
        fetchTargets();
        saveUrl();
      }
    }
    if (S.playing) play(now);
    requestAnimationFrame(tick);
  }

  // ---- time
  const slider = $('time');
  function setTime(ti) {
    S.ti = Math.max(0, Math.min(S.times.length - 1, ti));
    slider.value = String(S.ti);
    $('time-label').textContent = `t = ${fmt(S.times[S.ti], 1)} s`;
  }
  // A new time with the camera still: the 3-D scene changes only where the geometry state
  // does (HIDE_OBST); the smoke comes with the frame.
  function timeMoved() {
    S.lastMove = performance.now();
    if (geometryState() !== viewer.geometryState) scheduleDraw();
    want('moving');
  }
  slider.addEventListener('input', () => { setTime(Number(slider.value)); timeMoved(); });
  let lastStep = 0;
  function play(now) {
    const sh = viewer.shown;
    if (!sh || sh.ti !== S.ti || busy()) return;
    if (now - lastStep < 1000 / 8) return;
    if (S.ti >= S.times.length - 1) { togglePlay(false); return; }
    lastStep = now;
    setTime(S.ti + 1);
    timeMoved();
  }
  function togglePlay(on) {
    S.playing = on === undefined ? !S.playing : on;
    if (S.playing && S.ti >= S.times.length - 1) setTime(0);
    $('play').textContent = S.playing ? '❚❚' : '▶';
    $('play').setAttribute('aria-label', S.playing ? 'pause' : 'play');
  }
  $('play').addEventListener('click', () => togglePlay());

  // ---- controls
  document.querySelectorAll('input[name=nav]').forEach((el) => el.addEventListener('change', () => { S.nav = el.value; }));
  document.querySelectorAll('input[name=display]').forEach((el) => el.addEventListener('change', () => { S.display = el.value; draw(); }));
  $('fix-height').addEventListener('change', (e) => { S.fixHeight = e.target.checked; });
  $('map-select').addEventListener('change', (e) => { S.map = e.target.value; draw(); });
  function cameraToml() {
    const c = S.scene.camera;
    const v = (p) => `[${p.map(tomlFloat).join(', ')}]`;
    return `[camera]\neye = ${v(S.eye)}\nlook_at = ${v(S.look)}\nup = [0.0, 0.0, 1.0]\n${c.viewport_toml}\nresolution = [${c.resolution[0]}, ${c.resolution[1]}]\n`;
  }
  $('copy-camera').addEventListener('click', async () => {
    const text = cameraToml();
    $('camera-toml').textContent = text;
    try {
      await navigator.clipboard.writeText(text);
      say('the [camera] block is on the clipboard');
    } catch (e) {
      say('select the [camera] block below and copy it');
    }
  });
  $('reset-camera').addEventListener('click', () => { setCamera(S.scene.camera.eye.slice(), S.scene.camera.look_at.slice()); });

  function saveUrl() {
    const q = new URLSearchParams({
      token, t: String(S.times[S.ti]), eye: S.eye.map((x) => +x.toFixed(4)).join(','), look_at: S.look.map((x) => +x.toFixed(4)).join(','),
    });
    const url = `${location.pathname}?${q}`;
    if (url !== location.pathname + location.search) history.replaceState(null, '', url);
  }

  function point(text) {
    if (!text) return null;
    const v = text.split(',').map(Number);
    return v.length === 3 && v.every(Number.isFinite) ? v : null;
  }

  // ---- start
  async function start() {
    if (!token) { fail('this address has no token: open the address sightline view printed'); return; }
    const [sr, gr] = await Promise.all([fetch(api('scene')), fetch(api('geometry'))]);
    if (!sr.ok || !gr.ok) {
      fail(sr.status === 401 || gr.status === 401 ? 'the token is wrong: open the address sightline view printed' : `the server answered ${sr.status}/${gr.status}`);
      return;
    }
    S.scene = await sr.json();
    H = Math.max(1, Math.round(W * S.scene.camera.half_extent[1] / S.scene.camera.half_extent[0]));
    canvas.height = H;
    makeTargets();
    states.push(uploadGeometry(await gr.arrayBuffer()));
    for (let k = 1; k < (S.scene.geometry_states || []).length; k++) {
      const r = await fetch(api('geometry', { state: String(k) }));
      if (!r.ok) { fail(`the server answered ${r.status} for geometry state ${k}`); return; }
      states.push(uploadGeometry(await r.arrayBuffer()));
    }
    uploadMaterials(S.scene.materials);
    S.times = S.scene.times;
    $('scene-name').textContent = S.scene.scene || '';
    $('source').textContent = `${S.scene.format} · ${S.scene.source} · α_m = ${S.scene.optics.mass_extinction_m2_per_g} m²/g`;
    slider.max = String(S.times.length - 1);
    for (const m of S.scene.maps) {
      const o = document.createElement('option');
      o.value = m.name; o.textContent = m.name;
      $('map-select').appendChild(o);
    }
    // The view of the URL (paused at t), else the scene's camera at the first frame.
    const eye = point(params.get('eye')), look = point(params.get('look_at'));
    S.eye = eye || S.scene.camera.eye.slice();
    S.look = look || S.scene.camera.look_at.slice();
    let ti = 0;
    const t = Number(params.get('t'));
    if (params.has('t') && Number.isFinite(t)) {
      S.times.forEach((x, i) => { if (Math.abs(x - t) < Math.abs(S.times[ti] - t)) ti = i; });
    }
    setTime(ti);
    const warn = $('warnings');
    for (const w of S.scene.warnings) {
      const li = document.createElement('li');
      li.textContent = w;
      warn.appendChild(li);
    }
    $('warnings-box').hidden = S.scene.warnings.length === 0;
    viewer.ready = true;
    draw();
    want('moving');
    requestAnimationFrame(tick);
  }
  start().catch((e) => fail(`could not start: ${e}`));
})();
