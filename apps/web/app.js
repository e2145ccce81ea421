// Habanero's browser viewer: an FSM editor (the AutoMoDe string checked by the server's parser),
// runs on the server, and a replay of recordings on a canvas. No build step, no library, no
// network access beyond this server (docs/serve.md).
'use strict';

const S = {
  cat: null,            // /api/catalogue
  fsm: { states: [] },  // the editor's machine; parameter values kept as typed (strings)
  selected: 0,
  valid: false,
  canonical: '',
  validateTimer: null,
  validateSeq: 0,
  viewers: [],          // replays shown, [A] or [A, B]
  step: 0,
  playing: false,
  lastFrame: 0,
  carry: 0,
};

const $ = (sel) => document.querySelector(sel);
const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (k === 'dataset') Object.assign(e.dataset, v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
};
const svg = (tag, attrs = {}) => {
  const e = document.createElementNS('http://www.w3.org/2000/svg', tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
};

async function api(path, body) {
  const init = body === undefined ? {} : {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
  };
  const res = await fetch(path, init);
  let data;
  try { data = await res.json(); } catch (e) { data = { error: `${res.status} ${res.statusText}` }; }
  if (!res.ok) {
    const err = new Error(data.error || `${res.status}`);
    err.field = data.field;
    err.status = res.status;
    throw err;
  }
  return data;
}

// ------------------------------------------------------------------------------------------
// The machine and its string (docs/fsm.md).

const behaviour = (id) => S.cat.fsm.behaviours[Number(id)] || S.cat.fsm.behaviours[0];
const condition = (id) => S.cat.fsm.conditions[Number(id)] || S.cat.fsm.conditions[0];

function newState() {
  const s = { behaviour: '0', transitions: [] };
  for (const b of S.cat.fsm.behaviours) for (const p of b.params) s[p.key] ??= String(p.default);
  s.vel = '1.0';
  return s;
}
function newTransition(from) {
  const to = from === 0 ? 1 : 0;
  const t = { to, condition: '4' };
  for (const c of S.cat.fsm.conditions) for (const p of c.params) t[p.key] ??= String(p.default);
  return t;
}
function fromServer(fsm) {
  S.fsm = {
    states: fsm.states.map((s) => {
      const st = newState();
      for (const k of ['behaviour', 'rwm', 'clr', 'fov', 'phe']) st[k] = String(s[k]);
      st.vel = Number.isInteger(s.vel) ? s.vel.toFixed(1) : String(s.vel);
      st.transitions = s.transitions.map((t) => ({
        to: t.to, condition: String(t.condition), p: String(t.p), l: String(t.l), f: String(t.f),
      }));
      return st;
    }),
  };
  S.selected = 0;
}

// The string the forms say, with the values as typed: the parser judges them.
function fsmString() {
  const n = S.fsm.states.length;
  const out = ['--nstates', n];
  S.fsm.states.forEach((s, i) => {
    out.push(`--s${i}`, s.behaviour.trim());
    for (const p of behaviour(s.behaviour).params) out.push(`--${p.key}${i}`, s[p.key].trim());
    if (n > 1 && s.transitions.length > 0) {
      out.push(`--n${i}`, s.transitions.length);
      s.transitions.forEach((t, j) => {
        out.push(`--n${i}x${j}`, t.to < i ? t.to : t.to - 1, `--c${i}x${j}`, t.condition.trim());
        for (const p of condition(t.condition).params) out.push(`--${p.key}${i}x${j}`, t[p.key].trim());
      });
    }
  });
  return out.join(' ');
}

// ------------------------------------------------------------------------------------------
// The editor's forms.

function fieldFor(param, key, value, onchange) {
  let input;
  if (param.type === 'choice') {
    input = el('select', { id: `k${key}`, dataset: { key } });
    for (const o of param.options) {
      input.append(el('option', { value: String(o.value), text: `${o.value} ${o.label}` }));
    }
    input.value = value;
    input.addEventListener('change', () => onchange(input.value));
  } else {
    input = el('input', { id: `k${key}`, value, dataset: { key }, spellcheck: 'false' });
    const range = param.min_open ? `(${param.min}, ${param.max}]` : `${param.min}..${param.max}`;
    input.title = `${param.label}: ${range}`;
    input.addEventListener('input', () => onchange(input.value));
  }
  return el('label', { class: 'field' }, el('span', { text: `${param.label} (${key})` }), input);
}

function moduleSelect(list, key, value, onchange) {
  const sel = el('select', { id: `k${key}`, dataset: { key } });
  for (const m of list) sel.append(el('option', { value: String(m.id), text: `${m.id} ${m.name}` }));
  sel.value = value;
  sel.addEventListener('change', () => onchange(sel.value));
  return sel;
}

function renderForms() {
  const box = $('#states');
  box.replaceChildren();
  const n = S.fsm.states.length;
  S.fsm.states.forEach((s, i) => {
    const card = el('div', { class: `state${i === S.selected ? ' selected' : ''}`, id: `state-${i}` });
    const head = el('h4', {}, el('span', { text: `State ${i}${i === 0 ? ' (initial)' : ''}` }),
      moduleSelect(S.cat.fsm.behaviours, `--s${i}`, s.behaviour, (v) => {
        s.behaviour = v; changed(true);
      }));
    if (n > 1) {
      head.append(el('button', { type: 'button', class: 'remove-state', text: 'Remove state',
        onclick: () => removeState(i) }));
    }
    card.append(head);
    const params = el('div', { class: 'params' });
    for (const p of behaviour(s.behaviour).params) {
      params.append(fieldFor(p, `--${p.key}${i}`, s[p.key], (v) => { s[p.key] = v; changed(false); }));
    }
    card.append(params);
    s.transitions.forEach((t, j) => {
      const tr = el('div', { class: 'transition', id: `transition-${i}-${j}` });
      const target = el('select', { id: `k--n${i}x${j}`, dataset: { key: `--n${i}x${j}` } });
      S.fsm.states.forEach((_, k) => {
        if (k !== i) target.append(el('option', { value: String(k), text: `state ${k}` }));
      });
      target.value = String(t.to);
      target.addEventListener('change', () => { t.to = Number(target.value); changed(true); });
      tr.append(el('span', { text: `→ ` }), target, ' if ',
        moduleSelect(S.cat.fsm.conditions, `--c${i}x${j}`, t.condition, (v) => {
          t.condition = v; changed(true);
        }));
      for (const p of condition(t.condition).params) {
        tr.append(fieldFor(p, `--${p.key}${i}x${j}`, t[p.key], (v) => { t[p.key] = v; changed(false); }));
      }
      tr.append(el('button', { type: 'button', text: 'Remove', class: 'remove-transition',
        onclick: () => { s.transitions.splice(j, 1); changed(true); } }));
      card.append(tr);
    });
    if (n > 1 && s.transitions.length < S.cat.fsm.max_transitions) {
      card.append(el('button', { type: 'button', class: 'add-transition', text: 'Add transition',
        onclick: () => { s.transitions.push(newTransition(i)); changed(true); } }));
    }
    card.addEventListener('click', () => {
      if (S.selected !== i) { S.selected = i; markSelected(); }
    });
    box.append(card);
  });
  $('#add-state').disabled = n >= S.cat.fsm.max_states;
}

function markSelected() {
  document.querySelectorAll('.state').forEach((c, k) => c.classList.toggle('selected', k === S.selected));
  renderGraph();
}

function removeState(i) {
  S.fsm.states.splice(i, 1);
  for (const s of S.fsm.states) {
    s.transitions = s.transitions.filter((t) => t.to !== i);
    for (const t of s.transitions) if (t.to > i) t.to -= 1;
  }
  if (S.fsm.states.length === 1) S.fsm.states[0].transitions = [];
  S.selected = Math.min(S.selected, S.fsm.states.length - 1);
  changed(true);
}

// Something in the machine changed: redraw (the forms too when their fields change), show the
// string, have the server check it.
function changed(structure) {
  if (structure) renderForms();
  renderGraph();
  $('#fsm-string').value = fsmString();
  $('#fsm-string').classList.remove('invalid');
  $('#import-error').hidden = true;
  scheduleValidate();
}

function scheduleValidate() {
  clearTimeout(S.validateTimer);
  S.valid = false;
  $('#run').disabled = true;
  setStatus('#fsm-status', 'checking…');
  S.validateTimer = setTimeout(validate, 120);
}

function clearErrors() {
  document.querySelectorAll('.field.invalid, select.invalid').forEach((e) => e.classList.remove('invalid'));
  document.querySelectorAll('.field-error.inline').forEach((e) => e.remove());
}

async function validate() {
  const seq = ++S.validateSeq;
  const text = fsmString();
  let res;
  try {
    res = await api('/api/validate', { fsm: text });
  } catch (e) {
    setStatus('#fsm-status', `cannot check: ${e.message}`, 'bad');
    return;
  }
  if (seq !== S.validateSeq) return;  // a newer edit is being checked
  clearErrors();
  $('#warnings').textContent = (res.warnings || []).join('\n');
  if (res.ok) {
    S.valid = true;
    S.canonical = res.canonical;
    $('#fsm-string').value = res.canonical;
    setStatus('#fsm-status', `valid: ${S.fsm.states.length} state(s)`, 'ok');
    $('#run').disabled = false;
    return;
  }
  S.valid = false;
  setStatus('#fsm-status', 'invalid: see the field marked', 'bad');
  const at = res.key && document.getElementById(`k${res.key}`);
  const msg = el('div', { class: 'field-error inline', role: 'alert', text: res.error });
  if (at) {
    const field = at.closest('.field') || at;
    field.classList.add('invalid');
    field.after(msg);
  } else {
    $('#states').after(msg);
  }
}

function setStatus(sel, text, kind) {
  const e = $(sel);
  e.textContent = text;
  e.className = `status ${kind || ''}`;
}

async function importString(text) {
  const res = await api('/api/validate', { fsm: text });
  const box = $('#import-error');
  if (!res.ok) {
    let where = '';
    if (res.character) {
      const c = res.character - 1;
      where = `\n${text.slice(Math.max(0, c - 30), c + 30)}\n${' '.repeat(Math.min(c, 30))}^`;
    }
    box.textContent = res.error + where;
    box.hidden = false;
    $('#fsm-string').classList.add('invalid');
    setStatus('#fsm-status', 'the string was not imported', 'bad');
    return false;
  }
  fromServer(res.fsm);
  changed(true);
  return true;
}

// ------------------------------------------------------------------------------------------
// The graph.

function renderGraph() {
  const g = $('#graph');
  g.replaceChildren();
  const defs = svg('defs');
  const marker = svg('marker', { id: 'arrow', viewBox: '0 0 10 10', refX: '10', refY: '5',
    markerWidth: '7', markerHeight: '7', orient: 'auto-start-reverse' });
  marker.append(svg('path', { d: 'M 0 0 L 10 5 L 0 10 z', fill: '#555' }));
  defs.append(marker);
  g.append(defs);
  const n = S.fsm.states.length;
  const pos = S.fsm.states.map((_, i) => n === 1 ? [240, 160]
    : [240 + 150 * Math.cos(Math.PI + (2 * Math.PI * i) / n), 160 + 110 * Math.sin(Math.PI + (2 * Math.PI * i) / n)]);
  const R = 36;
  S.fsm.states.forEach((s, i) => {
    const parallel = {};  // earlier transitions of this state to the same destination
    s.transitions.forEach((t, j) => {
      if (t.to < 0 || t.to >= n || t.to === i) return;
      const k = parallel[t.to] = (parallel[t.to] ?? -1) + 1;
      const [x1, y1] = pos[i], [x2, y2] = pos[t.to];
      const dx = x2 - x1, dy = y2 - y1, d = Math.hypot(dx, dy) || 1;
      const ux = dx / d, uy = dy / d;
      const bend = 30 + 34 * k;  // a→b and b→a bend to opposite sides, parallel ones apart
      const mx = (x1 + x2) / 2 - uy * bend, my = (y1 + y2) / 2 + ux * bend;
      const sx = x1 + ux * R - uy * 8, sy = y1 + uy * R + ux * 8;
      const ex = x2 - ux * R - uy * 8, ey = y2 - uy * R + ux * 8;
      const edge = svg('g', { class: 'edge', 'data-edge': `${i}x${j}` });
      edge.append(svg('path', { d: `M ${sx} ${sy} Q ${mx} ${my} ${ex} ${ey}`, 'marker-end': 'url(#arrow)' }));
      // The label at the curve's middle (of a quadratic Bézier: ¼ start + ½ control + ¼ end).
      // Anchored on the side the curve bends to, so it reads beside the arrow, not across it.
      const side = -uy;
      const label = svg('text', { x: 0.25 * sx + 0.5 * mx + 0.25 * ex + 4 * Math.sign(side),
        y: 0.25 * sy + 0.5 * my + 0.25 * ey + 3 + 4 * ux + (Math.abs(ux) < 0.5 ? 12 * k : 0),
        'text-anchor': side > 0.35 ? 'start' : side < -0.35 ? 'end' : 'middle' });
      label.textContent = `${condition(t.condition).name} p=${t.p}`;
      edge.append(label);
      g.append(edge);
    });
  });
  S.fsm.states.forEach((s, i) => {
    const [x, y] = pos[i];
    const node = svg('g', { class: `node${i === 0 ? ' initial' : ''}${i === S.selected ? ' selected' : ''}`,
      'data-state': i });
    node.append(svg('circle', { cx: x, cy: y, r: R }));
    const t1 = svg('text', { x, y: y - 4 });
    t1.textContent = `S${i}`;
    const t2 = svg('text', { x, y: y + 10 });
    const b = behaviour(s.behaviour);
    t2.textContent = b.name + (s.phe !== '0' && s.phe !== undefined ? ' ☀' : '');
    node.append(t1, t2);
    node.addEventListener('click', () => {
      S.selected = i;
      markSelected();
      document.getElementById(`state-${i}`)?.scrollIntoView({ block: 'nearest' });
    });
    g.append(node);
  });
}

// ------------------------------------------------------------------------------------------
// Runs and files.

async function submitRun(ev) {
  ev?.preventDefault();
  const box = $('#run-error');
  box.hidden = true;
  if (!S.valid) { box.textContent = 'the FSM is not valid'; box.hidden = false; return null; }
  const robots = $('#run-robots').value.trim();
  const duration = Number($('#run-duration').value);
  const body = {
    fsm: S.canonical, mission: $('#run-mission').value, profile: $('#run-profile').value,
    seed: $('#run-seed').value.trim(), duration: Number.isFinite(duration) ? duration : $('#run-duration').value,
  };
  if (robots !== '') body.robots = /^\d+$/.test(robots) ? Number(robots) : robots;
  let run;
  try {
    run = await api('/api/runs', body);
  } catch (e) {
    box.textContent = e.message;
    box.hidden = false;
    return null;
  }
  $('#run-progress').hidden = false;
  $('#run-progress').value = 0;
  refreshRuns();
  for (;;) {
    await new Promise((r) => setTimeout(r, 250));
    run = await api(`/api/runs/${run.id}`);
    $('#run-progress').value = run.progress;
    if (!['queued', 'running'].includes(run.state)) break;
  }
  refreshRuns();
  if (run.state !== 'done') {
    box.textContent = `run ${run.id} ${run.state}: ${run.error || ''}`;
    box.hidden = false;
    return run;
  }
  await openReplay(0, run.name, 0);
  refreshFiles();
  return run;
}

async function refreshRuns() {
  const runs = await api('/api/runs');
  const body = $('#runs tbody');
  body.replaceChildren();
  for (const r of runs.slice().reverse()) {
    const actions = el('td');
    if (r.state === 'done') {
      actions.append(el('button', { type: 'button', text: 'Replay', onclick: () => openReplay(0, r.name, 0) }),
        el('button', { type: 'button', text: 'Compare', onclick: () => openReplay(0, r.name, 1) }));
    }
    actions.append(el('button', { type: 'button', text: 'Edit', onclick: () => importString(r.request.fsm) }));
    body.append(el('tr', { 'data-run': r.id },
      el('td', { text: r.name }), el('td', { text: r.request.mission }),
      el('td', { text: r.request.profile }), el('td', { text: r.request.seed }),
      el('td', { text: r.state + (r.state === 'running' ? ` ${(100 * r.progress).toFixed(0)} %` : '') }),
      el('td', { class: 'mono', text: r.score === undefined ? '' : String(r.score) }), actions));
  }
}

async function refreshFiles() {
  const files = await api('/api/files');
  const body = $('#recordings tbody');
  body.replaceChildren();
  for (const f of files.recordings) {
    body.append(el('tr', {},
      el('td', { class: 'mono', text: `${S.cat.roots[f.root].label}: ${f.path}` }),
      el('td', { text: f.mission ?? '' }), el('td', { text: f.profile ?? '' }),
      el('td', { text: f.seed ?? '' }),
      el('td', { class: 'mono', text: f.error ? f.error : String(f.score ?? '') }),
      el('td', {},
        el('button', { type: 'button', text: 'Replay', onclick: () => openReplay(f.root, f.path, 0) }),
        el('button', { type: 'button', text: 'Compare', onclick: () => openReplay(f.root, f.path, 1) }))));
  }
  const designs = $('#designs');
  designs.replaceChildren();
  if (files.designs.length === 0) designs.append(el('div', { class: 'hint', text: 'no design folder given (serve --designs DIR)' }));
  for (const d of files.designs) {
    const box = el('div', { class: 'design' },
      el('div', { text: `${S.cat.roots[d.root].label}: ${d.path} — ${d.method ?? ''}, mission ${d.mission ?? '?'}, ` +
        `profile ${d.profile ?? '?'}, ${d.duration ?? '?'} s, budget ${d.budget ?? '?'}` }));
    if (d.error) box.append(el('div', { class: 'field-error', text: d.error }));
    for (const c of d.candidates || []) {
      const row = el('div', { class: 'row candidate' }, el('b', { text: c.role }), el('code', { text: c.fsm }));
      if (c.valid) {
        row.append(el('button', { type: 'button', text: 'Edit', onclick: () => importString(c.fsm) }));
        if (d.runnable_mission) {
          row.append(el('button', { type: 'button', text: 'Run', onclick: async () => {
            if (!(await importString(c.fsm))) return;
            $('#run-mission').value = d.runnable_mission;
            if (d.profile === 'physics' || d.profile === 'abstract') $('#run-profile').value = d.profile;
            if (d.duration) $('#run-duration').value = d.duration;
            await validate();
            submitRun();
          } }));
        }
      }
      box.append(row);
    }
    designs.append(box);
  }
}

// ------------------------------------------------------------------------------------------
// Replay.

const STATE_COLOURS = ['#e6194b', '#3cb44b', '#4363d8', '#f58231', '#911eb4', '#42d4f4', '#f032e6', '#808000'];
const LED_COLOURS = { off: '#777', red: '#e00', green: '#0b0', blue: '#23f', cyan: '#0cc', magenta: '#d0d',
  yellow: '#ec0', white: '#eee' };

async function openReplay(root, path, slot) {
  setStatus('#server-status', `opening ${path}…`);
  let data;
  try {
    data = await api(`/api/replay?root=${encodeURIComponent(root)}&path=${encodeURIComponent(path)}`);
  } catch (e) {
    setStatus('#server-status', `cannot open ${path}: ${e.message}`, 'bad');
    return;
  }
  const frames = [];
  if (data.floor) {
    await Promise.all(data.floor.frames.map((f, k) => new Promise((resolve) => {
      const img = new Image();
      img.onload = resolve;
      img.onerror = resolve;
      img.src = `data:image/png;base64,${f.png}`;
      frames[k] = { t: f.t, img };
    })));
  }
  const v = { data, frames, name: path, label: slot === 0 ? 'A' : 'B' };
  if (slot === 0 || S.viewers.length === 0) S.viewers = [v, ...S.viewers.slice(1)];
  else S.viewers[1] = v;
  S.viewers[0].label = 'A';
  buildCanvases();
  const steps = Math.max(...S.viewers.map((w) => w.data.t.length - 1));
  $('#time').max = String(steps);
  if (slot === 0) { S.step = 0; S.playing = false; }
  S.step = Math.min(S.step, steps);
  $('#time').value = String(S.step);
  $('#replay').hidden = false;
  $('#replay-empty').hidden = true;
  setStatus('#server-status', `opened ${path}`, 'ok');
  draw();
}

function buildCanvases() {
  const box = $('#canvases');
  box.replaceChildren();
  const size = S.viewers.length > 1 ? 560 : 700;
  for (const v of S.viewers) {
    const h = v.data.header;
    v.canvas = el('canvas', { width: size, height: size + 40, 'data-viewer': v.label });
    v.ctx = v.canvas.getContext('2d');
    const caption = el('figcaption', {},
      el('b', { text: `${v.label}: ${v.name}` }), ` — ${h.mission}, ${h.profile}, seed ${h.seed}, ` +
      `${h.robots} robots, ${h.duration} s; ${h.objective} (${h.sense}) `,
      el('span', { class: 'final-score mono', dataset: { score: String(h.score) },
        text: `final score ${h.score}` }));
    if (h.controller?.kind === 'fsm') {
      caption.append(el('br'), el('code', { text: h.controller.fsm }));
    }
    if (v.data.floor_note) caption.append(el('div', { class: 'field-error', text: v.data.floor_note }));
    box.append(el('figure', {}, v.canvas, caption));
  }
}

function lightAt(lights, block, t) {
  let c = null;
  for (const l of lights) if (l.block === block && l.t <= t + 1e-9) c = l.colour;
  return c;
}

function scoreAt(v, t) {
  const s = v.data.score;
  let value = null;
  for (let k = 0; k < s.t.length && s.t[k] <= t + 1e-9; ++k) value = s.value[k];
  return value;
}

function drawViewer(v, step) {
  const d = v.data, h = d.header, a = h.arena, fl = a.floor, ctx = v.ctx;
  const W = v.canvas.width, H = v.canvas.height - 40, m = 12;
  const k = Math.min(step, d.t.length - 1);
  const t = d.t[k];
  const scale = Math.min((W - 2 * m) / (fl.x_max - fl.x_min), (H - 2 * m) / (fl.y_max - fl.y_min));
  const X = (x) => m + (x - fl.x_min) * scale, Y = (y) => m + (fl.y_max - y) * scale;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, v.canvas.width, v.canvas.height);
  if (d.floor && v.frames.length) {
    let f = v.frames[0];
    for (const g of v.frames) if (g.t <= t + 1e-9) f = g;
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(f.img, X(d.floor.x_min), Y(d.floor.y_max), d.floor.width * d.floor.pixel * scale,
      d.floor.height * d.floor.pixel * scale);
  }
  a.boxes.forEach((b, i) => {
    const c = b.has_leds ? lightAt(d.lights, i, t) : null;
    ctx.save();
    ctx.translate(X(b.x), Y(b.y));
    ctx.rotate(-b.yaw);
    ctx.fillStyle = c ? LED_COLOURS[c] || '#777' : '#8a8f98';
    ctx.fillRect(-b.size_x / 2 * scale, -b.size_y / 2 * scale, b.size_x * scale, Math.max(1, b.size_y * scale));
    ctx.restore();
  });
  ctx.fillStyle = '#8a8f98';
  for (const c of a.cylinders || []) {
    ctx.beginPath();
    ctx.arc(X(c.x), Y(c.y), c.radius * scale, 0, 2 * Math.PI);
    ctx.fill();
  }
  let anyState = false;
  d.robots.forEach((r, i) => {
    const x = X(r.x[k]), y = Y(r.y[k]), yaw = r.yaw[k], st = r.state[k], uv = r.uv[k];
    const rad = (h.radii?.[i] ?? 0.035) * scale;
    if (uv > 0) {
      ctx.strokeStyle = '#7a00ff';
      ctx.lineWidth = uv === 9 ? 4 : 2;
      ctx.beginPath();
      ctx.arc(x, y, rad + 3, 0, 2 * Math.PI);
      ctx.stroke();
    }
    ctx.fillStyle = st >= 0 ? STATE_COLOURS[st % STATE_COLOURS.length] : '#555';
    if (st >= 0) anyState = true;
    ctx.beginPath();
    ctx.arc(x, y, rad, 0, 2 * Math.PI);
    ctx.fill();
    ctx.strokeStyle = '#000';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x, y);
    ctx.lineTo(x + Math.cos(yaw) * rad * 1.4, y - Math.sin(yaw) * rad * 1.4);
    ctx.stroke();
    if (st >= 0) {
      ctx.fillStyle = '#fff';
      ctx.font = `bold ${Math.max(9, rad)}px sans-serif`;
      ctx.textAlign = 'center';
      ctx.textBaseline = 'middle';
      ctx.fillText(String(st), x, y + 1);
    }
  });
  // The legend: time, score so far, scale bar, states, UV.
  const ly = H + 14;
  ctx.fillStyle = '#222';
  ctx.font = '13px sans-serif';
  ctx.textAlign = 'left';
  ctx.textBaseline = 'middle';
  const sc = scoreAt(v, t);
  ctx.fillText(`${v.label}  t = ${t.toFixed(1)} s   score ${sc === null ? '–' : sc.toPrecision(6)}`, m, ly);
  const bar = 0.25 * scale;
  ctx.fillRect(W - m - bar, ly + 10, bar, 3);
  ctx.fillText('25 cm', W - m - bar, ly + 22);
  let lx = m;
  const states = anyState ? new Set(d.robots.map((r) => r.state[k]).filter((s) => s >= 0)) : new Set();
  for (const s of [...states].sort()) {
    ctx.fillStyle = STATE_COLOURS[s % STATE_COLOURS.length];
    ctx.beginPath(); ctx.arc(lx + 5, ly + 18, 5, 0, 2 * Math.PI); ctx.fill();
    ctx.fillStyle = '#222';
    ctx.fillText(`state ${s}`, lx + 13, ly + 18);
    lx += 70;
  }
  ctx.strokeStyle = '#7a00ff'; ctx.lineWidth = 3;
  ctx.beginPath(); ctx.arc(lx + 5, ly + 18, 5, 0, 2 * Math.PI); ctx.stroke();
  ctx.fillStyle = '#222';
  ctx.fillText('UV on', lx + 14, ly + 18);
}

function drawChart() {
  const c = $('#score-chart'), ctx = c.getContext('2d');
  const W = c.width, H = c.height, m = 36;
  ctx.clearRect(0, 0, W, H);
  let lo = Infinity, hi = -Infinity, tmax = 0;
  for (const v of S.viewers) {
    for (const x of v.data.score.value) { lo = Math.min(lo, x); hi = Math.max(hi, x); }
    tmax = Math.max(tmax, v.data.t[v.data.t.length - 1]);
  }
  if (!Number.isFinite(lo)) return;
  if (hi === lo) { hi += 1; lo -= 1; }
  const X = (t) => m + (t / (tmax || 1)) * (W - 2 * m), Y = (s) => H - 18 - ((s - lo) / (hi - lo)) * (H - 30);
  ctx.strokeStyle = '#ccc'; ctx.lineWidth = 1;
  ctx.strokeRect(m, 12, W - 2 * m, H - 30);
  ctx.fillStyle = '#444'; ctx.font = '11px sans-serif';
  ctx.textAlign = 'right';
  ctx.fillText(hi.toPrecision(4), m - 2, 14);
  ctx.fillText(lo.toPrecision(4), m - 2, H - 18);
  ctx.textAlign = 'center';
  ctx.fillText('0 s', m, H - 4);
  ctx.fillText(`${tmax.toFixed(0)} s`, W - m, H - 4);
  ctx.fillText('score over time', W / 2, H - 4);
  S.viewers.forEach((v, n) => {
    const s = v.data.score;
    ctx.strokeStyle = n === 0 ? '#8a1c5c' : '#1c5c8a';
    ctx.lineWidth = 1.6;
    ctx.beginPath();
    s.t.forEach((t, k) => (k ? ctx.lineTo(X(t), Y(s.value[k])) : ctx.moveTo(X(t), Y(s.value[k]))));
    ctx.stroke();
    ctx.fillStyle = ctx.strokeStyle;
    ctx.textAlign = 'left';
    ctx.fillText(v.label, X(s.t[s.t.length - 1]) + 3, Y(s.value[s.value.length - 1]));
  });
  const v0 = S.viewers[0];
  const t = v0.data.t[Math.min(S.step, v0.data.t.length - 1)];
  ctx.strokeStyle = '#000';
  ctx.beginPath(); ctx.moveTo(X(t), 12); ctx.lineTo(X(t), H - 18); ctx.stroke();
}

function draw() {
  if (!S.viewers.length) return;
  for (const v of S.viewers) drawViewer(v, S.step);
  drawChart();
  const v0 = S.viewers[0].data;
  const t = v0.t[Math.min(S.step, v0.t.length - 1)];
  $('#time-label').textContent = `t = ${t.toFixed(1)} s / ${v0.t[v0.t.length - 1].toFixed(1)} s`;
  $('#time-label').dataset.step = String(S.step);
  $('#time').value = String(S.step);
}

function tick(now) {
  if (!S.playing) return;
  // A frame's timestamp is when the frame began: it may precede the press of Play.
  const dt = Math.max(0, now - S.lastFrame) / 1000;
  S.lastFrame = now;
  const step = S.viewers[0].data.header.control_step || 0.1;
  S.carry += (dt * Number($('#speed').value)) / step;
  const advance = Math.floor(S.carry);
  S.carry -= advance;
  const max = Number($('#time').max);
  S.step = Math.max(0, Math.min(max, S.step + advance));
  draw();
  if (S.step >= max) { setPlaying(false); return; }
  requestAnimationFrame(tick);
}

function setPlaying(on) {
  S.playing = on;
  $('#play').textContent = on ? 'Pause' : 'Play';
  if (on) {
    if (S.step >= Number($('#time').max)) S.step = 0;
    S.lastFrame = performance.now();
    S.carry = 0;
    requestAnimationFrame(tick);
  }
}

// ------------------------------------------------------------------------------------------

async function start() {
  try {
    S.cat = await api('/api/catalogue');
  } catch (e) {
    setStatus('#server-status', `no server: ${e.message}`, 'bad');
    return;
  }
  for (const m of S.cat.missions) $('#run-mission').append(el('option', { value: m, text: m }));
  for (const p of S.cat.profiles) $('#run-profile').append(el('option', { value: p, text: p }));
  if (S.cat.missions.includes('aggregation')) $('#run-mission').value = 'aggregation';
  $('#add-state').addEventListener('click', () => {
    S.fsm.states.push(newState());
    S.selected = S.fsm.states.length - 1;
    changed(true);
  });
  $('#import').addEventListener('click', () => importString($('#fsm-string').value));
  $('#copy').addEventListener('click', () => navigator.clipboard?.writeText($('#fsm-string').value));
  $('#run-form').addEventListener('submit', submitRun);
  $('#play').addEventListener('click', () => setPlaying(!S.playing));
  $('#time').addEventListener('input', () => { S.step = Number($('#time').value); draw(); });
  S.fsm = { states: [newState()] };
  changed(true);
  setStatus('#server-status', 'connected', 'ok');
  refreshRuns();
  refreshFiles();
  document.body.dataset.ready = '1';
}

start();
