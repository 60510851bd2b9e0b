// armtune serve's page: a slider and a number field per gain (log scale
// where the tuning is), every change simulated by the server (the run
// `armtune simulate` makes) and redrawn with the reference gains beside it.
// Charts: Chart.js (Debian's libjs-chart.js). Nothing is fetched from
// anywhere but this server.
"use strict";
const state = { problem: null, controller: null, x: [], charts: [], pending: false, again: false, reference: {},
                exact: null, best: null, tuneResult: null, saved: null,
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
    const r = await api("api/tune/save", {});
    document.getElementById("tune-status").textContent = "saved " + r.folder;
    state.saved = r.folder;
  } catch (err) { document.getElementById("tune-status").textContent = "error: " + err.message; }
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
  state.changeAt = null;
  await simulate();
  state.ready = true;
}
main();
