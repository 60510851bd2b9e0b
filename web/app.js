// armtune serve's page: a slider and a number field per gain (log scale
// where the tuning is), every change simulated by the server (the run
// `armtune simulate` makes) and redrawn with the reference gains beside it.
// Charts: Chart.js (Debian's libjs-chart.js). Nothing is fetched from
// anywhere but this server.
"use strict";
const state = { problem: null, controller: null, x: [], charts: [], pending: false, again: false, reference: {},
                exact: null, best: null, tuneResult: null, saved: null,
                front: null, frontChart: null, selectedPoint: null, frontSaved: null, compare: null, exported: null,
                requests: 0, responses: 0, last: null, redrawMs: [], changeAt: null, ready: false };
window.armtune = state;

function gainValue(c, i, x) { return c.log_scaled[i] ? Math.pow(10, x) : x; }
function gainX(c, i, v) { return c.log_scaled[i] ? Math.log10(v) : v; }
function fmt(v) {
  if (Array.isArray(v)) return v.map(fmt).join(" ");  // per-joint metrics
  return v === null || v === undefined ? "-" : Number(v).toPrecision(6);
}

async function api(path, body) {
  const r = await fetch(path, body === undefined ? {} : {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
  const j = await r.json();
  if (!r.ok) throw new Error(j.error || r.statusText);
  return j;
}

function current() { return state.problem.controllers.find(c => c.controller === state.controller); }

function buildGains() {
  const c = current();
  state.x = c.reference_x.slice();
  const box = document.getElementById("gains");
  box.innerHTML = "";
  c.names.forEach((name, i) => {
    const row = document.createElement("div");
    row.className = "gain";
    const label = document.createElement("span");
    label.textContent = name + (c.log_scaled[i] ? "" : " (lin)");
    const slider = document.createElement("input");
    slider.type = "range"; slider.min = c.lower[i]; slider.max = c.upper[i];
    slider.step = (c.upper[i] - c.lower[i]) / 1000; slider.value = state.x[i];
    slider.id = "slider-" + name;
    const field = document.createElement("input");
    field.type = "number"; field.id = "value-" + name; field.step = "any";
    field.value = Number(gainValue(c, i, state.x[i]).toPrecision(6));
    slider.addEventListener("input", () => {
      state.x[i] = Number(slider.value);
      field.value = Number(gainValue(c, i, state.x[i]).toPrecision(6));
      changed();
    });
    field.addEventListener("change", () => {
      const v = Number(field.value);
      if (!(v > 0) && c.log_scaled[i]) return;
      state.x[i] = gainX(c, i, v);
      slider.value = state.x[i];
      changed();
    });
    row.append(label, slider, field);
    box.append(row);
  });
}

function buildCharts() {
  const box = document.getElementById("charts");
  box.innerHTML = "";
  state.charts = [];
  state.problem.joints.forEach((joint, j) => {
    for (const what of ["e", "tau"]) {
      const div = document.createElement("div");
      div.className = "panel";
      const canvas = document.createElement("canvas");
      div.append(canvas);
      box.append(div);
      const chart = new Chart(canvas, {
        type: "line",
        data: { datasets: [
          { label: "these gains", data: [], borderColor: "#d62728", borderWidth: 1.5, pointRadius: 0 },
          { label: "reference", data: [], borderColor: "#1f77b4", borderWidth: 1, pointRadius: 0, borderDash: [4, 3] } ] },
        options: { animation: false, parsing: false, normalized: true, responsive: true, maintainAspectRatio: false,
                   plugins: { title: { display: true, text: (what === "e" ? "error e [rad], " : "torque [N m], ") + joint } },
                   scales: { x: { type: "linear", title: { display: true, text: "t [s]" } } } }
      });
      state.charts.push({ chart, joint: j, what });
    }
  });
}

function points(trace, what, j) { return trace.t.map((t, k) => ({ x: t, y: trace[what][j][k] })); }

function draw(res) {
  const ref = state.reference[state.controller];
  for (const { chart, joint, what } of state.charts) {
    chart.data.datasets[0].data = points(res.trace, what, joint);
    if (chart.$armtuneRef !== state.controller) {
      chart.data.datasets[1].data = points(ref.trace, what, joint);
      chart.$armtuneRef = state.controller;
    }
    chart.update("none");
  }
  const body = document.querySelector("#metrics tbody");
  body.innerHTML = "";
  const m = res.simulate.metrics, r = ref.simulate.metrics;
  for (const key of Object.keys(m)) {
    const tr = document.createElement("tr");
    tr.dataset.metric = key;
    for (const text of [key, fmt(m[key]), fmt(r[key])]) {
      const td = document.createElement("td");
      td.textContent = text;
      tr.append(td);
    }
    body.append(tr);
  }
  document.getElementById("reflabel").textContent = current().reference_label + " gains";
}

async function simulate() {
  if (state.pending) { state.again = true; return; }
  state.pending = true;
  const startedAt = state.changeAt;
  try {
    state.requests++;
    const want = !(state.controller in state.reference);
    const body = { controller: state.controller, reference: want };
    if (state.exact) body.gains = state.exact; else body.x = state.x;
    const res = await api("api/simulate", body);
    if (want) state.reference[state.controller] = res.reference;
    state.last = res;
    draw(res);
    if (startedAt !== null) state.redrawMs.push(performance.now() - startedAt);
    state.responses++;
    document.getElementById("status").textContent =
      res.simulate.diverged ? "diverged" : `simulated (${res.simulate.rhs_evals} right-hand sides)`;
  } catch (err) {
    document.getElementById("status").textContent = "error: " + err.message;
  }
  state.pending = false;
  if (state.again) { state.again = false; state.changeAt = performance.now(); simulate(); }
}

function changed() { state.exact = null; state.changeAt = performance.now(); simulate(); }

// Tune: started on the server, its progress read from the event stream, the
// result loaded into the sliders and simulated with its exact gains.
function setSliders(x) {
  const c = current();
  c.names.forEach((name, i) => {
    state.x[i] = x[i];
    document.getElementById("slider-" + name).value = x[i];
    document.getElementById("value-" + name).value = Number(gainValue(c, i, x[i]).toPrecision(6));
  });
}

async function tune() {
  const body = { controller: state.controller, max_evals: Number(document.getElementById("max-evals").value) };
  const seed = document.getElementById("seed").value;
  if (seed !== "") body.seed = Number(seed);
  const status = document.getElementById("tune-status");
  try {
    await api("api/tune/start", body);
  } catch (err) { status.textContent = "error: " + err.message; return; }
  state.tuneResult = null;
  state.best.data.datasets[0].data = [];
  document.getElementById("stop").disabled = false;
  document.getElementById("save").disabled = true;
  const events = new EventSource("api/tune/events");
  events.onmessage = (msg) => {
    const s = JSON.parse(msg.data);
    status.textContent = `${s.evaluations} / ${s.budget} evaluations, best feasible cost ` +
                         (s.best === null ? "none yet" : s.best.toPrecision(6));
    if (s.best !== null) { state.best.data.datasets[0].data.push({ x: s.evaluations, y: s.best }); state.best.update("none"); }
    if (s.done) {
      events.close();
      document.getElementById("stop").disabled = true;
      if (s.result.error) { status.textContent = "error: " + s.result.error; return; }
      state.tuneResult = s.result;
      status.textContent = `${s.result.evaluations} evaluations, ${s.result.feasible ? "feasible" : "no feasible point"}` +
                           (s.result.interrupted ? " (stopped: the best so far)" : "") + ": loaded into the sliders";
      document.getElementById("save").disabled = false;
      setSliders(s.result.x);
      state.exact = s.result.gains;
      state.changeAt = performance.now();
      simulate();
    }
  };
}

async function save() {
  try {
    const r = await api("api/save", { what: "tune" });
    document.getElementById("tune-status").textContent = "saved " + r.folder;
    state.saved = r.folder;
    document.getElementById("export").disabled = false;
  } catch (err) { document.getElementById("tune-status").textContent = "error: " + err.message; }
}

// Export: the saved report's file for a controller, written beside it by
// the code `armtune export` runs.
async function exportSaved() {
  const status = document.getElementById("export-status");
  try {
    const r = await api("api/export", { format: document.getElementById("export-format").value });
    status.textContent = "wrote " + r.file;
    state.exported = r;
  } catch (err) { status.textContent = "error: " + err.message; }
}

// --- Pareto: a front armtune pareto wrote (listed from the problem's output
// folder) or one run here; a scatter of two chosen metrics with the knee and
// the reference gains marked; a click loads a point's exact gains.
async function listFronts() {
  const r = await api("api/pareto");
  const select = document.getElementById("fronts");
  select.innerHTML = "";
  for (const f of r.fronts) {
    const o = document.createElement("option");
    o.value = f.name;
    o.textContent = f.error ? f.name + " (cannot load)" : `${f.name} (${f.points} points)`;
    o.disabled = !!f.error;
    if (f.error) o.title = f.error;
    select.append(o);
  }
  if (!r.fronts.length) {
    const o = document.createElement("option");
    o.textContent = "no front in " + r.folder;
    o.disabled = true;
    select.append(o);
  }
  document.getElementById("run-front").disabled = !r.can_run;
}

function frontAxes(front) {
  const keys = front.objectives.slice();
  for (const [k, v] of Object.entries(front.points.length ? front.points[0].metrics : {}))
    if (!Array.isArray(v) && !keys.includes(k)) keys.push(k);
  return keys;
}

async function showFront(front) {
  state.front = front;
  state.selectedPoint = null;
  const c = state.problem.controllers.find(x => x.controller === front.controller);
  if (!(front.controller in state.reference)) {  // the reference gains' metrics mark the scatter
    const res = await api("api/simulate", { controller: front.controller, gains: c.reference_gains, reference: true });
    state.reference[front.controller] = res.reference;
  }
  for (const [id, pick] of [["front-x", 0], ["front-y", 1]]) {
    const select = document.getElementById(id);
    select.innerHTML = "";
    for (const k of frontAxes(front)) {
      const o = document.createElement("option");
      o.value = o.textContent = k;
      select.append(o);
    }
    select.value = front.objectives[pick];
  }
  document.getElementById("front-status").textContent =
    `${front.points.length} points (${front.controller}); click one to load its gains`;
  drawFront();
}

function drawFront() {
  const f = state.front;
  if (!f) return;
  const xk = document.getElementById("front-x").value, yk = document.getElementById("front-y").value;
  const at = (m) => ({ x: m[xk], y: m[yk] });
  const pts = f.points.map(p => at(p.metrics));
  const ref = state.reference[f.controller];
  const chart = state.frontChart;
  chart.data.datasets[0].data = pts;
  chart.data.datasets[1].data = f.knee >= 0 ? [pts[f.knee]] : [];
  chart.data.datasets[2].data = ref ? [at(ref.simulate.metrics)] : [];
  chart.data.datasets[3].data = state.selectedPoint === null ? [] : [pts[state.selectedPoint]];
  chart.options.scales.x.title.text = xk;
  chart.options.scales.y.title.text = yk;
  chart.update("none");
}

// Exposed for scripts driving the page (the browser test's screenshot).
state.loadPoint = (k) => loadPoint(k);

async function loadPoint(k) {
  const f = state.front, p = f.points[k];
  if (state.controller !== f.controller) {
    state.controller = f.controller;
    document.getElementById("controller").value = f.controller;
    buildGains();
  }
  setSliders(p.x);
  state.exact = p.gains;
  state.selectedPoint = k;
  drawFront();
  const xk = document.getElementById("front-x").value, yk = document.getElementById("front-y").value;
  document.getElementById("front-status").textContent =
    `point ${k}${k === f.knee ? " (the knee)" : ""}, found by ${p.method}: ${xk} ${fmt(p.metrics[xk])}, ` +
    `${yk} ${fmt(p.metrics[yk])}; its gains are loaded`;
  state.changeAt = performance.now();
  await simulate();
}

async function loadFront() {
  const name = document.getElementById("fronts").value;
  try {
    await showFront(await api("api/pareto/load", { name }));
  } catch (err) { document.getElementById("front-status").textContent = "error: " + err.message; }
}

async function runFront() {
  const status = document.getElementById("front-status");
  const body = { controller: state.controller, pop: Number(document.getElementById("pareto-pop").value),
                 gens: Number(document.getElementById("pareto-gens").value),
                 objectives: document.getElementById("pareto-objectives").value.split(",").map(x => x.trim()) };
  try {
    await api("api/pareto/start", body);
  } catch (err) { status.textContent = "error: " + err.message; return; }
  document.getElementById("save-front").disabled = true;
  document.getElementById("stop").disabled = false;  // stops either search
  const events = new EventSource("api/pareto/events");
  events.onmessage = async (msg) => {
    const s = JSON.parse(msg.data);
    status.textContent = `generation ${s.generation} / ${s.budget}` +
                         (s.hypervolume === null ? "" : `, hypervolume ${s.hypervolume.toPrecision(6)}`);
    if (s.done) {
      events.close();
      document.getElementById("stop").disabled = true;
      if (s.result.error) { status.textContent = "error: " + s.result.error; return; }
      await showFront(s.result.front);
      document.getElementById("save-front").disabled = false;
    }
  };
}

async function saveFront() {
  try {
    const r = await api("api/save", { what: "pareto" });
    document.getElementById("front-status").textContent = "saved " + r.folder;
    state.frontSaved = r.folder;
    await listFronts();
  } catch (err) { document.getElementById("front-status").textContent = "error: " + err.message; }
}

// --- compare: every scenario of the problem's [compare] for these gains,
// beside the problem's own gains (the rows armtune compare starts from).
const COMPARE_METRICS = ["ise", "settling_time", "overshoot_pct", "peak_torque", "chattering_tv"];

async function compare() {
  const status = document.getElementById("compare-status");
  status.textContent = "running";
  const body = { controller: state.controller };
  if (state.exact) body.gains = state.exact; else body.x = state.x;
  try {
    const r = await api("api/compare", body);
    state.compare = r;
    renderCompare(r);
    status.textContent = `${r.scenarios.length} scenarios` + (state.exact ? " (exact gains)" : "");
  } catch (err) { status.textContent = "error: " + err.message; }
}

function renderCompare(r) {
  const head = document.querySelector("#compare thead"), body = document.querySelector("#compare tbody");
  head.innerHTML = body.innerHTML = "";
  const hr = document.createElement("tr");
  for (const text of ["scenario", "metric", ...r.rows.map(x => x.label)]) {
    const th = document.createElement("th");
    th.textContent = text;
    hr.append(th);
  }
  head.append(hr);
  const page = r.rows.length - 1;
  const paper = r.rows.findIndex(x => x.source === "paper" && x.controller === r.rows[page].controller);
  for (const s of r.scenarios) {
    const value = (e, m) => s.monte_carlo ? (e.median ? e.median[m] : null) : (e.ok ? e.metrics[m] : null);
    const shown = COMPARE_METRICS.filter(m => s.results.some(e => value(e, m) !== undefined));
    const lines = shown.map(m => [s.monte_carlo ? m + " (median)" : m, s.results.map(e => value(e, m))]);
    if (s.monte_carlo) lines.push(["settled share", s.results.map(e => e.settled_share)]);
    lines.forEach(([label, values], i) => {
      const tr = document.createElement("tr");
      tr.dataset.scenario = s.name;
      tr.dataset.metric = label;
      const cells = [i === 0 ? s.name : "", label, ...values.map(fmt)];
      cells.forEach((text, k) => {
        const td = document.createElement("td");
        td.textContent = text;
        const v = values[k - 2];
        if (k - 2 === page && paper >= 0 && typeof v === "number" && typeof values[paper] === "number" && label !== "settled share")
          td.className = v < values[paper] ? "better" : v > values[paper] ? "worse" : "";
        if (i === 0) td.title = s.description;
        tr.append(td);
      });
      body.append(tr);
    });
  }
}

async function main() {
  state.problem = await api("api/problem");
  document.getElementById("problem").textContent = state.problem.problem;
  const select = document.getElementById("controller");
  for (const c of state.problem.controllers) {
    const o = document.createElement("option");
    o.value = o.textContent = c.controller;
    select.append(o);
  }
  state.controller = state.problem.controllers[state.problem.controllers.length - 1].controller;
  select.value = state.controller;
  select.addEventListener("change", () => { state.controller = select.value; buildGains(); changed(); });
  document.getElementById("reset").addEventListener("click", () => { buildGains(); changed(); });
  buildGains();
  buildCharts();
  state.best = new Chart(document.getElementById("best"), {
    type: "line", data: { datasets: [{ label: "best feasible cost", data: [], borderColor: "#2ca02c", pointRadius: 0, stepped: true }] },
    options: { animation: false, parsing: false, responsive: true, maintainAspectRatio: false,
               scales: { x: { type: "linear", title: { display: true, text: "evaluations" } } } } });
  document.getElementById("tune").addEventListener("click", tune);
  document.getElementById("stop").addEventListener("click", () => api("api/tune/stop", {}));
  document.getElementById("save").addEventListener("click", save);
  document.getElementById("export").addEventListener("click", exportSaved);
  state.frontChart = new Chart(document.getElementById("front"), {
    type: "scatter",
    data: { datasets: [
      { label: "front", data: [], backgroundColor: "#7f7f7f", pointRadius: 3, pointHitRadius: 6 },
      { label: "knee", data: [], backgroundColor: "#ff7f0e", pointRadius: 7, pointStyle: "rectRot" },
      { label: "reference gains", data: [], backgroundColor: "#1f77b4", pointRadius: 7, pointStyle: "triangle" },
      { label: "loaded", data: [], borderColor: "#d62728", backgroundColor: "rgba(0,0,0,0)", pointRadius: 9, borderWidth: 2 } ] },
    options: { animation: false, responsive: true, maintainAspectRatio: false,
               interaction: { mode: "nearest", intersect: true },
               onClick: (event, elements) => {
                 const e = elements.find(x => x.datasetIndex === 0 || x.datasetIndex === 1);
                 if (e) loadPoint(e.datasetIndex === 1 ? state.front.knee : e.index);
               },
               scales: { x: { type: "linear", title: { display: true, text: "" } },
                         y: { type: "linear", title: { display: true, text: "" } } } } });
  for (const id of ["front-x", "front-y"]) document.getElementById(id).addEventListener("change", drawFront);
  document.getElementById("load-front").addEventListener("click", loadFront);
  document.getElementById("run-front").addEventListener("click", runFront);
  document.getElementById("save-front").addEventListener("click", saveFront);
  document.getElementById("compare-run").addEventListener("click", compare);
  await listFronts();
  state.changeAt = null;
  await simulate();
  state.ready = true;
}
main();
