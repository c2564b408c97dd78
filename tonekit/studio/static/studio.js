// tonekit studio: the page. Every control is built from the server's tables (the generator
// registry's schema, the Look table); every value is checked by tonekit on the server, which
// names the field at fault, shown beside it. No build step: a plain ES module.

const $ = (sel) => document.querySelector(sel);
const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k === "text") e.textContent = v;
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children) if (c !== null && c !== undefined) e.append(c);
  return e;
};

// One channel per view and page: the server keeps only the newest waiting request of each.
const SESSION = Math.random().toString(36).slice(2, 10);
const MAX_VIEW_SIDE = 1024;

const S = {
  generators: [],
  byName: {},
  look: null, // the Look table: {fields, outline, sources}
  presets: [],
  models: null,
  state: null, // what the server turns into a preset (see lookBody)
  fieldRows: new Map(), // request field name -> its form row (for errors)
};

// ------------------------------------------------------------------ requests
async function getJSON(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: ${r.status}`);
  return r.json();
}

function post(url, body, channel) {
  const headers = { "Content-Type": "application/json" };
  if (channel) headers["X-Tonekit-Channel"] = `${channel}-${SESSION}`;
  return fetch(url, { method: "POST", headers, body: JSON.stringify(body) });
}

// Latest-wins work: at most one request of a kind in flight; edits made meanwhile are
// sent once it returns (the newest state), so a dragged slider never queues requests.
class Latest {
  constructor(fn, { delay = 0 } = {}) {
    this.fn = fn;
    this.delay = delay;
    this.busy = false;
    this.dirty = false;
    this.timer = null;
  }
  request() {
    if (this.delay) {
      clearTimeout(this.timer);
      this.timer = setTimeout(() => {
        this.timer = null;
        this.kick();
      }, this.delay);
    } else {
      this.kick();
    }
  }
  // Work asked for and not done yet (waiting for its delay, running, or to run again).
  get pending() {
    return this.busy || this.dirty || this.timer !== null;
  }
  kick() {
    if (this.busy) {
      this.dirty = true;
      return;
    }
    this.run();
  }
  async run() {
    this.busy = true;
    this.dirty = false;
    try {
      await this.fn();
    } catch (err) {
      status(String(err), "error");
    } finally {
      this.busy = false;
      if (this.dirty) this.run();
    }
  }
}

function status(text, kind = "") {
  const s = $("#status");
  s.textContent = text;
  s.className = `status ${kind}`;
  s.title = text;
}

// What the server dropped while doing the work (a model texture outside the workspace, a
// missing one): the JSON answer's "warnings", or the X-Tonekit-Warnings header of a PNG or zip.
function serverWarnings(list) {
  if (list && list.length) status(`⚠ ${list.join(" · ")}`, "error");
}

function headerWarnings(r) {
  const text = r.headers.get("X-Tonekit-Warnings");
  if (text) serverWarnings(JSON.parse(text));
}

// An API refusal {error, param}: shown beside the field it names, and in the status bar.
// A scene request names an object's look field `looks.NAME.FIELD`: the Look panel shows the
// picked object's, where that field is `look.FIELD`.
async function refusal(r) {
  let data;
  try {
    data = await r.json();
  } catch {
    data = { error: `${r.status} ${r.statusText}`, param: null };
  }
  const mine = S.scene && `looks.${S.scene.current}.`;
  const field = mine && data.param?.startsWith(mine) ? `look.${data.param.slice(mine.length)}` : data.param;
  const row = field && S.fieldRows.get(field);
  if (row) {
    row.classList.add("has-error");
    let msg = row.querySelector(".error");
    if (!msg) row.append((msg = el("div", { class: "error" })));
    msg.textContent = data.error;
  }
  status(data.error, "error");
  return data;
}

function clearErrors(prefix) {
  for (const [name, row] of S.fieldRows) {
    if (!name.startsWith(prefix)) continue;
    row.querySelector(".error")?.remove();
  }
}

// ------------------------------------------------------------------- numbers
const fmt = (v) => {
  if (typeof v !== "number") return String(v);
  if (Number.isInteger(v)) return String(v);
  const a = Math.abs(v);
  return a >= 100 ? v.toFixed(1) : a >= 1 ? v.toFixed(3).replace(/0+$/, "").replace(/\.$/, "") : v.toPrecision(3);
};
const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));

// A slider over [low, high]: logarithmic when the range spans two decades from a positive
// low (noise scale 0.5..1024), so the small values a user wants are not one pixel wide;
// an integer with at most 1000 values keeps one position a value (arrow keys step by 1).
function sliderScale(low, high, integer) {
  const fine = integer && high - low <= 1000;
  const log = !fine && low > 0 && high / low >= 100;
  const steps = fine ? high - low : 1000;
  const toPos = (v) => (log ? (Math.log(v / low) / Math.log(high / low)) * steps : ((v - low) / (high - low)) * steps);
  const toVal = (p) => {
    let v = log ? low * Math.pow(high / low, p / steps) : low + ((high - low) * p) / steps;
    if (integer) v = Math.round(v);
    else v = Number(v.toPrecision(4));
    return clamp(v, low, high);
  };
  return { steps, toPos, toVal };
}

function numberControl({ value, low, high, integer, lowOpen, onChange }) {
  const box = el("div", { class: "control" });
  const num = el("input", { type: "number", step: integer ? 1 : "any" });
  if (low !== null && low !== undefined) num.min = low;
  if (high !== null && high !== undefined) num.max = high;
  num.value = value;
  let slider = null;
  if (low !== null && low !== undefined && high !== null && high !== undefined && isFinite(high)) {
    const lo = lowOpen && !integer ? low + (high - low) / 1000 : low;
    const sc = sliderScale(lo, high, integer);
    slider = el("input", { type: "range", min: 0, max: sc.steps, step: 1 });
    slider.value = sc.toPos(clamp(value, lo, high));
    slider.addEventListener("input", () => {
      const v = sc.toVal(Number(slider.value));
      num.value = v;
      onChange(v);
    });
    num.addEventListener("change", () => {
      const v = Number(num.value);
      if (num.value !== "" && isFinite(v)) slider.value = sc.toPos(clamp(v, lo, high));
    });
    box.append(slider);
  }
  num.addEventListener("change", () => {
    const v = Number(num.value);
    if (num.value === "" || !isFinite(v)) return;
    onChange(integer ? Math.round(v) : v);
  });
  box.append(num);
  return { box, num, slider, set(v) { num.value = v; if (slider) num.dispatchEvent(new Event("change")); } };
}

const toHex = (rgb) => "#" + rgb.slice(0, 3).map((c) => Math.round(clamp(c, 0, 1) * 255).toString(16).padStart(2, "0")).join("");
const fromHex = (hex) => [1, 3, 5].map((i) => Number((parseInt(hex.slice(i, i + 2), 16) / 255).toFixed(4)));

function colorControl({ value, alpha, onChange }) {
  const box = el("div", { class: "control" });
  const rgba = [...value];
  if (alpha && rgba.length === 3) rgba.push(1);
  const pick = el("input", { type: "color", value: toHex(rgba) });
  const show = () => toHex(rgba) + (alpha ? ` α ${fmt(rgba[3])}` : "");
  const text = el("span", { class: "muted", text: show(), title: rgba.map(fmt).join(", ") });
  const emit = () => {
    text.textContent = show();
    text.title = rgba.map(fmt).join(", ");
    onChange(alpha ? [...rgba] : rgba.slice(0, 3));
  };
  pick.addEventListener("input", () => {
    rgba.splice(0, 3, ...fromHex(pick.value));
    emit();
  });
  box.append(pick);
  if (alpha) {
    const a = el("input", { type: "range", min: 0, max: 100, step: 1, value: Math.round(rgba[3] * 100), title: "alpha" });
    a.addEventListener("input", () => {
      rgba[3] = Number(a.value) / 100;
      emit();
    });
    box.append(a);
  }
  box.append(text);
  return box;
}

// ------------------------------------------------------ one widget per kind
// Every control of the page is built from a parameter descriptor as the server sends it
// (tonekit.core.params.Param.to_json: kind, default, low/high/low_open, choices/choice_names,
// alpha, items, auto, range, doc). WIDGETS has one builder per kind; `onChange(v)` gets the
// value in data form (null: automatic, "none": no choice).
const shownRange = (p) => (["int", "float", "floats", "ints"].includes(p.kind) ? p.range : "");
const choiceName = (v) => (v === null || v === undefined ? "none" : String(v));

function numberWidget(p, value, onChange) {
  const auto = p.default === null; // automatic unless a value is given
  const isAuto = value === undefined || value === null || value === "auto";
  const start = isAuto ? (p.default ?? (p.low ?? 0) + (p.high !== null ? (p.high - (p.low ?? 0)) / 2 : 1)) : value;
  const nc = numberControl({ value: start, low: p.low, high: p.high, integer: p.kind === "int", lowOpen: p.low_open, onChange });
  if (!auto) return nc.box;
  const cb = el("input", { type: "checkbox" });
  cb.checked = isAuto;
  const sync = () => {
    nc.num.disabled = cb.checked;
    if (nc.slider) nc.slider.disabled = cb.checked;
  };
  cb.addEventListener("change", () => {
    sync();
    onChange(cb.checked ? null : Number(nc.num.value));
  });
  sync();
  nc.box.append(el("label", { class: "auto", title: p.auto || "automatic" }, cb, "auto"));
  return nc.box;
}

function listWidget(p, value, onChange) {
  const t = el("input", { type: "text", value: (value ?? p.default ?? []).join(", "), title: p.expected });
  t.addEventListener("change", () => onChange(t.value.split(",").filter((s) => s.trim()).map(Number)));
  return el("div", { class: "control" }, t);
}

const WIDGETS = {
  bool: (p, value, onChange) => {
    const cb = el("input", { type: "checkbox" });
    cb.checked = !!(value ?? p.default);
    cb.addEventListener("change", () => onChange(cb.checked));
    return el("div", { class: "control" }, cb, el("span", { class: "muted", text: "on" }));
  },
  int: numberWidget,
  float: numberWidget,
  choice: (p, value, onChange) => {
    const sel = el("select");
    p.choice_names.forEach((n) => sel.append(el("option", { value: n, text: n })));
    sel.value = choiceName(value === undefined ? p.default : value);
    sel.addEventListener("change", () => {
      const v = p.choices[sel.selectedIndex];
      onChange(v === null ? "none" : v);
    });
    return el("div", { class: "control" }, sel);
  },
  color: (p, value, onChange) => colorControl({ value: value ?? p.default, alpha: p.alpha, onChange }),
  floats: listWidget,
  ints: listWidget,
  str: (p, value, onChange) => {
    const t = el("input", { type: "text", value: value ?? p.default ?? "" });
    t.addEventListener("change", () => onChange(t.value));
    return el("div", { class: "control" }, t);
  },
};

function widget(p, value, onChange) {
  const make = WIDGETS[p.kind];
  if (!make) throw new Error(`${p.name}: no widget for kind ${p.kind}`);
  return make(p, value, onChange);
}

// A form row of one parameter: name, range, the kind's widget, the doc. `names` are the
// request fields the server names in its refusals (texture.params.levels, look.alpha).
function paramRow(p, { names, value, onChange, onReset = null, sub = false, label = p.name }) {
  const row = el("div", { class: sub ? "field sub" : "field", "data-param": p.name, title: p.describe });
  const range = el("span", { class: "range", text: `${shownRange(p)} ` });
  if (onReset) {
    const reset = el("button", { class: "reset", title: `reset to the default ${JSON.stringify(p.default)}`, text: "↺" });
    reset.addEventListener("click", onReset);
    range.append(reset);
  }
  const set = (v) => {
    row.querySelector(".error")?.remove();
    onChange(v);
  };
  row.append(el("span", { class: "name", text: label }), range, widget(p, value, set), el("div", { class: "help", text: p.doc }));
  for (const n of names) S.fieldRows.set(n, row);
  return row;
}

// ---------------------------------------------------------- the texture form
const gen = () => S.byName[S.state.texture.generator];
const tamMode = () => S.state.look.pattern_space && S.state.look.pattern_space !== "tone" && gen()?.tam;
const schema = () => (tamMode() ? gen().tam.params : gen().params);
// The TAM's own arguments (levels, detail_rows), the same for every generator with a TAM:
// their descriptors, from the registry.
const tamArg = (name) => S.generators.find((g) => g.tam).tam.args.find((a) => a.name === name);

function renderTextureForm() {
  const t = S.state.texture;
  const box = $("#params");
  box.replaceChildren();
  for (const [k] of S.fieldRows) if (!k.startsWith("look.")) S.fieldRows.delete(k);
  if (t.file) {
    box.append(el("p", { class: "doc", text: `This preset reads its texture from ${t.file}; pick a generator to author one.` }));
    return;
  }
  const g = gen();
  $("#generator").value = g.name;
  $("#generator-summary").textContent = g.summary + (g.tam ? ` · TAM: ${g.tam.summary}` : "");
  $("#seed").value = t.seed ?? 0;
  $("#width").value = t.size[0];
  $("#height").value = t.size[1];
  renderTamRow();
  $("#params-title").textContent = tamMode() ? "TAM parameters" : "Parameters";
  const tam = $('[data-download="tam_tiff"]');
  tam.disabled = !g.tam;
  tam.title = g.tam ? "" : `${g.name} makes no tonal art map`;
  const space = S.state.look.pattern_space ?? "tone";
  if (space !== "tone" && !g.tam) {
    const with_ = S.generators.filter((x) => x.tam).map((x) => x.name).join(", ");
    box.append(el("p", { class: "warning", text: `pattern space ${space} samples a tonal art map: pick a generator that makes one (${with_})` }));
  }
  for (const p of schema()) {
    const row = paramRow(p, {
      names: [`texture.params.${p.name}`, p.name],
      value: t.params[p.name],
      onChange: (v) => {
        t.params[p.name] = v;
        textureEdited();
      },
      onReset: () => {
        delete t.params[p.name];
        textureEdited();
        renderTextureForm();
      },
    });
    box.append(row);
  }
  S.fieldRows.set("size", $("#width").parentElement);
  S.fieldRows.set("texture.size", $("#width").parentElement);
  S.fieldRows.set("seed", $("#seed").parentElement);
}

// The art map's levels and detail rows (a look in a pattern space samples a TAM).
function renderTamRow() {
  const t = S.state.texture;
  const row = $("#tam-row");
  row.hidden = !tamMode();
  row.replaceChildren();
  if (!tamMode()) return;
  const arg = (name, key, redraw) =>
    paramRow(tamArg(name), {
      names: [key, `texture.${key}`],
      label: key,
      value: t[key] ?? tamArg(name).default,
      onChange: (v) => {
        t[key] = v;
        redraw();
      },
    });
  row.append(arg("levels", "tam_levels", textureEdited), arg("detail_rows", "detail_rows", () => viewJob.request()));
}

function textureEdited() {
  textureJob.request();
  viewJob.request();
}

// The parameters a schema accepts, keeping the values of the ones it shares with the old.
function keepParams(params, accepted) {
  const names = new Set(accepted.map((p) => p.name));
  return Object.fromEntries(Object.entries(params).filter(([k]) => names.has(k)));
}

// ------------------------------------------------------------- the preview
function textureBody() {
  const t = S.state.texture;
  const body = { generator: t.generator, params: t.params, size: t.size, seed: t.seed ?? 0 };
  if (tamMode()) body.tam_levels = t.tam_levels ?? tamArg("levels").default;
  return body;
}

let textureUrl = null;
const textureJob = new Latest(async () => {
  if (S.state.texture.file) return;
  const body = textureBody();
  const t0 = performance.now();
  const r = await post("/api/texture", body, "texture");
  if (r.status === 409) return; // superseded: a newer edit is on its way
  if (!r.ok) return refusal(r);
  const blob = await r.blob();
  const url = URL.createObjectURL(blob);
  const img = $("#texture-img");
  await new Promise((ok) => {
    img.onload = ok;
    img.onerror = ok;
    img.src = url;
  });
  if (textureUrl) URL.revokeObjectURL(textureUrl);
  textureUrl = url;
  const ms = (performance.now() - t0).toFixed(0);
  const server = r.headers.get("X-Tonekit-Server-Ms");
  const [w, h] = body.size;
  const what = body.tam_levels ? `${body.tam_levels} TAM levels of ${w}×${h}` : `${w}×${h}`;
  $("#preview-info").textContent = `${body.generator} · ${what} · seed ${body.seed} · ${ms} ms (server ${server} ms)`;
  drawAxes(body);
  clearErrors("texture.");
  clearErrors("");
  status("");
  reportJob.request();
});

// The preview as large as the card allows (pixels stay square and crisp), axes around it.
function fitPreview() {
  const img = $("#texture-img");
  if (!img.naturalWidth) return;
  const room = $("#axes").clientWidth - 60;
  const k = Math.min(room / img.naturalWidth, 230 / img.naturalHeight);
  img.style.width = `${Math.max(1, Math.floor(img.naturalWidth * k))}px`;
}

function drawAxes(body) {
  fitPreview();
  const xt = $("#x-ticks");
  const yt = $("#y-ticks");
  xt.replaceChildren();
  yt.replaceChildren();
  if (body.tam_levels) {
    const L = body.tam_levels;
    for (let i = 0; i < L; i++) {
      const k = L - 1 - i; // darkest level (x = 0) on the left, level 0 (lightest) on the right
      xt.append(el("span", { class: "tick", style: `left:${((i + 0.5) / L) * 100}%`, text: `L${k}` }));
    }
    $("#x-label").textContent = "x — tone: TAM levels, darkest (x = 0) → lightest (L0, x = 1)";
    $(".y-label").textContent = "pattern (tiles)";
    return;
  }
  for (const x of [0, 0.25, 0.5, 0.75, 1]) xt.append(el("span", { class: "tick", style: `left:${x * 100}%`, text: String(x) }));
  for (const d of [1, 0.75, 0.5, 0.25, 0]) yt.append(el("span", { class: "tick", style: `top:${(1 - d) * 100}%`, text: String(d) }));
  $("#x-label").textContent = "x — tone (0 unlit → 1 lit)";
  $(".y-label").textContent = "D — detail (1 full → 0 coarse)";
}

// ------------------------------------------------------------------------ QA
const reportJob = new Latest(async () => {
  const r = await post("/api/texture/report", textureBody(), "report");
  if (r.status === 409) return;
  if (!r.ok) return refusal(r);
  const q = await r.json();
  const warn = $("#qa-warnings");
  warn.replaceChildren(...q.warnings.map((w) => el("div", { class: "warning", text: `⚠ ${w}` })));
  const rows = q.verdicts.map((v) => {
    const mark = v.ok ? el("td", { class: "mark ok", text: "✓" }) : el("td", { class: `mark ${v.claimed ? "no" : "na"}`, text: "✗" });
    const what = el("td", {}, v.claim, v.claimed ? el("span", { class: "badge", text: "claimed" }) : null, el("div", { class: "ev", text: v.evidence }));
    return el("tr", {}, mark, what);
  });
  $("#qa-verdicts").replaceChildren(...rows);
  $("#qa-metrics").replaceChildren(
    ...q.metrics.map((m) =>
      el("tr", { title: m.meaning }, el("td", { text: m.name }), el("td", { text: m.value === null ? "n/a" : fmt(m.value) }), el("td", { text: m.unit })),
    ),
  );
});

// ---------------------------------------------------------------- the Look
// The Look table's fields (GET /api/look/fields), each with the widget of its kind; the two
// table fields are forms of their own: `table` (the outline: on/off and its keys) and `free`
// (the detail source's and the shape's parameters, from the source tables). The cross-field
// rules come from the server too (`rules`): a field is shown while its rule holds, and a
// hidden field is left out of the state, so it takes its default.
const lookField = (name) => S.look.fields.find((f) => f.name === name);

function ruleHolds(rule) {
  const look = S.state.look;
  const v = rule.needs in look ? look[rule.needs] : lookField(rule.needs).default;
  return rule.values.includes(choiceName(v));
}
const shown = (name) => S.look.rules.every((r) => r.field !== name || ruleHolds(r));

// A field whose rule no longer holds takes its default: it leaves the state.
function dropHidden() {
  for (const r of S.look.rules) if (!ruleHolds(r)) delete S.state.look[r.field];
}

function lookRow(f) {
  const look = S.state.look;
  if (f.kind === "table") return tableFields(f);
  if (f.kind === "free") return sourceParams(f);
  return paramRow(f, {
    names: [`look.${f.name}`],
    value: look[f.name],
    onChange: (v) => {
      if (f.kind === "choice") return lookChoiceChanged(f.name, v);
      if (v === null) delete look[f.name];
      else look[f.name] = v;
      lookEdited();
    },
  });
}

// A table field (the outline): present or not, and a row per key when present.
function tableFields(f) {
  const look = S.state.look;
  const cb = el("input", { type: "checkbox" });
  cb.checked = !!look[f.name];
  cb.addEventListener("change", () => {
    if (cb.checked) look[f.name] = Object.fromEntries(f.keys.map((k) => [k.name, k.default]));
    else delete look[f.name];
    lookEdited(true);
  });
  const row = el("div", { class: "field", title: f.describe });
  row.append(el("span", { class: "name", text: f.name }), el("span", { class: "range" }));
  row.append(el("div", { class: "control" }, cb, el("span", { class: "muted", text: "on" })), el("div", { class: "help", text: f.doc }));
  S.fieldRows.set(`look.${f.name}`, row);
  const box = el("div", {}, row);
  if (!look[f.name]) return box;
  for (const k of f.keys) {
    box.append(
      paramRow(k, {
        names: [`look.${f.name}.${k.name}`],
        sub: true,
        value: look[f.name][k.name],
        onChange: (v) => {
          look[f.name][k.name] = v;
          lookEdited();
        },
      }),
    );
  }
  return box;
}

function acceptedSourceParams() {
  const look = S.state.look;
  const src = S.look.sources;
  const out = [...(src.detail_source[look.detail_source]?.params ?? [])];
  if (look.shape && look.shape !== "none") out.push(...(src.shape[look.shape]?.params ?? []));
  return out;
}

// The free field (params): the parameters of the look's detail source and shape.
function sourceParams(f) {
  const look = S.state.look;
  look.params = look.params || {};
  const params = acceptedSourceParams();
  const doc = S.look.sources.detail_source[look.detail_source]?.doc ?? "";
  const row = el("div", { class: "field", title: f.describe }, el("span", { class: "name", text: f.name }));
  row.append(el("div", { class: "help", text: `detail source ${look.detail_source}: ${doc}` }));
  if (!params.length) row.append(el("div", { class: "help", text: "(no parameters)" }));
  S.fieldRows.set(`look.${f.name}`, row);
  const box = el("div", {}, row);
  for (const p of params) {
    box.append(
      paramRow(p, {
        names: [`look.params.${p.name}`],
        sub: true,
        value: look.params[p.name],
        onChange: (v) => {
          if (v === null) delete look.params[p.name];
          else look.params[p.name] = v;
          lookEdited();
        },
      }),
    );
  }
  return box;
}

// A choice changes which other fields mean something: the form is built again.
function lookChoiceChanged(name, v) {
  const look = S.state.look;
  const wasTam = !!tamMode();
  look[name] = v;
  if (name === "detail_source" || name === "shape") {
    look.params = keepParams(look.params || {}, acceptedSourceParams());
  }
  dropHidden();
  if (!!tamMode() !== wasTam || name === "pattern_space") {
    const t = S.state.texture;
    t.params = keepParams(t.params, schema());
    renderTextureForm();
    textureJob.request();
  }
  lookEdited(true);
}

function lookEdited(rebuild = false) {
  if (rebuild) renderLookForm();
  if (S.scene) {
    sceneJob.request(); // the Look panel edits a scene object's look
    sceneViewJob.request();
  } else viewJob.request();
}

function renderLookForm() {
  const box = $("#look");
  box.replaceChildren();
  for (const [k] of S.fieldRows) if (k.startsWith("look.")) S.fieldRows.delete(k);
  for (const f of S.look.fields) if (shown(f.name)) box.append(lookRow(f));
}

// ------------------------------------------------------------------- lights
// A light table's keys (kind, space, intensity...) are the preset schema's, from the server.
const lightKey = (name) => S.look.lights.find((k) => k.name === name);

function renderLights() {
  const box = $("#lights");
  box.replaceChildren();
  S.state.lights.forEach((li, i) => {
    const key = li.kind === "point" ? "position" : "direction";
    const kind = widget(lightKey("kind"), li.kind, (v) => {
      const vec = li[key];
      delete li.direction;
      delete li.position;
      li.kind = v;
      li[v === "point" ? "position" : "direction"] = vec;
      renderLights();
      viewJob.request();
    });
    const space = widget(lightKey("space"), li.space, (v) => {
      li.space = v;
      viewJob.request();
    });
    const vec = el("div", { class: "vec" });
    (li[key] ?? [0, 0, 1]).forEach((c, j) => {
      const n = el("input", { type: "number", step: "any", value: fmt(c) });
      n.addEventListener("change", () => {
        li[key][j] = Number(n.value);
        viewJob.request();
      });
      vec.append(n);
    });
    const intensity = lightKey("intensity");
    const inten = el("input", { type: "number", step: "any", min: intensity.low, max: intensity.high, value: li.intensity ?? intensity.default });
    inten.addEventListener("change", () => {
      li.intensity = Number(inten.value);
      viewJob.request();
    });
    const row = el(
      "div",
      { class: "light" },
      el("div", { class: "head" }, el("b", { text: i === 0 ? "key" : `#${i + 1}` }), kind, space),
      el("div", { class: "muted", text: key }),
      vec,
      el("label", { class: "inline" }, "intensity", inten),
    );
    S.fieldRows.set(`lights[${i}]`, row);
    box.append(row);
  });
}

// --------------------------------------------------------------- 3D view
// The view is tonekit's three.js export of the current state, written by the server into
// the workspace's .studio/exports and shown in an iframe; its camera and a dragged key light
// are read back (window.tonekit) so the next export, and tonekit's render, keep them.
function lookBody() {
  const st = S.state;
  const body = { preset: st.preset, model: st.model, look: st.look, lights: st.lights };
  const t = st.texture;
  if (!t.file) {
    body.texture = { generator: t.generator, params: t.params, seed: t.seed ?? 0, size: t.size };
    if (tamMode()) Object.assign(body.texture, { tam_levels: t.tam_levels ?? tamArg("levels").default, detail_rows: t.detail_rows ?? tamArg("detail_rows").default });
  }
  return body;
}

const frames = () => [...document.querySelectorAll(".view-frame")];
const frontFrame = () => document.querySelector(".view-frame.front");
// reframe: the next export frames the model afresh and keeps the state's lights (another
// preset or model, or Reset view), so the camera and lights of the view shown now are not
// read back into the state.
const view = { key: null, lights: null, reframe: false };

function viewApi() {
  try {
    return frontFrame()?.contentWindow?.tonekit ?? null;
  } catch {
    return null; // not loaded yet
  }
}

function viewCamera() {
  const tk = viewApi();
  if (!tk || typeof tk.camera !== "function") return null;
  const c = tk.camera();
  return { eye: c.eye, target: c.target, up: c.up, fov: c.fov };
}

// The view's lights as preset light tables (world space), or null when unchanged.
function viewLights() {
  const tk = viewApi();
  if (!tk || typeof tk.lights !== "function") return null;
  const now = JSON.stringify(tk.lights());
  if (now === view.lights) return null;
  return tk.lights().map((li) => {
    const vector = li.vector ?? li.direction ?? li.position;
    const point = li.kind === "point";
    return { kind: point ? "point" : "directional", [point ? "position" : "direction"]: vector, space: "world", intensity: li.intensity ?? 1 };
  });
}

function syncFromView() {
  if (view.reframe || S.scene) return; // a scene's view has the scene's camera and lights
  const cam = viewCamera();
  if (cam) S.state.camera = cam;
  const lights = viewLights();
  if (lights) {
    S.state.lights = lights;
    renderLights();
  }
}

function viewSize() {
  const box = $("#view-box").getBoundingClientRect();
  const k = Math.min(1, MAX_VIEW_SIDE / Math.max(box.width, box.height, 1));
  return [Math.max(16, Math.round(box.width * k)), Math.max(16, Math.round(box.height * k))];
}

function viewMessage(text, kind = "") {
  const m = $("#view-message");
  m.hidden = !text;
  m.textContent = text || "";
  m.className = `view-message ${kind}`;
}

const viewJob = new Latest(
  async () => {
    if (S.scene) return sceneViewJob.request(); // the 3D view shows the open scene
    syncFromView();
    const body = { ...lookBody(), size: viewSize(), camera: S.state.camera };
    const r = await post("/api/look/export", body, "export");
    if (r.status === 409) return;
    if (!r.ok) {
      const d = await refusal(r);
      viewMessage(`the three.js view cannot show this look: ${d.error}. tonekit render still can.`, "error");
      return;
    }
    const { key, url, warnings } = await r.json();
    serverWarnings(warnings);
    if (key !== view.key) await showExport(url);
    view.key = key;
    view.reframe = false; // the view shown now is this state's
  },
  { delay: 60 },
);

// Load the export into the hidden iframe and swap once it has drawn, so the view never blanks.
function showExport(url) {
  const [a, b] = frames();
  const back = a.classList.contains("front") ? b : a;
  const front = back === a ? b : a;
  return new Promise((done) => {
    let settled = false;
    const finish = () => {
      if (settled) return;
      settled = true;
      clearInterval(poll);
      back.classList.add("front");
      front.classList.remove("front");
      viewMessage("");
      try {
        view.lights = JSON.stringify(back.contentWindow.tonekit.lights());
      } catch {
        view.lights = null;
      }
      done();
    };
    const poll = setInterval(() => {
      try {
        if (back.contentDocument?.title === "tonekit:ready") finish();
      } catch {
        /* cross-document while navigating */
      }
    }, 30);
    setTimeout(finish, 8000); // show what there is, even if it never says it is ready
    back.src = url;
  });
}

// The render view shows tonekit's answer `r` (a PNG, or a refusal whose message takes the
// view's place), tagged with what was rendered and the time since `t0`; a request that a
// newer one replaced (409) leaves the view as it is.
async function showRender(r, tag, t0) {
  if (r.status === 409) return;
  if (!r.ok) {
    const d = await refusal(r);
    $("#render-message").textContent = d.error;
    return;
  }
  headerWarnings(r);
  const url = URL.createObjectURL(await r.blob());
  const img = $("#render-img");
  const old = img.src;
  img.src = url;
  img.hidden = false;
  if (old) URL.revokeObjectURL(old);
  $("#render-message").hidden = true;
  $("#render-tag").textContent = `${tag} · ${(performance.now() - t0).toFixed(0)} ms`;
}

async function tonekitRender() {
  syncFromView();
  const box = $("#render-view").getBoundingClientRect();
  const k = Math.min(1, MAX_VIEW_SIDE / Math.max(box.width, box.height, 1));
  const size = [Math.round(box.width * k), Math.round(box.height * k)];
  const body = { ...lookBody(), size, camera: S.state.camera };
  $("#render-btn").disabled = true;
  $("#render-message").hidden = false;
  $("#render-message").textContent = "rendering…";
  const t0 = performance.now();
  try {
    const r = await post("/api/look/render", body, "render");
    await showRender(r, `tonekit render · ${size[0]}×${size[1]}`, t0);
  } finally {
    $("#render-btn").disabled = false;
  }
}

// ----------------------------------------------------------------- scenes
// A scene file of the workspace: its objects listed, one picked for the Look panel (the
// same controls edit its look), the whole scene drawn by tonekit, and saved back. Each
// object's look as edited is kept in S.scene.looks and sent as the request's `looks`; the
// server keeps in the file only what differs from the object's preset.
async function loadSceneList() {
  const { scenes } = await getJSON("/api/scenes");
  const sel = $("#scene-select");
  sel.replaceChildren(el("option", { value: "", text: scenes.length ? "(none)" : "(no scene files)" }));
  scenes.forEach((p) => sel.append(el("option", { value: p, text: p })));
}

async function openScene(path, pick = null) {
  if (!path) return closeScene();
  const r = await fetch(`/api/scenes/${path.split("/").map(encodeURIComponent).join("/")}`);
  if (!r.ok) return refusal(r);
  const d = await r.json();
  const presetLook = S.scene ? S.scene.presetLook : S.state.look; // back when the scene closes
  S.scene = { path: d.path, objects: d.objects, size: d.size, looks: {}, current: null, presetLook };
  $("#scene-select").value = d.path;
  $("#scene-bar").hidden = false;
  sceneMode(true);
  $("#scene-title").textContent = `Scene · ${d.path}`;
  const first = d.objects.some((o) => o.name === pick) ? pick : d.objects[0].name;
  pickObject(first);
  status(`opened scene ${d.path}: ${d.objects.map((o) => o.name).join(", ")}${d.summary ? " · " + d.summary : ""}`);
  sceneJob.request();
  sceneViewJob.request();
}

// While a scene is open the views show it, and the texture panel (the preset's texture, not
// a scene object's: that is its preset's) and the model menu are set aside.
function sceneMode(on) {
  for (const id of ["#texture-panel", "#preview-card", "#qa-card"]) $(id).classList.toggle("off", on);
  $("#texture-panel").title = on ? "a scene object's texture is its preset's: the scene file's objects name their presets" : "";
  $("#model").disabled = on;
  $("#reset-view").disabled = on;
  $("#render-btn").disabled = on;
  $("#view-title").textContent = on ? "Scene" : "Look on a model";
}

function closeScene() {
  if (!S.scene) return;
  S.state.look = S.scene.presetLook;
  S.scene = null;
  $("#scene-select").value = "";
  $("#scene-objects").replaceChildren();
  $("#scene-bar").hidden = true;
  sceneMode(false);
  $("#look-title").textContent = "Look";
  dropHidden();
  renderLookForm();
  S.state.camera = null; // the preset's view again, framed afresh
  view.key = null;
  view.reframe = true;
  viewJob.request();
}

function renderSceneObjects() {
  const box = $("#scene-objects");
  box.replaceChildren();
  for (const o of S.scene.objects) {
    const b = el("button", { class: o.name === S.scene.current ? "object current" : "object", "data-object": o.name, title: `${o.model} · preset ${o.preset}`, text: o.name });
    b.addEventListener("click", () => pickObject(o.name));
    box.append(b);
  }
}

function pickObject(name) {
  const sc = S.scene;
  const obj = sc.objects.find((o) => o.name === name);
  sc.looks[name] = sc.looks[name] || structuredClone(obj.look);
  sc.current = name;
  S.state.look = sc.looks[name];
  dropHidden();
  renderSceneObjects();
  renderLookForm();
  $("#look-title").textContent = `Look · ${name} (preset ${obj.preset})`;
}

// The edits: each object's look as the panel holds it; a field of its own [objects.look]
// that the panel dropped (its rule no longer holds) goes back to the preset's (null).
function sceneLooks() {
  const out = {};
  for (const [name, look] of Object.entries(S.scene.looks)) {
    const own = S.scene.objects.find((o) => o.name === name).own;
    out[name] = { ...look };
    for (const k of Object.keys(own)) if (!(k in look)) out[name][k] = null;
  }
  return out;
}

function sceneSize() {
  const box = $("#render-view").getBoundingClientRect();
  const [w, h] = S.scene.size;
  const k = Math.min(1, MAX_VIEW_SIDE / Math.max(w, h), box.width / w || 1, box.height / h || 1);
  return [Math.max(1, Math.round(w * k)), Math.max(1, Math.round(h * k))];
}

const sceneJob = new Latest(
  async () => {
    if (!S.scene) return;
    const size = sceneSize();
    const t0 = performance.now();
    clearErrors("look.");
    $("#render-message").hidden = false;
    $("#render-message").textContent = "rendering the scene…";
    const r = await post("/api/scenes/render", { path: S.scene.path, looks: sceneLooks(), size }, "scene");
    await showRender(r, `tonekit render ${S.scene.path} · ${size[0]}×${size[1]}`, t0);
  },
  { delay: 120 },
);

// The 3D view of the scene: its three.js export (every object with its own material, the
// shadow passes), written by the server into .studio/exports like the preset's view.
const sceneViewJob = new Latest(
  async () => {
    if (!S.scene) return;
    const body = { path: S.scene.path, looks: sceneLooks(), size: viewSize() };
    const r = await post("/api/scenes/export", body, "scene-export");
    if (r.status === 409) return;
    if (!r.ok) {
      const d = await refusal(r);
      viewMessage(`the three.js view cannot show this scene: ${d.error}`, "error");
      return;
    }
    const { key, url, warnings } = await r.json();
    serverWarnings(warnings);
    if (key !== view.key) await showExport(url);
    view.key = key;
  },
  { delay: 60 },
);

async function saveScene() {
  const { path, current } = S.scene;
  const r = await post("/api/scenes/save", { path, looks: sceneLooks() });
  if (!r.ok) return refusal(r);
  const d = await r.json();
  await openScene(d.path, current); // the file as saved: each object's own fields again
  status(`saved ${d.path} · tonekit render ${d.path} -o scene.png`, "ok");
}

// --------------------------------------------------------------- presets
async function loadPresetList(select) {
  S.presets = await getJSON("/api/presets");
  const sel = $("#preset-select");
  sel.replaceChildren();
  for (const source of ["workspace", "shipped"]) {
    const rows = S.presets.filter((p) => p.source === source);
    if (!rows.length) continue;
    const g = el("optgroup", { label: source === "shipped" ? "shipped" : "workspace (presets/)" });
    rows.forEach((p) => g.append(el("option", { value: `${p.source}:${p.name}`, text: p.name, title: p.error || p.summary })));
    sel.append(g);
  }
  if (select) sel.value = select;
}

async function openPreset(id) {
  const [source, name] = id.split(":");
  const r = await fetch(`/api/presets/${encodeURIComponent(name)}?source=${source}`);
  if (!r.ok) return refusal(r);
  const data = await r.json();
  applyState(data.state);
  $("#preset-select").value = id;
  if (source === "workspace") $("#save-name").value = name;
  status(`opened ${source} preset ${name}: ${data.state.summary}`);
}

function applyState(st) {
  const t = st.texture;
  if (!t.file) t.params = t.params || {};
  S.state = { preset: st.preset, model: st.model, texture: t, look: st.look, lights: st.lights || [], camera: null };
  dropHidden(); // a field its rule hides takes its default (the server sends it resolved)
  view.reframe = true;
  if (!S.models.all.includes(st.model)) $("#model").append(el("option", { value: st.model, text: st.model }));
  $("#model").value = st.model;
  renderTextureForm();
  renderLookForm();
  renderLights();
  textureJob.request();
  viewJob.request();
}

async function savePreset() {
  const name = $("#save-name").value.trim();
  if (!name) {
    status("give the preset a name to save it as (presets/NAME.toml)", "error");
    $("#save-name").focus();
    return;
  }
  syncFromView();
  const exists = S.presets.some((p) => p.source === "workspace" && p.name === name);
  if (exists && !confirm(`Replace the workspace preset ${name}?`)) return;
  const body = { ...lookBody(), overwrite: exists };
  const summary = $("#save-summary").value.trim();
  if (summary) body.summary = summary;
  const r = await post(`/api/presets/${encodeURIComponent(name)}`, body);
  if (!r.ok) return refusal(r);
  const d = await r.json();
  await loadPresetList(`workspace:${name}`);
  S.state.preset = `workspace:${name}`;
  status(`saved ${d.path} · tonekit render --preset ${d.path} -o ${name}.png`, "ok");
}

// -------------------------------------------------------------- downloads
async function download(kind) {
  $("#download-menu").hidden = true;
  let r;
  if (kind === "png" || kind === "tam_tiff") {
    const body = { ...textureBody(), format: kind };
    if (kind === "tam_tiff") {
      if (!gen().tam) return status(`${gen().name} makes no tonal art map`, "error");
      if (!tamMode()) body.params = keepParams(body.params, gen().tam.params);
      body.tam_levels = body.tam_levels ?? tamArg("levels").default;
    }
    r = await post("/api/texture/download", body);
  } else {
    syncFromView();
    r = await post("/api/export", { ...lookBody(), target: kind, size: viewSize(), camera: S.state.camera });
  }
  if (!r.ok) return refusal(r);
  const name = /filename="([^"]+)"/.exec(r.headers.get("Content-Disposition") || "")?.[1] || kind;
  const url = URL.createObjectURL(await r.blob());
  const a = el("a", { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
  status(`downloaded ${name}`, "ok");
  headerWarnings(r);
}

// ------------------------------------------------------------------ start
function wire() {
  $("#generator").addEventListener("change", (e) => {
    const t = S.state.texture;
    delete t.file;
    t.generator = e.target.value;
    t.params = {};
    renderTextureForm();
    textureEdited();
  });
  $("#seed").addEventListener("change", (e) => {
    S.state.texture.seed = Math.max(0, Math.round(Number(e.target.value) || 0));
    textureEdited();
  });
  // The server caps a texture's pixels (413 names the size): the page only keeps sides >= 1.
  for (const [id, i] of [["#width", 0], ["#height", 1]]) {
    $(id).addEventListener("change", (e) => {
      S.state.texture.size[i] = Math.max(1, Math.round(Number(e.target.value) || 1));
      textureEdited();
    });
  }
  $("#preset-select").addEventListener("change", (e) => {
    closeScene();
    openPreset(e.target.value);
  });
  $("#scene-select").addEventListener("change", (e) => openScene(e.target.value).catch((err) => status(String(err), "error")));
  $("#scene-render-btn").addEventListener("click", () => sceneJob.request());
  $("#scene-save-btn").addEventListener("click", () => saveScene().catch((e) => status(String(e), "error")));
  $("#model").addEventListener("change", (e) => {
    S.state.model = e.target.value;
    S.state.camera = null; // another model: frame it afresh
    view.reframe = true;
    viewJob.request();
  });
  $("#reset-view").addEventListener("click", () => {
    S.state.camera = null;
    view.key = null;
    view.reframe = true;
    viewJob.request();
  });
  // The export is drawn at the view's size: a view that changes size gets a new export.
  let resized = null;
  let last = "";
  new ResizeObserver(() => {
    const now = viewSize().join("x");
    if (now === last) return;
    last = now;
    clearTimeout(resized);
    resized = setTimeout(() => viewJob.request(), 250);
  }).observe($("#view-box"));
  new ResizeObserver(() => fitPreview()).observe($("#axes"));
  $("#render-btn").addEventListener("click", () => tonekitRender().catch((e) => status(String(e), "error")));
  $("#save-btn").addEventListener("click", () => savePreset().catch((e) => status(String(e), "error")));
  $("#download-btn").addEventListener("click", () => ($("#download-menu").hidden = !$("#download-menu").hidden));
  document.querySelectorAll("[data-download]").forEach((b) =>
    b.addEventListener("click", () => download(b.dataset.download).catch((e) => status(String(e), "error"))),
  );
}

async function main() {
  const [info, gens, look, models] = await Promise.all([getJSON("/api/info"), getJSON("/api/generators"), getJSON("/api/look/fields"), getJSON("/api/models")]);
  S.generators = gens;
  S.byName = Object.fromEntries(gens.map((g) => [g.name, g]));
  S.look = look;
  const tiff = $('[data-download="tam_tiff"]');
  tiff.textContent = `TAM TIFF (${tamArg("levels").default} levels)`;
  S.models = { ...models, all: [...models.builtin, ...models.workspace] };
  $("#workspace").textContent = `workspace ${info.workspace}`;
  $("#workspace").title = `tonekit ${info.version}; presets are saved to ${info.workspace}/presets`;
  const gsel = $("#generator");
  const cats = [...new Set(gens.map((g) => g.category))];
  for (const c of cats) {
    const og = el("optgroup", { label: c });
    gens.filter((g) => g.category === c).forEach((g) => og.append(el("option", { value: g.name, text: g.name + (g.tam ? " · TAM" : "") })));
    gsel.append(og);
  }
  const msel = $("#model");
  const add = (label, list) => {
    if (!list.length) return;
    const og = el("optgroup", { label });
    list.forEach((m) => og.append(el("option", { value: m, text: m })));
    msel.append(og);
  };
  add("built-in", models.builtin);
  add("workspace", models.workspace);
  const box = $("#view-box");
  box.prepend(
    el("iframe", { class: "view-frame front", title: "three.js export of the look (a)" }),
    el("iframe", { class: "view-frame", title: "three.js export of the look (b)" }),
  );
  if (!info.three) viewMessage("three.js is not installed (tonekit studio installs it with npm on start); the 3D view is off", "error");
  wire();
  await loadPresetList();
  await loadSceneList();
  const query = new URLSearchParams(location.search);
  const wanted = query.get("preset") || "shipped:default";
  await openPreset(wanted.includes(":") ? wanted : `shipped:${wanted}`);
  if (query.get("scene")) await openScene(query.get("scene"));
}

// The page's state and whether work is still on its way, for the browser tests.
S.settled = () => ![textureJob, reportJob, viewJob, sceneJob, sceneViewJob].some((job) => job.pending);
window.tonekitStudio = S;
main().catch((e) => status(`studio failed to start: ${e}`, "error"));
