// tonekit X-Toon look for three.js, written by `tonekit export --target threejs`.
//
// A runner of look.json's render plan (tonekit's own, see docs/plan.md): its passes in
// order, each into its targets with its render state, each draw a THREE.RawShaderMaterial
// (GLSL 3) of an exported program (glsl/es300/<program>.vert|frag: tonekit's own shader
// files, so the same formulas). A uniform is a value, or a rule of the frame context that
// is evaluated at every frame from three.js's camera, the meshes' bounding boxes, the
// lights and the time (RULES below: the same rules as tonekit's renderer/rules.py). So
// your own camera and your own object refit an automatic depth range as tonekit would; a
// parameter the look gave explicitly stays fixed.
//
//   import * as THREE from "three";
//   import { loadLook } from "./look.js";
//   const look = await loadLook(THREE);          // reads look.json, the shaders, tone.png
//   look.apply(gltf.scene);                      // X-Toon materials on every mesh
//   look.render(renderer, scene, camera);        // the plan: linear targets, then sRGB
//
// A scene's export (look.json kind "scene") has a part per look: each mesh of model.glb
// names its part in its node's extras (userData.tonekit.part), and each of the plan's draws
// is drawn over its part's meshes (or the shadow casters', or one full-screen triangle),
// with the part's own programs and tone texture; the shadow passes write the lights'
// shadow maps, which the later passes sample.
//
// The colour pass writes premultiplied linear colour into a half-float multisampled
// target cleared to the background; the output pass (straight sRGB) draws into the
// canvas. In an EffectComposer pipeline use materialFor(mesh) and an output pass of your
// own.

const GLTF_TO_THREE = {
  POSITION: "position",
  NORMAL: "normal",
  TEXCOORD_0: "uv",
  COLOR_0: "color",
  _SMOOTH_NORMAL: "_smooth_normal",
};

function stripVersion(src) {
  // three.js writes "#version 300 es" itself for glslVersion GLSL3.
  return src.replace(/^#version[^\n]*\n/, "");
}

// ------------------------------------------------------------------------ the rules
// One function per rule of tonekit's rule table (renderer/rules.py), on a frame context
// (frameContext below): eye, forward (unit look-at), near, far, fov (vertical, degrees),
// aspect, view and proj (row-major 4x4), bounds ([min, max] world corners of the object),
// lights ([{kind, vector, intensity}], the first is the key light), time, size ([w, h]).
// Matrices come out row-major (m[row][col]), as look.json writes them.

export class RuleError extends Error {
  constructor(where, reason) {
    super(`${where}: ${reason}`);
    this.where = where;
    this.reason = reason;
  }
}

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const norm = (a) => Math.sqrt(dot(a, a));
const centre = (b) => [0, 1, 2].map((i) => (b[0][i] + b[1][i]) / 2);
// Python's format(v, "g"), for messages that read as tonekit's.
function g(v) {
  if (v === 0 || !Number.isFinite(v)) return String(v);
  const exp = Math.floor(Math.log10(Math.abs(Number(v.toPrecision(6)))));
  if (exp < -4 || exp >= 6) {
    const [m, e] = v.toExponential(5).split("e");
    const n = Number.parseInt(e, 10);
    return `${m.replace(/\.?0+$/, "")}e${n < 0 ? "-" : "+"}${String(Math.abs(n)).padStart(2, "0")}`;
  }
  return String(Number(v.toPrecision(6)));
}

function matmul(a, b) {
  return a.map((row) => b[0].map((_, j) => row.reduce((s, v, k) => s + v * b[k][j], 0)));
}

// The view depths (along the look-at vector) of the 8 corners of the bounds.
export function cornerDepths(ctx) {
  const out = [];
  for (const x of [ctx.bounds[0][0], ctx.bounds[1][0]])
    for (const y of [ctx.bounds[0][1], ctx.bounds[1][1]])
      for (const z of [ctx.bounds[0][2], ctx.bounds[1][2]])
        out.push(dot(sub([x, y, z], ctx.eye), ctx.forward));
  return out;
}

const lightVec4 = (l) => [...l.vector, l.kind === "point" ? 1 : 0];

function lightSums(lights) {
  // X^2-Toon Eq. 2 in O(1): Dir = normalize(S - n P); a directional light outweighs
  // every point light, so with any, S sums the directional ones and n = 0.
  const dirs = lights.filter((l) => l.kind === "directional");
  const sumOf = (ls) =>
    ls.reduce((s, l) => s.map((c, i) => c + l.intensity * l.vector[i]), [0, 0, 0]);
  if (dirs.length) return [sumOf(dirs), 0];
  return [sumOf(lights), lights.reduce((s, l) => s + l.intensity, 0)];
}

export function depthParams(ctx, { z_min = null, z_max = null, r = null } = {}) {
  const depths = cornerDepths(ctx);
  if (z_min === null) z_min = Math.max(Math.min(...depths), ctx.near);
  if (r === null) {
    if (z_max === null) z_max = Math.max(...depths);
    if (z_max <= z_min * (1 + 1e-6))
      throw new RuleError(
        "params.z_max",
        `z_max (${g(z_max)}) must be > z_min (${g(z_min)}); set params z_min and z_max ` +
          "(the automatic range from the model bounds is empty)",
      );
    r = z_max / z_min;
  }
  return { z_min, z_max: z_min * r, r };
}

export function focusParams(ctx, { focus = null, z_min = null, r = 4.0 } = {}) {
  if (focus === null) focus = norm(sub(centre(ctx.bounds), ctx.eye));
  if (z_min === null) z_min = focus / 20;
  if (focus - r * z_min <= 0)
    throw new RuleError(
      "params.focus",
      "need focus - r * z_min > 0 (near side of the focus formula), got " +
        `focus=${g(focus)}, z_min=${g(z_min)}, r=${g(r)}`,
    );
  return { focus, z_min, r };
}

// ---- shadow maps (renderer/rules.py: directional_shadow, point_shadow, shadows_rule)
const SHADOW_OFFSET_TEXELS = 0.75;
const SHADOW_DEPTH_BIAS_TEXELS = 0.25;
const CUBE_FACES = [
  [[1, 0, 0], [0, 1, 0]],
  [[-1, 0, 0], [0, 1, 0]],
  [[0, 1, 0], [0, 0, 1]],
  [[0, -1, 0], [0, 0, 1]],
  [[0, 0, 1], [0, 1, 0]],
  [[0, 0, -1], [0, 1, 0]],
];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a) => {
  const n = norm(a);
  return a.map((c) => c / n);
};
const ptp = (v) => Math.max(...v) - Math.min(...v);
const boundsRadius = (b) => norm(sub(b[1], b[0])) / 2;

function boundsCorners(b) {
  const out = [];
  for (const x of [b[0][0], b[1][0]])
    for (const y of [b[0][1], b[1][1]]) for (const z of [b[0][2], b[1][2]]) out.push([x, y, z]);
  return out;
}

// World -> view of an eye looking along forward (down -z), row-major.
function lookAtMatrix(eye, forward, up) {
  const f = unit(forward);
  const s = unit(cross(f, up));
  const u = cross(s, f);
  return [
    [...s, -dot(s, eye)],
    [...u, -dot(u, eye)],
    [-f[0], -f[1], -f[2], dot(f, eye)],
    [0, 0, 0, 1],
  ];
}

function orthographic(l, r, b, t, n, f) {
  return [
    [2 / (r - l), 0, 0, -(r + l) / (r - l)],
    [0, 2 / (t - b), 0, -(t + b) / (t - b)],
    [0, 0, -2 / (f - n), -(f + n) / (f - n)],
    [0, 0, 0, 1],
  ];
}

function perspective(tanHalf, n, f) {
  return [
    [1 / tanHalf, 0, 0, 0],
    [0, 1 / tanHalf, 0, 0],
    [0, 0, (f + n) / (n - f), (2 * f * n) / (n - f)],
    [0, 0, -1, 0],
  ];
}

// Texels the filter compares beyond the point: half its step (a 2 x 2 grid) and the
// bilinear footprint (renderer/rules.py _filter_reach).
const filterReach = (softness) => 0.5 * softness + 1;
const softnessOf = (light) => light.shadow_softness ?? 1;

function directionalShadow(light, bounds, size) {
  const f = light.vector.map((c) => -c); // from the light toward the scene
  const up = Math.abs(f[1]) < 0.99 ? [0, 1, 0] : [1, 0, 0];
  const c = centre(bounds);
  const view = lookAtMatrix(c, f, up);
  const corners = boundsCorners(bounds).map((p) => sub(p, c));
  const x = corners.map((p) => dot(p, view[0]));
  const y = corners.map((p) => dot(p, view[1]));
  const depth = corners.map((p) => dot(p, f));
  const extent = Math.max(ptp(x), ptp(y), boundsRadius(bounds) * 1e-3, 1e-9);
  const k = filterReach(softnessOf(light)) + 2;
  const half = (0.5 * extent) / (1 - (2 * k) / size);
  const cx = (Math.max(...x) + Math.min(...x)) / 2;
  const cy = (Math.max(...y) + Math.min(...y)) / 2;
  const pad = 0.01 * Math.max(ptp(depth), extent) + 1e-6;
  const near = Math.min(...depth) - pad;
  const far = Math.max(...depth) + pad;
  const proj = orthographic(cx - half, cx + half, cy - half, cy + half, near, far);
  const texel = (2 * half) / size;
  const bias = (SHADOW_DEPTH_BIAS_TEXELS * texel) / (far - near);
  return [[matmul(proj, view)], [texel, SHADOW_OFFSET_TEXELS, bias, softnessOf(light)]];
}

function pointShadow(light, bounds, size) {
  const pos = light.vector;
  const radius = Math.max(boundsRadius(bounds), 1e-9);
  const clipped = pos.map((v, i) => Math.min(Math.max(v, bounds[0][i]), bounds[1][i]));
  const nearest = norm(sub(pos, clipped)); // 0 inside the box
  const farthest = Math.max(...boundsCorners(bounds).map((p) => norm(sub(p, pos))));
  const near = Math.max(0.5 * nearest, 1e-2 * radius);
  const far = Math.max(farthest * 1.01, near * 1.01 + 1e-6);
  const guard = Math.ceil(filterReach(softnessOf(light))) + 1;
  const tanHalf = size / (size - 2 * guard);
  const proj = perspective(tanHalf, near, far);
  const views = CUBE_FACES.map(([axis, up]) => matmul(proj, lookAtMatrix(pos, axis, up)));
  const texel = (2 * tanHalf) / size;
  const mid = Math.max(norm(sub(centre(bounds), pos)), near);
  const slope = (far * near) / ((far - near) * mid * mid);
  const bias = SHADOW_DEPTH_BIAS_TEXELS * texel * mid * slope;
  return [views, [texel, SHADOW_OFFSET_TEXELS, bias, softnessOf(light)]];
}

export const RULES = {
  camera: (ctx) => ({
    u_view_proj: matmul(ctx.proj, ctx.view),
    u_view: ctx.view,
    u_eye: ctx.eye,
    u_forward: ctx.forward,
  }),
  lights: (ctx) => {
    const [s, n] = lightSums(ctx.lights);
    return {
      u_key_light: lightVec4(ctx.lights[0]),
      u_light_count: ctx.lights.length,
      u_lights: ctx.lights.map(lightVec4),
      u_light_weights: ctx.lights.map((l) => l.intensity),
      u_ld_sum: s,
      u_ld_count: n,
    };
  },
  depth_range: (ctx, args) => {
    const p = depthParams(ctx, args);
    return { u_z_min: p.z_min, u_log_r: Math.log(p.r) };
  },
  focus_range: (ctx, args) => {
    const { focus: zc, z_min: zm, r } = focusParams(ctx, args);
    const lo = zc - zm;
    const hi = zc + zm;
    return { u_focus: [lo, hi, Math.log((zc + r * zm) / hi), Math.log((zc - r * zm) / lo)] };
  },
  oit_depth: (ctx) => {
    const d = cornerDepths(ctx);
    const z0 = Math.min(...d);
    return { u_oit_depth: [z0, 1 / Math.max(Math.max(...d) - z0, 1e-9)] };
  },
  shape_bounds: (ctx) => {
    const b = ctx.bounds;
    const ptp = Math.max(...b[0], ...b[1]) - Math.min(...b[0], ...b[1]);
    const half = [0, 1, 2].map((i) => Math.max((b[1][i] - b[0][i]) / 2, 1e-6 * Math.max(ptp, 1e-12)));
    return { u_shape_center: centre(b), u_shape_inv_axes2: half.map((h) => 1 / (h * h)) };
  },
  pattern_scale: (ctx, { space, scale = null, tam_size }) => {
    const [w, h] = tam_size;
    if (scale === null) {
      if (space === "uv") scale = w; // one tile per uv unit
      else if (space === "object") {
        // a texel a pixel at the model's centre
        const dist = dot(sub(centre(ctx.bounds), ctx.eye), ctx.forward);
        scale = ctx.size[1] / (2 * Math.max(dist, 1e-9) * Math.tan((ctx.fov * Math.PI) / 360));
      } else scale = 1;
    }
    return { u_pattern_scale: [scale / w, scale / h] };
  },
  tone_frames: (ctx, { frames }) => {
    const f0 = Math.floor(ctx.time);
    const m = (k) => ((k % frames) + frames) % frames;
    return { u_tone_frames: [m(f0), m(f0 + 1), ctx.time - f0] };
  },
  shadows: (ctx, { slots }) => {
    const out = { u_shadow_matrices: [], u_shadow_params: [], u_shadow_lights: [], u_shadow_intensity: [] };
    for (const [index, size] of slots) {
      const light = ctx.lights[index];
      const shadow = light.kind === "directional" ? directionalShadow : pointShadow;
      const [views, params] = shadow(light, ctx.bounds, size);
      out.u_shadow_matrices.push(...views);
      out.u_shadow_params.push(params);
      out.u_shadow_lights.push(lightVec4(light));
      out.u_shadow_intensity.push(light.intensity);
    }
    return out;
  },
};

// tonekit's automatic clip planes for a camera at eye looking at target: the whole of the
// bounds between them, with room (renderer/rules.py clip_planes).
export function clipPlanes(eye, target, bounds) {
  const radius = norm(sub(bounds[1], bounds[0])) / 2;
  const dist = norm(sub(eye, target));
  return [Math.max(dist - 2 * radius, dist * 1e-3, 1e-4), dist + 2 * radius + 1];
}

const rowsOf = (m) => {
  const e = m.elements; // column-major
  return [0, 1, 2, 3].map((r) => [e[r], e[r + 4], e[r + 8], e[r + 12]]);
};

// The frame context of a three.js camera (its matrices as three.js computed them).
export function frameContext(THREE, camera, bounds, lights, time, size) {
  camera.updateMatrixWorld();
  return {
    eye: camera.getWorldPosition(new THREE.Vector3()).toArray(),
    forward: camera.getWorldDirection(new THREE.Vector3()).toArray(),
    near: camera.near,
    far: camera.far,
    fov: camera.fov,
    aspect: camera.aspect,
    view: rowsOf(camera.matrixWorldInverse),
    proj: rowsOf(camera.projectionMatrix),
    bounds,
    lights,
    time,
    size,
  };
}

// Every rule call of a plan on a context: call id -> {uniform: value}. objects: object name
// -> bounds, for the calls on another object than the context's (a scene part's own).
export function evaluateRules(plan, ctx, objects = null) {
  const out = {};
  for (const [key, call] of Object.entries(plan.rules)) {
    const rule = RULES[call.rule];
    if (!rule) throw new Error(`tonekit look: look.json's plan uses rule ${call.rule}, unknown here`);
    const own = objects && call.object in objects ? { ...ctx, bounds: objects[call.object] } : ctx;
    out[key] = rule(own, call.args);
  }
  return out;
}

// ------------------------------------------------------------------- three.js values
// A uniform's three.js value from look.json's (matrices row by row). An array is padded
// to its declared length (type "vec4[MAX_LIGHTS]": the define of the draw).
function uniformValue(THREE, type, value, defines = {}) {
  const array = /^(\w+)\[(\w+)\]$/.exec(type);
  if (array) {
    const [, item, size] = array;
    const length = Number.isFinite(Number(size)) ? Number(size) : defines[size] ?? value.length;
    const out = value.map((v) => uniformValue(THREE, item, v));
    while (out.length < length) out.push(uniformValue(THREE, item, ZERO[item]));
    return out;
  }
  if (type === "mat4") return new THREE.Matrix4().set(...value.flat());
  if (type === "mat3") return new THREE.Matrix3().set(...value.flat());
  if (type === "vec2") return new THREE.Vector2(...value);
  if (type === "vec3") return new THREE.Vector3(...value);
  if (type === "vec4") return new THREE.Vector4(...value);
  return value;
}
const IDENTITY4 = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
const ZERO = { float: 0, int: 0, vec2: [0, 0], vec3: [0, 0, 0], vec4: [0, 0, 0, 0], mat4: IDENTITY4 };

// The light uniforms of a list of lights ({kind, vector, intensity}, world space; the
// first is the key light): the "lights" rule.
export function lightUniforms(lights) {
  return RULES.lights({ lights });
}

export async function loadLook(THREE, { baseUrl = new URL(".", import.meta.url).href } = {}) {
  const url = (p) => new URL(p, baseUrl).href;
  const data = await (await fetch(url("look.json"))).json();
  if (data.format !== 3) throw new Error(`tonekit look: look.json format ${data.format}, expected 3`);
  const programs = {};
  for (const [name, spec] of Object.entries(data.plan.programs)) {
    const [vert, frag] = await Promise.all(
      ["vert", "frag"].map(async (stage) => {
        const file = spec.files.replace("<dialect>", "es300").replace("vert|frag", stage);
        const r = await fetch(url(file));
        if (!r.ok) throw new Error(`tonekit look: cannot load ${file} (${r.status})`);
        return stripVersion(await r.text());
      }),
    );
    programs[name] = { vert, frag };
  }
  const tones = {};
  for (const [input, entry] of Object.entries(toneEntries(data)))
    tones[input] = entry.kind === "art_map" ? await loadArtMap(THREE, entry, url) : await loadTone(THREE, entry, url);
  return new TonekitLook(THREE, data, programs, tones);
}

// Tone input of the plan -> its look.json entry: "tone" (one look), "tone.<part>" (a scene).
export function toneEntries(data) {
  if (data.kind !== "scene") return { tone: data.tone };
  return Object.fromEntries(Object.values(data.parts).map((p) => [p.tone_input, p.tone]));
}

async function loadTone(THREE, entry, url) {
  const tone = await new THREE.TextureLoader().loadAsync(url(entry.file));
  // As look.json's "tone.upload" says: row 0 first, sRGB, no mipmaps; the shader filters.
  tone.colorSpace = THREE.SRGBColorSpace;
  tone.flipY = false;
  tone.generateMipmaps = false;
  tone.minFilter = tone.magFilter = THREE.NearestFilter;
  tone.wrapS = tone.wrapT = THREE.ClampToEdgeWrapping;
  tone.needsUpdate = true;
  return tone;
}

// A tonal art map: tam.bin as tonekit uploads it (premultiplied linear half floats) into a
// texture array whose mip levels are the drawn chain. three.js uploads level 0; the drawn
// levels are written by uploadDrawnMips() once a renderer exists (see init()).
async function loadArtMap(THREE, entry, url) {
  const r = await fetch(url(entry.data));
  if (!r.ok) throw new Error(`tonekit look: cannot load ${entry.data} (${r.status})`);
  const buffer = await r.arrayBuffer();
  const mips = entry.mips.map((m) => ({
    data: new Uint16Array(buffer, m.offset, m.bytes / 2),
    width: m.width,
    height: m.height,
  }));
  const tex = new THREE.DataArrayTexture(mips[0].data, entry.width, entry.height, entry.layers);
  tex.type = THREE.HalfFloatType;
  tex.format = THREE.RGBAFormat;
  tex.colorSpace = THREE.NoColorSpace; // linear data
  tex.flipY = false;
  tex.unpackAlignment = 1;
  tex.generateMipmaps = false;
  tex.mipmaps = mips; // three.js allocates this many levels (and uploads only the first)
  tex.minFilter = THREE.LinearMipmapLinearFilter;
  tex.magFilter = THREE.LinearFilter;
  tex.wrapS = tex.wrapT = THREE.RepeatWrapping;
  tex.drawnMips = mips;
  tex.needsUpdate = true;
  return tex;
}

function uploadDrawnMips(renderer, tex) {
  renderer.initTexture(tex);
  const gl = renderer.getContext();
  gl.bindTexture(gl.TEXTURE_2D_ARRAY, renderer.properties.get(tex).__webglTexture);
  gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
  gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  const layers = tex.image.depth;
  tex.drawnMips.forEach((m, level) => {
    if (level === 0) return;
    gl.texSubImage3D(gl.TEXTURE_2D_ARRAY, level, 0, 0, 0, m.width, m.height, layers,
      gl.RGBA, gl.HALF_FLOAT, m.data);
  });
  gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAX_LEVEL, tex.drawnMips.length - 1);
  renderer.resetState(); // three.js's cached GL state no longer matches
}

// --------------------------------------------------------------------- the plan runner
// The part a mesh is drawn by: its node's extras (a scene's model.glb), else the one part.
const ONE_PART = "model";

export class TonekitLook {
  constructor(THREE, data, programs, tones) {
    this.THREE = THREE;
    this.data = data;
    this.plan = data.plan;
    this.programs = programs;
    this.tones = tones;
    this.tone = tones.tone ?? Object.values(tones)[0]; // a one-look export's tone texture
    this.lights = data.context.lights.map((l) => ({ ...l, vector: l.vector.slice() }));
    this.time = data.context.time;
    this.lastContext = null;
    this.white = new THREE.DataTexture(new Uint8Array([255, 255, 255, 255]), 1, 1);
    this.white.needsUpdate = true;
    this.meshes = [];
    this.renderTargets = new Map(); // pass targets key -> WebGLRenderTarget
    this.where = new Map(); // plan target -> [render target key, attachment index]
    this.materials = []; // every material made, for dispose()
    // One uniform object per draw, shared by the draw's materials (per-mesh ones apart).
    this.drawUniforms = this.plan.passes.map((p) =>
      p.draws.map((d) => {
        const out = {};
        for (const [name, u] of Object.entries(d.uniforms)) {
          if ("value" in u) out[name] = { value: uniformValue(THREE, u.type, u.value, d.defines) };
          else if ("rule" in u) out[name] = { value: null };
        }
        for (const name of Object.keys(d.textures)) out[name] = { value: null };
        return out;
      }),
    );
    // Full-screen draws: one triangle each, in a scene of its own.
    const tri = new THREE.BufferGeometry();
    tri.setAttribute("position", new THREE.BufferAttribute(new Float32Array(9), 3));
    this.triangle = tri;
    this.fullscreen = this.plan.passes.map((p, i) =>
      p.draws.map((d, j) => {
        if (d.geometry !== "fullscreen") return null;
        const mesh = new THREE.Mesh(tri, this._material(p, d, this.drawUniforms[i][j]));
        mesh.frustumCulled = false;
        const scene = new THREE.Scene();
        scene.add(mesh);
        return scene;
      }),
    );
    this.screenCamera = new THREE.OrthographicCamera();
    // The colour pass's draw of each part (materialFor).
    this.colorDraw = {};
    this.plan.passes.forEach((p, pi) =>
      p.draws.forEach((d, di) => {
        const base = d.program.split(".")[0];
        if (base === "look" && !(d.geometry in this.colorDraw)) this.colorDraw[d.geometry] = [pi, di];
      }),
    );
  }

  has(name) {
    return this.drawUniforms.some((ds) => ds.some((u) => name in u));
  }

  // The parts of the look: "model" for one look, a scene's part names.
  get parts() {
    return this.data.kind === "scene" ? Object.keys(this.data.parts) : [ONE_PART];
  }

  // Lights in scene.json's form; the first is the key light. Used from the next frame on.
  setLights(lights) {
    this.lights = lights.map((l) => ({ ...l, vector: l.vector.slice() }));
  }

  // Time in frames of an animated tone texture (scene.json's "time" at export).
  setTime(t) {
    this.time = t;
  }

  // A material with a pass's render state for one draw of the plan.
  _material(pass, draw, shared, extra = {}) {
    const THREE = this.THREE;
    const st = pass.state;
    const m = new THREE.RawShaderMaterial({
      glslVersion: THREE.GLSL3,
      vertexShader: this.programs[draw.program].vert,
      fragmentShader: this.programs[draw.program].frag,
      uniforms: { ...shared, ...extra },
      side: st.cull === "back" ? THREE.FrontSide : st.cull === "front" ? THREE.BackSide : THREE.DoubleSide,
      depthTest: st.depth_test !== null,
      depthWrite: st.depth_write,
      colorWrite: st.color_write && pass.targets.length > 0,
    });
    m.depthFunc = st.depth_test === "lequal" ? THREE.LessEqualDepth : THREE.LessDepth;
    if (st.blend) {
      const f = {
        zero: THREE.ZeroFactor,
        one: THREE.OneFactor,
        src_alpha: THREE.SrcAlphaFactor,
        one_minus_src_alpha: THREE.OneMinusSrcAlphaFactor,
      };
      m.blending = THREE.CustomBlending;
      [m.blendSrc, m.blendDst, m.blendSrcAlpha, m.blendDstAlpha] = st.blend.map((n) => f[n]);
    } else m.blending = THREE.NoBlending;
    this.materials.push(m);
    return m;
  }

  // The colour pass's material of a mesh (after apply()).
  materialFor(mesh) {
    const [pi, di] = this.colorDraw[mesh.userData.tonekitPart];
    return mesh.userData.tonekitMaterials[pi][di];
  }

  _prepare(mesh) {
    const g = mesh.geometry;
    for (const [input, gltf] of Object.entries(this.data.attributes)) {
      const attr = g.getAttribute(GLTF_TO_THREE[gltf]);
      if (attr) g.setAttribute(input, attr);
    }
    if (!g.getAttribute("in_color")) {
      // no vertex colours: white, as tonekit multiplies with white
      const n = g.getAttribute("position").count;
      g.setAttribute("in_color", new this.THREE.BufferAttribute(new Float32Array(n * 4).fill(1), 4));
    }
  }

  // Per-mesh uniforms: the model matrix and its normal matrix, the material's colour, the
  // object's index.
  _perMesh(mesh, draw) {
    const THREE = this.THREE;
    const src = mesh.material || {};
    const out = {};
    for (const [name, u] of Object.entries(draw.uniforms)) {
      if (u.per_mesh === "model_matrix") out[name] = { value: new THREE.Matrix4() };
      else if (u.per_mesh === "normal_matrix") out[name] = { value: new THREE.Matrix3() };
      else if (u.per_mesh === "base_color") {
        const c = src.color ? src.color : new THREE.Color(1, 1, 1);
        out[name] = { value: new THREE.Vector4(c.r, c.g, c.b, src.opacity ?? 1) };
      } else if (u.per_mesh === "object_index") out[name] = { value: mesh.userData.tonekitObject };
    }
    for (const [name, res] of Object.entries(draw.textures))
      if (res === "material.base_texture") out[name] = { value: src.map || this.white };
    return out;
  }

  _track(mesh) {
    mesh.onBeforeRender = (renderer, scene, camera, geometry, material) => {
      const u = material.uniforms;
      if (u.u_model) u.u_model.value.copy(mesh.matrixWorld);
      if (u.u_normal_matrix) u.u_normal_matrix.value.getNormalMatrix(mesh.matrixWorld);
    };
  }

  // Whether a draw's geometry holds a mesh: every mesh of the look ("model"), the shadow
  // casters ("casters"), or a part's meshes.
  _draws(geometry, mesh) {
    if (geometry === "casters") return mesh.userData.tonekitCasts;
    if (geometry === ONE_PART) return true;
    return mesh.userData.tonekitPart === geometry;
  }

  // Put the look on every mesh under object (in traversal order, like tonekit's draw order).
  // A mesh's part is its node's extras (userData.tonekit.part, a scene's model.glb), else
  // `part` (a scene's part name for meshes of your own; default the only part).
  apply(object, { part = null } = {}) {
    const meshes = [];
    object.traverse((o) => {
      if (o.isMesh) meshes.push(o);
    });
    const known = this.parts;
    meshes.forEach((mesh, i) => {
      const tag = mesh.userData.tonekit ?? {};
      const own = tag.part ?? part ?? (known.length === 1 ? known[0] : null);
      if (!known.includes(own))
        throw new Error(`tonekit look: mesh ${mesh.name || i}: part ${own} is not one of ${known.join(", ")}`);
      mesh.userData.tonekitPart = own;
      mesh.userData.tonekitObject = tag.object ?? 0;
      mesh.userData.tonekitCasts = tag.casts_shadows ?? true;
      this._prepare(mesh);
      mesh.userData.tonekitMaterials = this.plan.passes.map((p, pi) =>
        p.draws.map((d, di) =>
          d.geometry === "fullscreen" || !this._draws(d.geometry, mesh)
            ? null
            : this._material(p, d, this.drawUniforms[pi][di], this._perMesh(mesh, d)),
        ),
      );
      mesh.material = this.materialFor(mesh);
      mesh.renderOrder = this.meshes.length + i; // draw order matters to alpha 'naive'
      mesh.frustumCulled = false; // a shadow caster out of the camera's view still casts
      this._track(mesh);
    });
    this.meshes.push(...meshes);
    return meshes.length;
  }

  // The world bounds ([min, max]) of meshes, as tonekit's: every vertex in world space
  // (recomputed when a mesh moves). Default every mesh the look is on; a part's name: its.
  // keep(mesh): only the meshes it accepts.
  bounds(part = null, keep = null) {
    const THREE = this.THREE;
    const box = new THREE.Box3();
    for (const mesh of this.meshes) {
      if (part !== null && mesh.userData.tonekitPart !== part) continue;
      if (keep !== null && !keep(mesh)) continue;
      mesh.updateWorldMatrix(true, false);
      const key = mesh.matrixWorld.elements.join(",") + mesh.geometry.uuid;
      if (mesh.userData.tonekitBoundsKey !== key) {
        mesh.userData.tonekitBounds = new THREE.Box3().setFromObject(mesh, true);
        mesh.userData.tonekitBoundsKey = key;
      }
      box.union(mesh.userData.tonekitBounds);
    }
    return [box.min.toArray(), box.max.toArray()];
  }

  // tonekit's automatic clip planes for camera looking at target over the look's meshes:
  // sets camera.near and camera.far (those not given in keep: {near, far}).
  fitClipPlanes(camera, target, keep = {}) {
    camera.updateMatrixWorld();
    const eye = camera.getWorldPosition(new this.THREE.Vector3()).toArray();
    const [near, far] = clipPlanes(eye, target, this.bounds());
    camera.near = keep.near ?? near;
    camera.far = keep.far ?? far;
    camera.updateProjectionMatrix();
  }

  // Once per renderer, before the first draw (render() calls it): a tonal art map's drawn
  // mip levels go to the GPU through the renderer's context.
  init(renderer) {
    if (this.initialised !== renderer)
      for (const tone of Object.values(this.tones)) if (tone.drawnMips) uploadDrawnMips(renderer, tone);
    this.initialised = renderer;
  }

  // The render target of a pass's colour and depth targets (null: the canvas, for the
  // plan's output). A pass with no colour target draws into its depth target alone (a
  // shadow map: a depth texture compared when sampled, its own size).
  _target(pass, size) {
    const THREE = this.THREE;
    if (pass.targets.length === 1 && pass.targets[0] === this.plan.output) return null;
    const key = pass.targets.length ? pass.targets.join("+") : `depth:${pass.depth}`;
    const depth = pass.depth ? this.plan.targets[pass.depth] : null;
    const own = depth && depth.kind === "shadow" && !pass.targets.length ? depth.size : null;
    const [w, h] = own ?? [size.x, size.y];
    let rt = this.renderTargets.get(key);
    if (rt && (rt.width !== w || rt.height !== h)) {
      rt.dispose();
      rt = null;
    }
    if (!rt) {
      if (own) {
        const map = new THREE.DepthTexture(w, h, THREE.UnsignedIntType);
        map.compareFunction = THREE.LessEqualCompare; // sampler2DShadow: compared, bilinear
        map.minFilter = map.magFilter = THREE.LinearFilter;
        rt = new THREE.WebGLRenderTarget(w, h, { depthBuffer: true, depthTexture: map, type: THREE.UnsignedByteType });
        this.where.set(pass.depth, [key, "depth"]);
      } else {
        const spec = this.plan.targets[pass.targets[0]];
        rt = new THREE.WebGLRenderTarget(w, h, {
          type: spec.samples > 1 ? THREE.HalfFloatType : THREE.FloatType,
          samples: spec.samples > 1 ? spec.samples : 0,
          count: pass.targets.length,
          depthBuffer: depth !== null,
          minFilter: THREE.NearestFilter,
          magFilter: THREE.NearestFilter,
        });
        pass.targets.forEach((t, i) => this.where.set(t, [key, i]));
      }
      this.renderTargets.set(key, rt);
    }
    return rt;
  }

  _texture(res) {
    if (res in this.tones) return this.tones[res];
    const [key, i] = this.where.get(res);
    const rt = this.renderTargets.get(key);
    return i === "depth" ? rt.depthTexture : rt.textures[i]; // three.js resolves multisampling
  }

  // Draw one frame: the plan's passes, the last into the canvas.
  render(renderer, scene, camera) {
    const THREE = this.THREE;
    this.init(renderer);
    const size = renderer.getDrawingBufferSize(new THREE.Vector2());
    const ctx = frameContext(THREE, camera, this.bounds(), this.lights, this.time, [size.x, size.y]);
    const objects = {};
    if (this.data.kind === "scene") {
      for (const part of this.parts) objects[part] = this.bounds(part);
      // the shadow views are fitted to what casts (all of it, if nothing does), as tonekit's
      objects.casters = this.meshes.some((m) => m.userData.tonekitCasts)
        ? this.bounds(null, (m) => m.userData.tonekitCasts)
        : this.bounds();
    }
    const results = evaluateRules(this.plan, ctx, objects);
    this.lastContext = ctx;
    this.lastResults = results;
    const oldColor = renderer.getClearColor(new THREE.Color());
    const oldAlpha = renderer.getClearAlpha();
    const oldTarget = renderer.getRenderTarget();
    const autoClear = renderer.autoClear;
    const visible = this.meshes.map((m) => m.visible);
    renderer.autoClear = false;
    // three.js premultiplies the clear colour itself when the canvas is premultiplied: give
    // it straight colour then.
    const gl = renderer.getContext();
    const premultiplied = gl.getContextAttributes().premultipliedAlpha;
    this.plan.passes.forEach((pass, pi) => {
      const rt = this._target(pass, size);
      const st = pass.state;
      if (rt) {
        const [x, y, w, h] = st.viewport ?? [0, 0, rt.width, rt.height];
        rt.viewport.set(x, y, w, h); // a point light's cube face: its tile of the map
      }
      renderer.setRenderTarget(rt);
      if (st.clear_color !== null || st.clear_depth !== null) {
        const [r, gr, b, a] = st.clear_color ?? [0, 0, 0, 0];
        const k = premultiplied ? (a > 0 ? 1 / a : 0) : 1;
        renderer.setClearColor(new THREE.Color().setRGB(r * k, gr * k, b * k, THREE.LinearSRGBColorSpace), a);
        renderer.clear(st.clear_color !== null && pass.targets.length > 0, st.clear_depth !== null, false);
        if (st.clear_color !== null)
          pass.targets.forEach((t, i) => {
            const own = this.plan.targets[t].clear; // a target with its own clear value
            if (own) gl.clearBufferfv(gl.COLOR, i, own);
          });
      }
      pass.draws.forEach((d, di) => {
        const u = this.drawUniforms[pi][di];
        for (const [name, src] of Object.entries(d.uniforms))
          if ("rule" in src) {
            const value = results[src.rule][src.output];
            u[name].value = uniformValue(THREE, src.type, "index" in src ? value[src.index] : value, d.defines);
          }
        for (const [name, res] of Object.entries(d.textures))
          if (res !== "material.base_texture") u[name].value = this._texture(res);
        if (d.geometry === "fullscreen") {
          renderer.render(this.fullscreen[pi][di], this.screenCamera);
          return;
        }
        this.meshes.forEach((mesh, i) => {
          const m = mesh.userData.tonekitMaterials[pi][di];
          mesh.visible = visible[i] && m !== null; // the draw's geometry only
          if (m) mesh.material = m;
        });
        renderer.render(scene, camera);
      });
    });
    this.meshes.forEach((mesh, i) => {
      mesh.visible = visible[i];
      mesh.material = this.materialFor(mesh);
    });
    renderer.setRenderTarget(oldTarget);
    renderer.autoClear = autoClear;
    renderer.setClearColor(oldColor, oldAlpha);
  }

  dispose() {
    for (const m of this.materials) m.dispose();
    this.triangle.dispose();
    for (const tone of Object.values(this.tones)) tone.dispose();
    this.white.dispose();
    for (const rt of this.renderTargets.values()) rt.dispose();
  }
}
