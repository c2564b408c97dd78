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

// Every rule call of a plan on a context: call id -> {uniform: value}.
export function evaluateRules(plan, ctx) {
  const out = {};
  for (const [key, call] of Object.entries(plan.rules)) {
    const rule = RULES[call.rule];
    if (!rule) throw new Error(`tonekit look: look.json's plan uses rule ${call.rule}, unknown here`);
    out[key] = rule(ctx, call.args);
  }
  return out;
}

// ------------------------------------------------------------------- three.js values
function uniformValue(THREE, type, value, maxLights) {
  if (type === "mat4") return new THREE.Matrix4().set(...value.flat());
  if (type === "mat3") return new THREE.Matrix3().set(...value.flat());
  if (type === "vec2") return new THREE.Vector2(...value);
  if (type === "vec3") return new THREE.Vector3(...value);
  if (type === "vec4") return new THREE.Vector4(...value);
  if (type.startsWith("vec4[")) {
    const out = value.map((v) => new THREE.Vector4(...v));
    while (out.length < maxLights) out.push(new THREE.Vector4());
    return out;
  }
  if (type.startsWith("float[")) {
    const out = value.slice();
    while (out.length < maxLights) out.push(0);
    return out;
  }
  return value;
}

// The light uniforms of a list of lights ({kind, vector, intensity}, world space; the
// first is the key light): the "lights" rule.
export function lightUniforms(lights) {
  return RULES.lights({ lights });
}

export async function loadLook(THREE, { baseUrl = new URL(".", import.meta.url).href } = {}) {
  const url = (p) => new URL(p, baseUrl).href;
  const data = await (await fetch(url("look.json"))).json();
  if (data.format !== 2) throw new Error(`tonekit look: look.json format ${data.format}, expected 2`);
  const programs = {};
  for (const name of Object.keys(data.plan.programs)) {
    const [vert, frag] = await Promise.all(
      ["vert", "frag"].map(async (stage) => {
        const r = await fetch(url(`glsl/es300/${name}.${stage}`));
        if (!r.ok) throw new Error(`tonekit look: cannot load glsl/es300/${name}.${stage} (${r.status})`);
        return stripVersion(await r.text());
      }),
    );
    programs[name] = { vert, frag };
  }
  const tone =
    data.tone.kind === "art_map" ? await loadArtMap(THREE, data.tone, url) : await loadTone(THREE, data.tone, url);
  return new TonekitLook(THREE, data, programs, tone);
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
export class TonekitLook {
  constructor(THREE, data, programs, tone) {
    this.THREE = THREE;
    this.data = data;
    this.plan = data.plan;
    this.programs = programs;
    this.tone = tone;
    this.lights = data.context.lights.map((l) => ({ ...l, vector: l.vector.slice() }));
    this.time = data.context.time;
    this.lastContext = null;
    this.maxLights = data.defines.MAX_LIGHTS ?? 1;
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
          if ("value" in u) out[name] = { value: uniformValue(THREE, u.type, u.value, this.maxLights) };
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
    this.colorPass = this.plan.passes.findIndex((p) => p.name === "color");
  }

  has(name) {
    return this.drawUniforms.some((ds) => ds.some((u) => name in u));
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
      colorWrite: st.color_write,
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
    return mesh.userData.tonekit[this.colorPass][0];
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

  // Per-mesh uniforms: the model matrix and its normal matrix, the material's colour.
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
      }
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

  // Put the look on every mesh under object (in traversal order, like tonekit's draw order).
  apply(object) {
    const meshes = [];
    object.traverse((o) => {
      if (o.isMesh) meshes.push(o);
    });
    meshes.forEach((mesh, i) => {
      this._prepare(mesh);
      mesh.userData.tonekit = this.plan.passes.map((p, pi) =>
        p.draws.map((d, di) =>
          d.geometry === "fullscreen" ? null : this._material(p, d, this.drawUniforms[pi][di], this._perMesh(mesh, d)),
        ),
      );
      mesh.material = this.materialFor(mesh);
      mesh.renderOrder = i; // draw order matters to alpha 'naive'
      this._track(mesh);
    });
    this.meshes.push(...meshes);
    return meshes.length;
  }

  // The world bounds ([min, max]) of the meshes the look is on, as tonekit's: every vertex
  // in world space (recomputed when a mesh moves).
  bounds() {
    const THREE = this.THREE;
    const box = new THREE.Box3();
    for (const mesh of this.meshes) {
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
    if (this.tone.drawnMips && this.initialised !== renderer) uploadDrawnMips(renderer, this.tone);
    this.initialised = renderer;
  }

  // The render target of a pass's colour targets (null: the canvas, for the plan's output).
  _target(pass, size) {
    const THREE = this.THREE;
    if (pass.targets.length === 1 && pass.targets[0] === this.plan.output) return null;
    const key = pass.targets.join("+");
    let rt = this.renderTargets.get(key);
    if (rt && (rt.width !== size.x || rt.height !== size.y)) {
      rt.dispose();
      rt = null;
    }
    if (!rt) {
      const spec = this.plan.targets[pass.targets[0]];
      const depth = pass.depth ? this.plan.targets[pass.depth] : null;
      rt = new THREE.WebGLRenderTarget(size.x, size.y, {
        type: spec.samples > 1 ? THREE.HalfFloatType : THREE.FloatType,
        samples: spec.samples > 1 ? spec.samples : 0,
        count: pass.targets.length,
        depthBuffer: depth !== null,
        minFilter: THREE.NearestFilter,
        magFilter: THREE.NearestFilter,
      });
      this.renderTargets.set(key, rt);
      pass.targets.forEach((t, i) => this.where.set(t, [key, i]));
    }
    return rt;
  }

  _texture(res) {
    if (res === "tone") return this.tone;
    const [key, i] = this.where.get(res);
    return this.renderTargets.get(key).textures[i]; // three.js resolves multisampling
  }

  // Draw one frame: the plan's passes, the last into the canvas.
  render(renderer, scene, camera) {
    const THREE = this.THREE;
    this.init(renderer);
    const size = renderer.getDrawingBufferSize(new THREE.Vector2());
    const ctx = frameContext(THREE, camera, this.bounds(), this.lights, this.time, [size.x, size.y]);
    const results = evaluateRules(this.plan, ctx);
    this.lastContext = ctx;
    this.lastResults = results;
    const oldColor = renderer.getClearColor(new THREE.Color());
    const oldAlpha = renderer.getClearAlpha();
    const oldTarget = renderer.getRenderTarget();
    const autoClear = renderer.autoClear;
    renderer.autoClear = false;
    // three.js premultiplies the clear colour itself when the canvas is premultiplied: give
    // it straight colour then.
    const premultiplied = renderer.getContext().getContextAttributes().premultipliedAlpha;
    this.plan.passes.forEach((pass, pi) => {
      const rt = this._target(pass, size);
      renderer.setRenderTarget(rt);
      const st = pass.state;
      if (st.clear_color !== null || st.clear_depth !== null) {
        const [r, gr, b, a] = st.clear_color ?? [0, 0, 0, 0];
        const k = premultiplied ? (a > 0 ? 1 / a : 0) : 1;
        renderer.setClearColor(new THREE.Color().setRGB(r * k, gr * k, b * k, THREE.LinearSRGBColorSpace), a);
        renderer.clear(true, st.clear_depth !== null, false);
      }
      pass.draws.forEach((d, di) => {
        const u = this.drawUniforms[pi][di];
        for (const [name, src] of Object.entries(d.uniforms))
          if ("rule" in src) u[name].value = uniformValue(THREE, src.type, results[src.rule][src.output], this.maxLights);
        for (const [name, res] of Object.entries(d.textures))
          if (res !== "material.base_texture") u[name].value = this._texture(res);
        if (d.geometry === "fullscreen") {
          renderer.render(this.fullscreen[pi][di], this.screenCamera);
          return;
        }
        for (const mesh of this.meshes) mesh.material = mesh.userData.tonekit[pi][di];
        renderer.render(scene, camera);
      });
    });
    for (const mesh of this.meshes) mesh.material = this.materialFor(mesh);
    renderer.setRenderTarget(oldTarget);
    renderer.autoClear = autoClear;
    renderer.setClearColor(oldColor, oldAlpha);
  }

  dispose() {
    for (const m of this.materials) m.dispose();
    this.triangle.dispose();
    this.tone.dispose();
    this.white.dispose();
    for (const rt of this.renderTargets.values()) rt.dispose();
  }
}
