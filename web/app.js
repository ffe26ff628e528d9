// drivebench-webmon page: telemetry, status and events arrive as JSON over
// the WebSocket /ws (one message per telemetry window, field names as
// `drivebench topic echo <drive>/telemetry` prints them, SI units); the
// operator controls POST to /api/* and show the component's answer.
// window.drivebench exposes what the page received and plotted (the browser
// test compares it with the telemetry on the bus).
"use strict";

const RPM = 60 / (2 * Math.PI);
const MAX_POINTS = 1500;  // 30 s at 50 Hz
const LOCUS_POINTS = 400;

const db = (window.drivebench = { telemetry: [], status: {}, events: [], plots: {}, answers: [], connected: false, run: null });

const rpm = (v) => (v === null || v === undefined ? null : v * RPM);
const same = (v) => (v === undefined ? null : v);

// Each plot: series = [label, colour, value(t)] over sim_time.
const plotDefs = {
  speed: { title: "Speed (rpm)", el: "plot-speed", series: [
    ["reference", "#000", (t) => rpm(t.speed_reference_mean)],
    ["measured (encoder)", "#1f77b4", (t) => rpm(t.speed_measured_mean)],
    ["estimated", "#ff7f0e", (t) => rpm(t.speed_estimated_mean)],
    ["true (emulator)", "#2ca02c", (t) => rpm(t.speed_true_mean)]] },
  torque: { title: "Torque (N m)", el: "plot-torque", series: [
    ["Te true", "#2ca02c", (t) => same(t.torque_true_mean)],
    ["Te estimated", "#ff7f0e", (t) => same(t.torque_estimated_mean)],
    ["load", "#9467bd", (t) => same(t.torque_load_mean)]] },
  current: { title: "Currents (A)", el: "plot-current", series: [
    ["i_a max", "#d62728", (t) => same(t.current_a_max)],
    ["i_a min", "#ff9896", (t) => same(t.current_a_min)],
    ["|i_s| mean", "#1f77b4", (t) => same(t.current_magnitude_mean)]] },
  flux: { title: "Stator flux |psi_s| (Wb)", el: "plot-flux", series: [
    ["|psi_s| mean", "#8c564b", (t) => same(t.flux_magnitude_mean)]] },
  freq: { title: "Stator frequency (Hz) and slip (%)", el: "plot-freq", series: [
    ["f_s", "#17becf", (t) => same(t.stator_frequency_mean)],
    ["slip %", "#e377c2", (t) => (t.slip_mean === null ? null : t.slip_mean * 100), "pct"]] },
};

function makePlot(key, def) {
  const data = [[]].concat(def.series.map(() => []));
  const scales = { x: { time: false } };
  const axes = [{ label: "sim time (s)" }, {}];
  if (def.series.some((s) => s[3])) { scales.pct = {}; axes.push({ scale: "pct", side: 1, grid: { show: false } }); }
  const opts = {
    title: def.title, width: 460, height: 220, scales, axes,
    series: [{ label: "t (s)" }].concat(def.series.map((s) => ({ label: s[0], stroke: s[1], width: 1.5, scale: s[3] || "y" }))),
  };
  const u = new uPlot(opts, data, document.getElementById(def.el));
  db.plots[key] = { uplot: u, data, def };
}

function makeLocus() {
  const data = [null, [[], []]];
  const opts = {
    mode: 2, title: "Stator flux locus (Wb)", width: 460, height: 220,
    scales: { x: { time: false, auto: true }, y: { auto: true } },
    axes: [{ label: "psi_alpha" }, { label: "psi_beta" }],
    series: [{}, { label: "psi_s", stroke: "#8c564b", fill: null, points: { show: true, size: 3 },
                   facets: [{ scale: "x", auto: true }, { scale: "y", auto: true }] }],
  };
  try {
    const u = new uPlot(opts, data, document.getElementById("plot-locus"));
    db.plots.locus = { uplot: u, data };
  } catch (e) {
    document.getElementById("plot-locus").textContent = "locus plot unavailable: " + e;
  }
}

for (const [k, d] of Object.entries(plotDefs)) makePlot(k, d);
makeLocus();

let redrawPending = false;
function scheduleRedraw() {
  if (redrawPending) return;
  redrawPending = true;
  requestAnimationFrame(() => {
    redrawPending = false;
    for (const p of Object.values(db.plots)) p.uplot.setData(p.data);
  });
}

function onTelemetry(t) {
  db.telemetry.push(t);
  if (db.telemetry.length > MAX_POINTS) db.telemetry.shift();
  for (const p of Object.values(db.plots)) {
    if (!p.def) continue;
    p.data[0].push(t.sim_time);
    p.def.series.forEach((s, i) => p.data[i + 1].push(s[2](t)));
    if (p.data[0].length > MAX_POINTS) p.data.forEach((a) => a.shift());
  }
  const l = db.plots.locus;
  if (l && t.psi_alpha !== null && t.psi_beta !== null) {
    l.data[1][0].push(t.psi_alpha);
    l.data[1][1].push(t.psi_beta);
    if (l.data[1][0].length > LOCUS_POINTS) { l.data[1][0].shift(); l.data[1][1].shift(); }
  }
  document.getElementById("simtime").textContent = "t = " + t.sim_time.toFixed(3) + " s";
  document.getElementById("seq").textContent = "seq " + t.first_seq + ".." + t.last_seq + " (" + t.samples + " samples)";
  const inv = document.getElementById("inverter");
  inv.textContent = "inverter " + (t.inverter_enabled ? "on" : "off") + (t.faults ? ", faults 0x" + t.faults.toString(16) : "");
  inv.className = t.inverter_enabled && !t.faults ? "ok" : "bad";
  scheduleRedraw();
}

// A new run on the drive: the previous run's health and events are not its own.
function onRun(r) {
  db.run = r.run_id;
  db.status = {};
  db.events = [];
  document.querySelector("#health tbody").innerHTML = "";
  document.getElementById("events").innerHTML = "";
  const el = document.getElementById("run");
  if (el) el.textContent = "run " + r.run_id;
}

function onStatus(s) {
  db.status[s.node] = s;
  const body = document.querySelector("#health tbody");
  body.innerHTML = "";
  for (const n of Object.keys(db.status).sort()) {
    const x = db.status[n];
    const tr = document.createElement("tr");
    tr.id = "health-" + n;
    for (const [v, cls] of [[n], [x.state, "state-" + x.state], [x.last_seq], [x.late_commands], [x.faults]]) {
      const td = document.createElement("td");
      td.textContent = v;
      if (cls) td.className = cls;
      tr.appendChild(td);
    }
    tr.title = x.detail;
    body.appendChild(tr);
  }
}

function onEvent(e) {
  db.events.push(e);
  const li = document.createElement("li");
  li.className = "sev-" + e.severity;
  li.textContent = `[${e.severity}] ${e.node} #${e.code} at seq ${e.seq}: ${e.text}`;
  const list = document.getElementById("events");
  list.insertBefore(li, list.firstChild);
}

function connect() {
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
  const link = document.getElementById("link");
  ws.onopen = () => { db.connected = true; link.textContent = "connected"; link.className = "ok"; };
  ws.onclose = () => {
    db.connected = false; link.textContent = "disconnected (retrying)"; link.className = "bad";
    setTimeout(connect, 1000);
  };
  ws.onmessage = (m) => {
    const x = JSON.parse(m.data);
    if (x.type === "telemetry") onTelemetry(x);
    else if (x.type === "status") onStatus(x);
    else if (x.type === "event") onEvent(x);
    else if (x.type === "run") onRun(x);
    else if (x.type === "hello") document.getElementById("drive").textContent = x.drive + " (domain " + x.domain + ")";
  };
}
connect();

// Operator controls: each answer (accepted / refused with the reason) is shown next to the control.
async function request(path, params, answerEl, kind) {
  const el = document.getElementById(answerEl);
  el.textContent = "waiting for the answer...";
  el.className = "answer";
  let a;
  try {
    const r = await fetch(path + "?" + new URLSearchParams(params), { method: "POST" });
    a = await r.json();
  } catch (e) {
    a = { ok: false, text: "request failed: " + e };
  }
  a.kind = kind;
  db.answers.push(a);
  el.textContent = a.text;
  el.className = "answer " + (a.ok ? "ok" : "bad");
}

document.getElementById("ref-form").onsubmit = (ev) => {
  ev.preventDefault();
  request("/api/ref", { rpm: document.getElementById("ref-rpm").value, ramp: document.getElementById("ref-ramp").value || "0" }, "ref-answer", "ref");
};
document.getElementById("param-form").onsubmit = (ev) => {
  ev.preventDefault();
  const target = document.getElementById("param-target").value;
  const dot = target.indexOf(".");
  request("/api/param", { node: dot > 0 ? target.slice(0, dot) : target, name: dot > 0 ? target.slice(dot + 1) : "",
                          value: document.getElementById("param-value").value }, "param-answer", "param");
};
document.getElementById("fault-form").onsubmit = (ev) => {
  ev.preventDefault();
  request("/api/fault_reset", {}, "fault-answer", "fault");
};
