// tonekit X-Toon look for three.js, written by `tonekit export --target threejs`.
//
// The materials run the exported GLSL ES 3.00 program (glsl/es300/look.vert|frag) as a
// THREE.RawShaderMaterial (GLSL 3): the same shader files as tonekit's renderer, so the
// same formulas. Every uniform's value and meaning is in look.json; camera and model
// uniforms are updated before each draw, lights by setLights() and time by setTime().
//
//   import * as THREE from "three";
//   import { loadLook } from "./look.js";
//   const look = await loadLook(THREE);          // reads look.json, the shaders, tone.png
//   look.apply(gltf.scene);                      // X-Toon materials on every mesh
//   look.render(renderer, scene, camera);        // linear target, then the sRGB output pass
//
// The look writes premultiplied linear colour; render() draws it into a half-float,
// multisampled target cleared to the background and then runs the output pass (straight
// sRGB) into the canvas, as tonekit does. In an EffectComposer pipeline use
// materialFor(mesh) and an output pass of your own.

const GLTF_TO_THREE = {
  POSITION: "position",
  NORMAL: "normal",
  TEXCOORD_0: "uv",
  COLOR_0: "color",
  _SMOOTH_NORMAL: "_smooth_normal",
};

// Uniforms each mesh has its own value of (set in materialFor and before each draw).
const PER_MESH = new Set(["u_model", "u_normal_matrix", "u_base_color", "u_base_texture"]);

function stripVersion(src) {
  // three.js writes "#version 300 es" itself for glslVersion GLSL3.
  return src.replace(/^#version[^\n]*\n/, "");
}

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
// first is the key light), as renderer/uniforms.py computes them.
export function lightUniforms(lights) {
  const vec4 = (l) => [...l.vector, l.kind === "point" ? 1 : 0];
  const dirs = lights.filter((l) => l.kind === "directional");
  const sumOf = (ls) =>
    ls.reduce((s, l) => s.map((c, i) => c + l.intensity * l.vector[i]), [0, 0, 0]);
  // X^2-Toon Eq. 2 in O(1): Dir = normalize(S - n P); a directional light outweighs
  // every point light, so with any, S sums the directional ones and n = 0.
  const ldSum = dirs.length ? sumOf(dirs) : sumOf(lights);
  const ldCount = dirs.length ? 0 : lights.reduce((s, l) => s + l.intensity, 0);
  return {
    u_key_light: vec4(lights[0]),
    u_light_count: lights.length,
    u_lights: lights.map(vec4),
    u_light_weights: lights.map((l) => l.intensity),
    u_ld_sum: ldSum,
    u_ld_count: ldCount,
  };
}

// Layered alpha's (z_near, 1 / (z_far - z_near)): the view depths of the model bounds'
// corners along the camera's look-at vector, as renderer/uniforms.py computes them.
export function oitDepth(bounds, eye, forward) {
  let z0 = Infinity;
  let z1 = -Infinity;
  for (const x of [bounds[0][0], bounds[1][0]])
    for (const y of [bounds[0][1], bounds[1][1]])
      for (const z of [bounds[0][2], bounds[1][2]]) {
        const d = (x - eye[0]) * forward[0] + (y - eye[1]) * forward[1] + (z - eye[2]) * forward[2];
        z0 = Math.min(z0, d);
        z1 = Math.max(z1, d);
      }
  return [z0, 1 / Math.max(z1 - z0, 1e-9)];
}

export async function loadLook(THREE, { baseUrl = new URL(".", import.meta.url).href } = {}) {
  const url = (p) => new URL(p, baseUrl).href;
  const data = await (await fetch(url("look.json"))).json();
  const names = ["look.vert", "look.frag", "output.vert", "output.frag"];
  if (data.passes.aov) names.push("aov.vert", "aov.frag"); // the outline's AOV pass
  const sources = await Promise.all(
    names.map(async (n) => {
      const r = await fetch(url(`glsl/es300/${n}`));
      if (!r.ok) throw new Error(`tonekit look: cannot load glsl/es300/${n} (${r.status})`);
      return stripVersion(await r.text());
    }),
  );
  const tone =
    data.tone.kind === "art_map" ? await loadArtMap(THREE, data.tone, url) : await loadTone(THREE, data.tone, url);
  return new TonekitLook(THREE, data, sources, tone);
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

export class TonekitLook {
  constructor(THREE, data, [vert, frag, outVert, outFrag, aovVert, aovFrag], tone) {
    this.THREE = THREE;
    this.data = data;
    this.vert = vert;
    this.frag = frag;
    this.aov = aovVert ? { vert: aovVert, frag: aovFrag } : null;
    this.aovTarget = null;
    this.tone = tone;
    this.maxLights = data.defines.MAX_LIGHTS ?? 1;
    this.uniforms = {}; // shared by every material; per-mesh ones are added in materialFor
    for (const [name, u] of Object.entries(data.uniforms)) {
      if (name === "u_tone") this.uniforms[name] = { value: tone };
      else if (!PER_MESH.has(name))
        this.uniforms[name] = { value: uniformValue(THREE, u.type, u.value, this.maxLights) };
    }
    this.white = new THREE.DataTexture(new Uint8Array([255, 255, 255, 255]), 1, 1);
    this.white.needsUpdate = true;
    this.materials = [];
    this.target = null;
    const tri = new THREE.BufferGeometry();
    tri.setAttribute("position", new THREE.BufferAttribute(new Float32Array(9), 3));
    // The output pass's uniforms: its textures, set in render(), and the outline's values.
    const outputUniforms = {};
    for (const [name, u] of Object.entries(data.output.uniforms)) {
      outputUniforms[name] = {
        value: u.type === "sampler" ? null : uniformValue(THREE, u.type, u.value, 0),
      };
    }
    this.output = new THREE.Mesh(
      tri,
      new THREE.RawShaderMaterial({
        glslVersion: THREE.GLSL3,
        vertexShader: outVert,
        fragmentShader: outFrag,
        uniforms: outputUniforms,
        depthTest: false,
        depthWrite: false,
        blending: THREE.NoBlending,
      }),
    );
    this.output.frustumCulled = false;
    this.outputScene = new THREE.Scene();
    this.outputScene.add(this.output);
    this.outputCamera = new THREE.OrthographicCamera();
  }

  has(name) {
    return name in this.uniforms;
  }

  // Lights in scene.json's form; the first is the key light.
  setLights(lights) {
    for (const [name, value] of Object.entries(lightUniforms(lights))) {
      if (!this.has(name)) continue;
      const type = this.data.uniforms[name].type;
      this.uniforms[name].value = uniformValue(this.THREE, type, value, this.maxLights);
    }
  }

  // Time in frames of an animated tone texture (scene.json's "time" at export).
  setTime(t) {
    if (!this.has("u_tone_frames")) return;
    const F = this.data.tone.frames;
    const f0 = Math.floor(t);
    const m = (k) => ((k % F) + F) % F;
    this.uniforms.u_tone_frames.value.set(m(f0), m(f0 + 1), t - f0);
  }

  // The X-Toon material for one mesh (its glTF material gives the base colour and map);
  // aov: the outline's AOV pass material instead.
  materialFor(mesh, { depthOnly = false, aov = false } = {}) {
    const THREE = this.THREE;
    const src = mesh.material || {};
    const color = src.color ? src.color : new THREE.Color(1, 1, 1);
    const uniforms = {
      ...this.uniforms,
      u_model: { value: new THREE.Matrix4() },
      u_normal_matrix: { value: new THREE.Matrix3() },
    };
    if ("u_base_color" in this.data.uniforms) {
      uniforms.u_base_color = {
        value: new THREE.Vector4(color.r, color.g, color.b, src.opacity ?? 1),
      };
      uniforms.u_base_texture = { value: src.map || this.white };
    }
    const alpha = this.data.passes.alpha;
    const m = new THREE.RawShaderMaterial({
      glslVersion: THREE.GLSL3,
      vertexShader: aov ? this.aov.vert : this.vert,
      fragmentShader: aov ? this.aov.frag : this.frag,
      uniforms,
      side: THREE.DoubleSide,
      depthTest: true,
    });
    m.depthFunc = THREE.LessDepth;
    if (alpha === "layered" && !aov) {
      // weighted blended OIT: accumulation adds up, revealage multiplies; no depth test
      m.blending = THREE.CustomBlending;
      m.blendSrc = m.blendDst = THREE.OneFactor;
      m.blendSrcAlpha = THREE.ZeroFactor;
      m.blendDstAlpha = THREE.OneMinusSrcAlphaFactor;
      m.depthTest = m.depthWrite = false;
    } else if (aov) {
      m.blending = THREE.NoBlending; // exact values in every target
      m.depthWrite = true;
    } else if (depthOnly) {
      m.colorWrite = false;
      m.depthWrite = true;
    } else if (alpha === "opaque") {
      m.blending = THREE.NoBlending;
      m.depthWrite = true;
    } else {
      // premultiplied "over", as tonekit's colour pass blends
      m.blending = THREE.CustomBlending;
      m.blendSrc = m.blendSrcAlpha = THREE.OneFactor;
      m.blendDst = m.blendDstAlpha = THREE.OneMinusSrcAlphaFactor;
      m.depthWrite = alpha === "naive";
      if (alpha === "front") m.depthFunc = THREE.LessEqualDepth;
    }
    this.materials.push(m);
    return m;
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

  _track(mesh) {
    // model matrix and its normal matrix from the mesh, camera uniforms from the camera
    mesh.onBeforeRender = (renderer, scene, camera, geometry, material) => {
      const u = material.uniforms;
      u.u_model.value.copy(mesh.matrixWorld);
      u.u_normal_matrix.value.getNormalMatrix(mesh.matrixWorld);
      if (u.u_view_proj)
        u.u_view_proj.value.multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
      if (u.u_view) u.u_view.value.copy(camera.matrixWorldInverse);
      if (u.u_oit_depth) {
        const eye = camera.getWorldPosition(new this.THREE.Vector3()).toArray();
        const fwd = camera.getWorldDirection(new this.THREE.Vector3()).toArray();
        u.u_oit_depth.value.fromArray(oitDepth(this.data.bounds, eye, fwd));
      }
      if (u.u_eye) camera.getWorldPosition(u.u_eye.value);
      if (u.u_forward) camera.getWorldDirection(u.u_forward.value);
    };
  }

  // Put the look on every mesh under object (in traversal order, like tonekit's draw order).
  apply(object) {
    const meshes = [];
    object.traverse((o) => {
      if (o.isMesh) meshes.push(o);
    });
    const n = meshes.length;
    this.meshes = meshes;
    meshes.forEach((mesh, i) => {
      this._prepare(mesh);
      if (this.aov) mesh.userData.tonekitAov = this.materialFor(mesh, { aov: true });
      const colour = this.materialFor(mesh);
      if (this.data.passes.depth_prepass) {
        // alpha front: a depth-only copy of every mesh first, then the colours at that depth
        const depth = new this.THREE.Mesh(mesh.geometry, this.materialFor(mesh, { depthOnly: true }));
        depth.renderOrder = i;
        depth.frustumCulled = mesh.frustumCulled = false;
        this._track(depth);
        mesh.add(depth);
        mesh.userData.tonekitDepth = depth;
      }
      mesh.material = colour;
      mesh.renderOrder = n + i;
      this._track(mesh);
    });
    return meshes.length;
  }

  // Once per renderer, before the first draw (render() calls it): a tonal art map's drawn
  // mip levels go to the GPU through the renderer's context.
  init(renderer) {
    if (this.tone.drawnMips && this.initialised !== renderer) uploadDrawnMips(renderer, this.tone);
    this.initialised = renderer;
  }

  // Draw one frame: the look into a linear target, then the output pass into the canvas.
  render(renderer, scene, camera) {
    const THREE = this.THREE;
    this.init(renderer);
    const size = renderer.getDrawingBufferSize(new THREE.Vector2());
    const samples = this.data.passes.samples > 1 ? this.data.passes.samples : 0;
    const layered = this.data.passes.layered;
    if (!this.target || this.target.width !== size.x || this.target.height !== size.y) {
      if (this.target) this.target.dispose();
      this.target = new THREE.WebGLRenderTarget(size.x, size.y, {
        type: THREE.HalfFloatType,
        samples,
        count: layered ? 2 : 1, // layered: OIT accumulation + weight
        depthBuffer: !layered,
      });
    }
    // The background, premultiplied linear; three.js premultiplies the clear colour
    // itself when the canvas is premultiplied, so give it straight colour then.
    const [r, g, b, a] = layered ? [0, 0, 0, 1] : this.data.passes.clear; // OIT: revealage 1
    const premultiplied = renderer.getContext().getContextAttributes().premultipliedAlpha;
    const k = premultiplied ? (a > 0 ? 1 / a : 0) : 1;
    const clear = new THREE.Color();
    const oldColor = renderer.getClearColor(new THREE.Color());
    const oldAlpha = renderer.getClearAlpha();
    if (this.aov) this._renderAov(renderer, scene, camera, size);
    renderer.setRenderTarget(this.target); // first: the clear colour is set for the target
    clear.setRGB(r * k, g * k, b * k, THREE.LinearSRGBColorSpace);
    renderer.setClearColor(clear, a);
    renderer.clear(true, true, false);
    const autoClear = renderer.autoClear;
    renderer.autoClear = false;
    renderer.render(scene, camera);
    renderer.setRenderTarget(null);
    const ou = this.output.material.uniforms;
    ou.u_color.value = this.target.textures[0];
    if (layered) ou.u_oit_weight.value = this.target.textures[1];
    if (this.aov) {
      ou.u_aov_a.value = this.aovTarget.textures[0];
      ou.u_aov_b.value = this.aovTarget.textures[1];
    }
    renderer.render(this.outputScene, this.outputCamera);
    renderer.autoClear = autoClear;
    renderer.setClearColor(oldColor, oldAlpha);
  }

  // The outline's AOV pass: every mesh with its AOV material (the depth pre-pass copies
  // hidden) into three single-sample float targets cleared to 0.
  _renderAov(renderer, scene, camera, size) {
    const THREE = this.THREE;
    if (!this.aovTarget || this.aovTarget.width !== size.x || this.aovTarget.height !== size.y) {
      if (this.aovTarget) this.aovTarget.dispose();
      this.aovTarget = new THREE.WebGLRenderTarget(size.x, size.y, {
        count: 3,
        type: THREE.FloatType,
        minFilter: THREE.NearestFilter,
        magFilter: THREE.NearestFilter,
        depthBuffer: true,
      });
    }
    const swapped = this.meshes.map((mesh) => {
      const colour = mesh.material;
      mesh.material = mesh.userData.tonekitAov;
      if (mesh.userData.tonekitDepth) mesh.userData.tonekitDepth.visible = false;
      return [mesh, colour];
    });
    renderer.setRenderTarget(this.aovTarget);
    renderer.setClearColor(new THREE.Color(0, 0, 0), 0);
    renderer.clear(true, true, false);
    const autoClear = renderer.autoClear;
    renderer.autoClear = false;
    renderer.render(scene, camera);
    renderer.autoClear = autoClear;
    for (const [mesh, colour] of swapped) {
      mesh.material = colour;
      if (mesh.userData.tonekitDepth) mesh.userData.tonekitDepth.visible = true;
    }
  }

  dispose() {
    for (const m of this.materials) m.dispose();
    this.output.material.dispose();
    this.output.geometry.dispose();
    this.tone.dispose();
    this.white.dispose();
    if (this.target) this.target.dispose();
    if (this.aovTarget) this.aovTarget.dispose();
  }
}
