// The driller's page: strip charts (uPlot), stick-slip panel, solver/pacing health from /diagnostics and
// the advisory line, fed by the Foxglove WebSocket; a bag opened from disk can be scrubbed and replayed
// through the twin against its measured topics. Everything the tests read is on window.dtLive.
"use strict";

const NS = "/drill_twin";
const QUANTITIES = {   // DrillState field -> measured quantity topic (bag/topics.py)
  top_drive_rpm: "top_drive_rpm", bit_rpm: "bit_rpm", surface_torque_nm: "surface_torque",
  bit_torque_nm: "bit_torque", hookload_n: "hookload", wob_n: "wob",
};
const CHARTS = [
  { id: "chart-rpm", title: "RPM", unit: "rpm", scale: 1,
    fields: [["top_drive_rpm", "top drive", "#1f6fd1"], ["bit_rpm", "bit", "#d62b2b"]] },
  { id: "chart-torque", title: "torque", unit: "kN m", scale: 1e-3,
    fields: [["surface_torque_nm", "surface", "#1f6fd1"], ["bit_torque_nm", "bit", "#d62b2b"]] },
  { id: "chart-hookload", title: "hookload", unit: "kN", scale: 1e-3, fields: [["hookload_n", "hookload", "#6b3fa0"]] },
  { id: "chart-wob", title: "WOB", unit: "kN", scale: 1e-3, fields: [["wob_n", "WOB", "#2f8a46"]] },
];
const KINDS = [["twin", null, 1.5], ["measured", [6, 4], 1.2], ["replay", [2, 3], 1.5]];
const MAX_POINTS = 70000;

const live = {
  t: [], cols: {}, measured: {}, sp: {}, lastStamp: null, messages: 0, dirty: false,
};
for (const c of CHARTS) for (const [f] of c.fields) for (const [k] of KINDS) live.cols[`${k}.${f}`] = [];

const dtLive = window.dtLive = {
  mode: "live", draws: 0, drawLog: [], messages: 0, stateMessages: 0, ss: null, ssLog: [], diag: null,
  connected: false, bag: null, bagError: null, cursor: null, replay: null, lastDrawn: {},
};

function el(id) { return document.getElementById(id); }
function fmt(v, d = 2) { return v === null || v === undefined || !isFinite(v) ? "-" : Number(v).toFixed(d); }
function windowS() { return parseFloat(el("window").value); }

// -- charts --------------------------------------------------------------------------------------------
const plots = CHARTS.map((c) => {
  const series = [{ label: "t (s)" }];
  for (const [k, dash, width] of KINDS) {
    for (const [, label, color] of c.fields) {
      series.push({ label: k === "twin" ? label : `${label} (${k})`, stroke: k === "twin" ? color : (k === "measured" ? "#222" : "#e07000"),
                    width, dash: dash || undefined, spanGaps: false, show: k === "twin" });
    }
  }
  const target = el(c.id);
  const plot = new uPlot({
    title: `${c.title} (${c.unit})`, width: Math.max(target.clientWidth - 8, 300), height: 230,
    scales: { x: { time: false } }, series, axes: [{ label: "simulation time (s)" }, { size: 60 }],
    legend: { live: false },
  }, [[], ...series.slice(1).map(() => [])], target);
  return { c, plot };
});
window.addEventListener("resize", () => plots.forEach(({ plot }) => plot.setSize({ width: Math.max(plot.root.parentNode.clientWidth - 8, 300), height: 230 })));

function lowerBound(arr, x) {
  let lo = 0, hi = arr.length;
  while (lo < hi) { const mid = (lo + hi) >> 1; if (arr[mid] < x) lo = mid + 1; else hi = mid; }
  return lo;
}

function drawColumns(t, cols, t0, t1) {
  const i0 = lowerBound(t, t0), i1 = lowerBound(t, t1 + 1e-9);
  const x = t.slice(i0, i1);
  for (const { c, plot } of plots) {
    const data = [x];
    KINDS.forEach(([k], ki) => c.fields.forEach(([f], fi) => {
      const col = cols[`${k}.${f}`] || [];
      const seg = col.length ? col.slice(i0, i1).map((v) => (v === null ? null : v * c.scale)) : x.map(() => null);
      data.push(seg);
      const idx = 1 + ki * c.fields.length + fi;
      const has = seg.some((v) => v !== null);
      if (plot.series[idx].show !== has) plot.setSeries(idx, { show: has });
    }));
    plot.setData(data, false);
    const lo = x.length ? Math.max(t0, Math.min(x[0], t1 - 1e-3)) : t0;   // no empty time before the start
    plot.setScale("x", { min: lo, max: Math.max(t1, lo + 1e-3) });
    if (x.length) {
      const last = {};
      c.fields.forEach(([f]) => { const col = cols[`twin.${f}`]; if (col && col.length) last[f] = col[i1 - 1]; });
      Object.assign(dtLive.lastDrawn, last);
    }
  }
  return x.length;
}

// -- live stream -----------------------------------------------------------------------------------------
function onMessage(topic, msg, logTimeNs) {
  live.messages++;
  dtLive.messages++;
  if (topic === `${NS}/state`) {
    const t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9;
    if (live.t.length && t < live.t[live.t.length - 1]) {   // a new run (stamps restart): start over
      live.t.length = 0;
      for (const k in live.cols) live.cols[k].length = 0;
    }
    live.t.push(t);
    for (const f in QUANTITIES) {
      if (live.cols[`twin.${f}`]) live.cols[`twin.${f}`].push(msg[f]);
      const m = live.measured[QUANTITIES[f]];
      if (live.cols[`measured.${f}`]) live.cols[`measured.${f}`].push(m && m.ns === logTimeNs ? m.v : null);
    }
    if (live.t.length > MAX_POINTS) {
      const cut = live.t.length - MAX_POINTS;
      live.t.splice(0, cut);
      for (const k in live.cols) live.cols[k].splice(0, cut);
    }
    live.lastStamp = t;
    live.dirty = true;
    dtLive.stateMessages++;
  } else if (topic.startsWith(`${NS}/measured/`)) {
    live.measured[topic.slice(NS.length + 10)] = { v: msg.data, ns: logTimeNs };
  } else if (topic.startsWith(`${NS}/cmd/`)) {
    live.sp[topic.slice(NS.length + 5)] = msg.data;
    live.dirty = true;
  } else if (topic === `${NS}/stick_slip`) {
    if (dtLive.mode === "live") showStickSlip(msg);
  } else if (topic === "/diagnostics") {
    showDiagnostics(msg);
  } else if (topic.includes("advisory")) {
    const box = el("advisory");
    box.hidden = false;
    box.textContent = msg.text ?? msg.message ?? msg.data ?? JSON.stringify(msg);
    dtLive.advisory = box.textContent;
  }
}

function showStickSlip(m) {
  const name = m.state_name || ["none", "mild", "severe", "full_stick"][m.state] || "unknown";
  el("ss-panel").className = `panel ss-${name}`;
  el("ss-state").textContent = name.replace("_", " ");
  el("ss-severity").textContent = fmt(m.severity);
  el("ss-period").textContent = m.period_s > 0 ? `${fmt(m.period_s)} s` : "-";
  el("ss-stick").textContent = fmt(m.stick_fraction);
  el("ss-window").textContent = m.window_s > 0 ? `${fmt(m.window_s, 1)} s` : "-";
  dtLive.ss = { state: name, severity: m.severity, period_s: m.period_s, stick_fraction: m.stick_fraction };
  dtLive.ssLog.push({ wall: Date.now(), state: name });
}

function showDiagnostics(msg) {
  const byName = {};
  let level = 0;
  for (const s of msg.status) {
    const key = s.name.split(": ").pop();
    const values = {};
    for (const kv of s.values) values[kv.key] = kv.value;
    byName[key] = { level: s.level, message: s.message, values };
    level = Math.max(level, s.level);
  }
  const p = byName.pacing;
  el("health").className = `panel lvl-${level}`;
  el("health-msg").textContent = p ? p.message : "";
  el("h-rtf").textContent = p && p.values.rtf !== undefined ? fmt(parseFloat(p.values.rtf)) : "-";
  el("h-late").textContent = p && p.values.lateness_p99_ms !== undefined ? `${fmt(parseFloat(p.values.lateness_p99_ms))} ms` : "-";
  el("h-load").textContent = p && p.values.load !== undefined ? `${fmt(100 * parseFloat(p.values.load), 0)} %` : "-";
  el("h-solver").textContent = byName.solver ? byName.solver.message : "-";
  el("h-inputs").textContent = byName.inputs ? byName.inputs.message : "-";
  dtLive.diag = { level, pacing: p ? p.values : null, solver: byName.solver ? byName.solver.message : null };
}

let drawsInSecond = 0, msgsInSecond = 0, secondStart = performance.now();
function drawLive() {
  const now = performance.now();
  if (now - secondStart >= 1000) {
    el("draw-rate").textContent = fmt(drawsInSecond * 1000 / (now - secondStart), 0);
    el("msg-rate").textContent = fmt((dtLive.messages - msgsInSecond) * 1000 / (now - secondStart), 0);
    dtLive.drawRateHz = drawsInSecond * 1000 / (now - secondStart);
    drawsInSecond = 0; msgsInSecond = dtLive.messages; secondStart = now;
  }
  if (dtLive.mode !== "live" || !live.dirty || paused) return;
  live.dirty = false;
  const t1 = live.lastStamp ?? 0;
  drawColumns(live.t, live.cols, t1 - windowS(), t1);
  for (const ch of ["motor_voltage", "rpm", "hook_velocity"]) {
    if (live.sp[ch] !== undefined) el(`sp-${ch}`).textContent = fmt(live.sp[ch], ch === "hook_velocity" ? 4 : 1);
  }
  el("sim-time").textContent = fmt(t1, 2);
  drawsInSecond++;
  dtLive.draws++;
  dtLive.drawLog.push({ wall: Date.now(), t: t1, motor_voltage: live.sp.motor_voltage ?? null,
                        hook_velocity: live.sp.hook_velocity ?? null, bit_rpm: dtLive.lastDrawn.bit_rpm ?? null });
  if (dtLive.drawLog.length > 5000) dtLive.drawLog.splice(0, 1000);
}
setInterval(drawLive, 40);

let paused = false;
el("pause").addEventListener("click", () => { paused = !paused; el("pause").textContent = paused ? "resume" : "pause"; live.dirty = true; });
el("window").addEventListener("change", () => { live.dirty = true; if (dtLive.mode === "bag") drawBag(); });

// -- bags --------------------------------------------------------------------------------------------------
function interpOnto(x, t, v) {
  const out = new Array(x.length).fill(null);
  if (!t || !t.length) return out;
  let j = 0;
  for (let i = 0; i < x.length; i++) {
    const xi = x[i];
    if (xi < t[0] - 1e-9 || xi > t[t.length - 1] + 1e-9) continue;
    while (j < t.length - 2 && t[j + 1] < xi) j++;
    const a = v[j], b = v[Math.min(j + 1, t.length - 1)];
    if (a === null || b === null) continue;
    const dt = t[Math.min(j + 1, t.length - 1)] - t[j];
    out[i] = dt > 0 ? a + (b - a) * Math.min(Math.max((xi - t[j]) / dt, 0), 1) : a;
  }
  return out;
}

const bagView = { x: [], cols: {} };
function loadBag(data) {
  const s = data.series;
  const primary = s[`${NS}/state:bit_rpm`] || Object.values(s).find((v) => v.t.length) || { t: [] };
  const x = primary.t;
  const cols = {};
  for (const f in QUANTITIES) {
    const tw = s[`${NS}/state:${f}`];
    cols[`twin.${f}`] = tw ? interpOnto(x, tw.t, tw.v) : [];
    const me = s[`${NS}/measured/${QUANTITIES[f]}`];
    cols[`measured.${f}`] = me ? interpOnto(x, me.t, me.v) : [];
    cols[`replay.${f}`] = [];
  }
  bagView.x = x;
  bagView.cols = cols;
  bagView.data = data;
  dtLive.bag = { name: data.name, id: data.id, topics: Object.keys(data.topics), t_range_s: data.t_range_s,
                 points: x.length };
  dtLive.bagError = null;
  dtLive.replay = null;
  dtLive.mode = "bag";
  el("mode").textContent = "bag";
  el("bag-error").hidden = true;
  el("bag-controls").hidden = false;
  el("bag-info").textContent = `${data.name}: ${fmt(data.t_range_s[1], 1)} s, ${Object.keys(data.topics).length} topics`;
  el("bag-replay-info").textContent = "";
  el("bag-scrub").value = el("bag-scrub").max;
  drawBag();
}

function drawBag() {
  const x = bagView.x;
  if (!x.length) return;
  const tMin = x[0], tMax = x[x.length - 1], W = windowS();
  const frac = el("bag-scrub").value / el("bag-scrub").max;
  const t1 = Math.min(tMin + W, tMax) + frac * Math.max(tMax - tMin - W, 0);
  dtLive.cursor = t1;
  el("bag-time").textContent = fmt(t1, 2);
  el("sim-time").textContent = fmt(t1, 2);
  dtLive.bagPointsDrawn = drawColumns(x, bagView.cols, t1 - W, t1);
  const st = bagView.data.states;
  const i = lowerBound(st.t, t1 + 1e-9) - 1;
  if (i >= 0) {
    const s = bagView.data.series;
    const at = (f) => { const ser = s[`${NS}/stick_slip:${f}`]; return ser ? ser.v[Math.min(i, ser.v.length - 1)] : null; };
    showStickSlip({ state_name: st.name[i], severity: at("severity"), period_s: at("period_s"),
                    stick_fraction: at("stick_fraction"), window_s: at("window_s") });
  }
  dtLive.draws++;
}

function bagError(text) {
  dtLive.bagError = text;
  el("bag-error").hidden = false;
  el("bag-error").textContent = text;
}

async function openBagResponse(resp) {
  let data;
  try { data = await resp.json(); } catch (e) { return bagError(`the server answered ${resp.status} without JSON`); }
  if (data.error) return bagError(data.error);
  loadBag(data);
}

el("bag-file").addEventListener("change", async (ev) => {
  const file = ev.target.files[0];
  if (!file) return;
  el("bag-info").textContent = `reading ${file.name} ...`;
  const resp = await fetch("api/bag", { method: "POST", headers: { "X-Filename": file.name }, body: file });
  el("bag-info").textContent = "";
  await openBagResponse(resp);
});
el("bag-scrub").addEventListener("input", drawBag);
el("back-live").addEventListener("click", () => {
  dtLive.mode = "live"; el("mode").textContent = "live"; el("bag-controls").hidden = true; live.dirty = true;
});
el("bag-replay").addEventListener("click", async () => {
  el("bag-replay-info").textContent = "replaying ...";
  const resp = await fetch("api/replay", { method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ bag: bagView.data.id, scene: el("bag-scene").value }) });
  const r = await resp.json();
  if (r.error) { el("bag-replay-info").textContent = ""; return bagError(r.error); }
  for (const f in QUANTITIES) {
    if (r.twin[f]) bagView.cols[`replay.${f}`] = interpOnto(bagView.x, r.t, r.twin[f]);
    if (r.measured[f] && !bagView.cols[`measured.${f}`].some((v) => v !== null)) {
      bagView.cols[`measured.${f}`] = interpOnto(bagView.x, r.t, r.measured[f]);
    }
  }
  const parts = Object.entries(r.metrics).map(([k, m]) => `${k} NRMSE ${fmt(m.nrmse, 3)}`);
  el("bag-replay-info").textContent = `${r.scene}: ${parts.join(", ")}`;
  dtLive.replay = { outputs: Object.keys(r.twin), metrics: r.metrics };
  drawBag();
});

// -- start -----------------------------------------------------------------------------------------------
(async () => {
  const cfg = await (await fetch("config.json")).json();
  if (cfg.scene) el("bag-scene").value = cfg.scene;
  const url = cfg.ws_url === "" ? null : (cfg.ws_url || `ws://${location.hostname}:${cfg.ws_port}`);
  if (url) {
    dtLive.client = new FoxgloveLiveClient(url, {
      topics: [`${NS}/state`, `${NS}/stick_slip`, "/diagnostics", `${NS}/cmd/`, `${NS}/measured/`, "advisory"],
      onMessage,
      onStatus: (s) => {
        dtLive.connected = s === "connected";
        el("conn").textContent = s;
        el("conn").className = `badge ${s === "connected" ? "on" : "off"}`;
      },
    });
  } else {
    el("conn").textContent = "no live stream";
  }
  if (cfg.bag) await openBagResponse(await fetch(`api/bag?path=${encodeURIComponent(cfg.bag)}`));
})();
