// The replay of report.html: the run's frames (embedded as JSON in #replay-data) drawn on a
// <canvas>, with a time slider, play/pause and speed, hover/click details and a linked plot of
// ||e_p|| per follower. Vanilla JS, no library, no network. The state of the current frame is
// kept on window.replay (the browser test reads it back).
(function () {
  "use strict";
  var T0 = performance.now(); // ms since navigation start, when the viewer starts
  var D = JSON.parse(document.getElementById("replay-data").textContent);
  var T1 = performance.now();
  var n = D.names.length, F = D.t.length;
  var arena = document.getElementById("replay-arena"), plot = document.getElementById("replay-plot");
  var slider = document.getElementById("replay-slider"), play = document.getElementById("replay-play");
  var speed = document.getElementById("replay-speed"), timeEl = document.getElementById("replay-time");
  var info = document.getElementById("replay-info"), notes = document.getElementById("replay-notes");
  var ax = arena.getContext("2d"), px = plot.getContext("2d");
  var FLAGS = [[1, "u bounded (u_max)"], [2, "a clipped (a_max)"], [4, "omega clipped (omega_max)"], [8, "v guard (|v| < v_min)"]];
  var TRAIL = n <= 50 ? F : 30; // frames of trail behind each robot (shorter for large runs)

  /** Value of per-frame field `f` for robot `i` at frame `k` (null in JSON: NaN). */
  function at(f, k, i) { var v = D[f][k * n + i]; return v === null ? NaN : v; }

  // Per robot: the certificate's tube radius (sampled bound, else the continuous one).
  var fol = new Array(n).fill(null);
  D.followers.forEach(function (f) { fol[f.robot] = f; });
  function tube(i) { var f = fol[i]; return f ? (f.sampled_bound != null ? f.sampled_bound : f.bound) : null; }

  // --- the arena's view: every position of the run and the reference's path, equal scales ---
  var xmin = Infinity, xmax = -Infinity, ymin = Infinity, ymax = -Infinity;
  function grow(x, y) {
    if (!isFinite(x) || !isFinite(y)) return;
    xmin = Math.min(xmin, x); xmax = Math.max(xmax, x); ymin = Math.min(ymin, y); ymax = Math.max(ymax, y);
  }
  for (var k = 0; k < F; k++) for (var i = 0; i < n; i++) grow(at("x", k, i), at("y", k, i));
  D.reference.forEach(function (p) { grow(p[0], p[1]); });
  var pad = Math.max.apply(null, D.length.concat([0.1])) * 1.5;
  if (!isFinite(xmin)) { xmin = ymin = -1; xmax = ymax = 1; }
  var whole = [xmin - pad, xmax + pad, ymin - pad, ymax + pad];
  var W = arena.width, H = arena.height, scale = 1, ox = 0, oy = 0;
  var viewSel = document.getElementById("replay-view");
  /** The view of frame k: the whole run, or (follow) the robots and desired positions now. */
  function setView(k) {
    var b = whole;
    if (viewSel.value === "follow") {
      xmin = ymin = Infinity; xmax = ymax = -Infinity;
      for (var i = 0; i < n; i++) {
        grow(at("x", k, i), at("y", k, i));
        if (D.leader[i] >= 0) grow(at("x", k, i) - at("ex", k, i), at("y", k, i) - at("ey", k, i));
      }
      if (isFinite(xmin)) {
        var p = pad + 0.1 * Math.max(xmax - xmin, ymax - ymin);
        b = [xmin - p, xmax + p, ymin - p, ymax + p];
      }
    }
    xmin = b[0]; xmax = b[1]; ymin = b[2]; ymax = b[3];
    scale = Math.min(W / (xmax - xmin), H / (ymax - ymin));
    ox = (W - scale * (xmax - xmin)) / 2; oy = (H - scale * (ymax - ymin)) / 2;
  }
  /** World (m) to canvas pixels; y up. */
  function sx(x) { return ox + (x - xmin) * scale; }
  function sy(y) { return H - oy - (y - ymin) * scale; }

  var state = { frame: 0, playing: false, selected: -1, hover: -1 };

  function drawArena() {
    var k = state.frame;
    ax.clearRect(0, 0, W, H);
    ax.fillStyle = "#fafafa"; ax.fillRect(0, 0, W, H);
    // The reference's path.
    ax.strokeStyle = "#bbb"; ax.lineWidth = 1; ax.setLineDash([4, 4]); ax.beginPath();
    D.reference.forEach(function (p, j) { if (j === 0) ax.moveTo(sx(p[0]), sy(p[1])); else ax.lineTo(sx(p[0]), sy(p[1])); });
    ax.stroke(); ax.setLineDash([]);
    // Trails.
    ax.strokeStyle = "rgba(40,90,200,0.35)"; ax.beginPath();
    for (var i = 0; i < n; i++) {
      for (var j = Math.max(0, k - TRAIL); j <= k; j++) {
        var X = sx(at("x", j, i)), Y = sy(at("y", j, i));
        if (j === Math.max(0, k - TRAIL)) ax.moveTo(X, Y); else ax.lineTo(X, Y);
      }
    }
    ax.stroke();
    // Footprints: length x width rotated by theta, with a heading tick.
    for (i = 0; i < n; i++) {
      var cx = sx(at("x", k, i)), cy = sy(at("y", k, i)), th = at("theta", k, i);
      var L = Math.max(D.length[i] * scale, 3), Wd = Math.max(D.width[i] * scale, 2);
      ax.save(); ax.translate(cx, cy); ax.rotate(-th);
      ax.fillStyle = D.leader[i] < 0 ? "rgba(200,60,30,0.8)" : "rgba(30,80,200,0.7)";
      if (i === state.selected || i === state.hover) ax.fillStyle = "rgba(250,160,0,0.95)";
      ax.fillRect(-L / 2, -Wd / 2, L, Wd);
      ax.strokeStyle = "#000"; ax.beginPath(); ax.moveTo(0, 0); ax.lineTo(L * 0.75, 0); ax.stroke();
      ax.restore();
    }
    // Links follower -> leader, desired positions and the error tubes.
    for (i = 0; i < n; i++) {
      var l = D.leader[i]; if (l < 0) continue;
      var x = at("x", k, i), y = at("y", k, i), dx = x - at("ex", k, i), dy = y - at("ey", k, i);
      ax.strokeStyle = "rgba(120,120,120,0.6)"; ax.beginPath();
      ax.moveTo(sx(at("x", k, l)), sy(at("y", k, l))); ax.lineTo(sx(x), sy(y)); ax.stroke();
      var r = tube(i);
      if (r != null) {
        ax.strokeStyle = "rgba(0,150,0,0.8)"; ax.beginPath();
        ax.arc(sx(dx), sy(dy), Math.max(r * scale, 1.5), 0, 2 * Math.PI); ax.stroke();
      }
      ax.fillStyle = "#090"; ax.fillRect(sx(dx) - 1.5, sy(dy) - 1.5, 3, 3);
    }
    // Contacts and the closest approach: the pair's midpoint, from their time on.
    function mark(e, color, label) {
      if (D.t[k] < e.t) return;
      var j = frameAt(e.t), a = e.pair[0], b = e.pair[1];
      var mx = (at("x", j, a) + at("x", j, b)) / 2, my = (at("y", j, a) + at("y", j, b)) / 2;
      ax.strokeStyle = color; ax.lineWidth = 2; ax.beginPath();
      ax.moveTo(sx(mx) - 5, sy(my) - 5); ax.lineTo(sx(mx) + 5, sy(my) + 5);
      ax.moveTo(sx(mx) + 5, sy(my) - 5); ax.lineTo(sx(mx) - 5, sy(my) + 5); ax.stroke(); ax.lineWidth = 1;
      ax.fillStyle = color; ax.font = "11px sans-serif"; ax.fillText(label, sx(mx) + 7, sy(my) - 7);
    }
    D.collisions.forEach(function (c) { mark(c, "#d00", "contact t=" + c.t.toFixed(2)); });
    if (D.closest) mark(D.closest, "#a0a", "closest " + D.closest.value.toFixed(4) + " m");
    ax.fillStyle = "#333"; ax.font = "12px sans-serif";
    ax.fillText("t = " + D.t[k].toFixed(2) + " s   (scale: 1 m = " + scale.toFixed(1) + " px)", 8, 16);
  }

  /** The frame nearest time t. */
  function frameAt(t) {
    var best = 0;
    for (var j = 1; j < F; j++) if (Math.abs(D.t[j] - t) < Math.abs(D.t[best] - t)) best = j;
    return best;
  }

  function epNorm(k, i) { return Math.hypot(at("ex", k, i), at("ey", k, i)); }

  // --- the linked plot: ||e_p|| per follower on a linear axis scaled to the steady state ---
  var PL = 70, PR = 10, PT = 20, PB = 30, PW = plot.width, PH = plot.height;
  var tmax = F ? D.t[F - 1] : 1, ymaxPlot = 1e-3;
  /** The follower whose bounds the plot shows: the selected one, else the first. */
  function focus() { return state.selected >= 0 && fol[state.selected] ? fol[state.selected] : D.followers[0]; }
  /** The plot's linear axis: 1.3 x the focused follower's bounds and its steady-window error. */
  function scalePlot(f) {
    var m = 0;
    if (f) {
      [f.bound, f.sampled_bound].forEach(function (b) { if (b != null) m = Math.max(m, b); });
      for (var j = 0; j < F; j++) if (!f.window || D.t[j] >= f.window[0]) {
        var e = epNorm(j, f.robot); if (f.window || m === 0) m = Math.max(m, e || 0);
      }
    }
    ymaxPlot = (m || 1e-3) * 1.3;
  }
  function qx(t) { return PL + (t / (tmax || 1)) * (PW - PL - PR); }
  function qy(v) { return PT + (1 - Math.min(v, ymaxPlot * 1.02) / ymaxPlot) * (PH - PT - PB); }

  function drawPlot() {
    var foc = focus(); scalePlot(foc);
    px.clearRect(0, 0, PW, PH); px.fillStyle = "#fff"; px.fillRect(0, 0, PW, PH);
    var w = foc ? foc.window : null;
    if (w) { px.fillStyle = "#dcf0dc"; px.fillRect(qx(w[0]), PT, qx(w[1]) - qx(w[0]), PH - PT - PB); }
    px.strokeStyle = "#000"; px.strokeRect(PL, PT, PW - PL - PR, PH - PT - PB);
    px.fillStyle = "#333"; px.font = "11px sans-serif";
    for (var g = 0; g <= 4; g++) {
      var v = ymaxPlot * g / 4; px.fillText(v.toExponential(1), 4, qy(v) + 4);
      var tt = tmax * g / 4; px.fillText(tt.toFixed(0) + " s", qx(tt) - 8, PH - 10);
    }
    px.fillText("||e_p|| [m] per follower (blue; " + (foc ? D.names[foc.robot] : "none") +
      " orange, its bounds and steady window; click a robot to choose), linear axis; cursor = slider", PL + 4, 13);
    D.followers.forEach(function (f) {
      if (f === foc) return;
      px.strokeStyle = "rgba(30,80,200,0.6)"; px.beginPath();
      for (var j = 0; j < F; j++) { var X = qx(D.t[j]), Y = qy(epNorm(j, f.robot)); if (j) px.lineTo(X, Y); else px.moveTo(X, Y); }
      px.stroke();
    });
    if (foc) {
      px.strokeStyle = "#f90"; px.lineWidth = 2; px.beginPath();
      for (var j = 0; j < F; j++) { var X = qx(D.t[j]), Y = qy(epNorm(j, foc.robot)); if (j) px.lineTo(X, Y); else px.moveTo(X, Y); }
      px.stroke(); px.lineWidth = 1;
      [[foc.bound, "#d00", "certified bound"], [foc.sampled_bound, "#e80", "sampled bound"]].forEach(function (b) {
        if (b[0] == null) return;
        px.strokeStyle = b[1]; px.setLineDash([6, 3]); px.beginPath();
        px.moveTo(PL, qy(b[0])); px.lineTo(PW - PR, qy(b[0])); px.stroke(); px.setLineDash([]);
        px.fillStyle = b[1]; px.fillText(b[2] + " " + b[0].toExponential(2) + " m", PW - PR - 190, qy(b[0]) - 3);
      });
      // Where the transient comes down across the bound: the bound is for the steady state.
      var bb = tube(foc.robot);
      if (bb != null) {
        for (j = F - 1; j > 0; j--) {
          if (epNorm(j - 1, foc.robot) > bb && epNorm(j, foc.robot) <= bb) {
            px.fillStyle = "#900"; px.fillText("\u2190 the bound is for the steady state (transient above it)", qx(D.t[j]) + 6, PT + 26);
            break;
          }
        }
      }
    }
    // Contacts on the time axis.
    px.strokeStyle = "#d00";
    D.collisions.forEach(function (c) { px.beginPath(); px.moveTo(qx(c.t), PH - PB); px.lineTo(qx(c.t), PH - PB - 8); px.stroke(); });
    px.strokeStyle = "#000"; px.beginPath();
    var cxp = qx(D.t[state.frame] || 0); px.moveTo(cxp, PT); px.lineTo(cxp, PH - PB); px.stroke();
  }

  /** The details of robot i at the current frame. */
  function showInfo(i) {
    if (i < 0) { info.textContent = "Hover or click a robot for its values."; return; }
    var k = state.frame, f = fol[i], fl = at("limited", k, i);
    var flags = FLAGS.filter(function (b) { return fl & b[0]; }).map(function (b) { return b[1]; });
    var s = D.names[i] + " at t = " + D.t[k].toFixed(2) + " s: ||e_p|| = " + epNorm(k, i).toExponential(3) + " m";
    if (f) s += "; bound " + (f.bound != null ? f.bound.toExponential(3) : "none") + " m, sampled " +
      (f.sampled_bound != null ? f.sampled_bound.toExponential(3) : "none") + " m";
    s += "; a = " + at("a", k, i).toExponential(3) + " m/s\u00b2, omega = " + at("omega", k, i).toExponential(3) +
      " rad/s; limits: " + (flags.length ? flags.join(", ") : "none engaged");
    if (D.leader[i] >= 0) s += "; follows " + D.names[D.leader[i]];
    info.textContent = s;
  }

  function setFrame(k) {
    state.frame = Math.max(0, Math.min(F - 1, k | 0));
    slider.value = String(state.frame);
    timeEl.textContent = "t = " + (F ? D.t[state.frame].toFixed(2) : "0") + " s";
    setView(state.frame); drawArena(); drawPlot(); showInfo(state.selected >= 0 ? state.selected : state.hover);
    var R = window.replay; R.frame = state.frame; R.t = D.t[state.frame];
    R.robots = D.names.map(function (nm, i) {
      return { name: nm, x: at("x", state.frame, i), y: at("y", state.frame, i), theta: at("theta", state.frame, i) };
    });
  }

  /** The robot under canvas point (X, Y): inside its footprint, or within 6 px of its centre. */
  function pick(X, Y) {
    var k = state.frame, best = -1, bd = Infinity;
    for (var i = 0; i < n; i++) {
      var dx = X - sx(at("x", k, i)), dy = Y - sy(at("y", k, i)), th = at("theta", k, i);
      var u = dx * Math.cos(th) - dy * Math.sin(th), v = dx * Math.sin(th) + dy * Math.cos(th);
      var inside = Math.abs(u) <= Math.max(D.length[i] * scale / 2, 6) && Math.abs(v) <= Math.max(D.width[i] * scale / 2, 6);
      var d = Math.hypot(dx, dy);
      if (inside && d < bd) { best = i; bd = d; }
    }
    return best;
  }
  function canvasPoint(ev) {
    var r = arena.getBoundingClientRect();
    return [(ev.clientX - r.left) * arena.width / r.width, (ev.clientY - r.top) * arena.height / r.height];
  }
  arena.addEventListener("mousemove", function (ev) {
    var p = canvasPoint(ev), i = pick(p[0], p[1]);
    if (i !== state.hover) { state.hover = i; drawArena(); showInfo(state.selected >= 0 ? state.selected : i); }
  });
  arena.addEventListener("click", function (ev) {
    var p = canvasPoint(ev); state.selected = pick(p[0], p[1]); setFrame(state.frame);
  });
  slider.addEventListener("input", function () { setFrame(+slider.value); });
  viewSel.addEventListener("change", function () { setFrame(state.frame); });

  // Play: advance the simulated time at the chosen speed, one animation frame at a time.
  var last = null, simT = 0;
  function tick(now) {
    if (!state.playing) { last = null; return; }
    if (last !== null) {
      simT += (now - last) / 1000 * (+speed.value);
      var k = state.frame; while (k < F - 1 && D.t[k + 1] <= simT) k++;
      if (k !== state.frame) setFrame(k);
      if (k >= F - 1) { state.playing = false; play.textContent = "play"; }
    }
    last = now;
    if (state.playing) requestAnimationFrame(tick);
  }
  play.addEventListener("click", function () {
    state.playing = !state.playing; play.textContent = state.playing ? "pause" : "play";
    if (state.playing) { if (state.frame >= F - 1) setFrame(0); simT = D.t[state.frame]; requestAnimationFrame(tick); }
  });

  var note = D.collisions.length + " contact(s) in the run (marked at the pair's midpoint: the run records when and which pair, not the contact point); ";
  note += D.closest ? "closest approach " + D.closest.value.toFixed(4) + " m at t = " + D.closest.t.toFixed(2) + " s (marked)."
    : "no pair came closer than " + D.proximity + " m.";
  note += " " + F + " frames of " + n + " robots; the green circle around each desired position (leader + d(t)) is the certified bound (sampled, else continuous).";
  notes.firstChild.textContent = note;

  window.replay = {
    ready: false, frames: F, times: D.t, names: D.names,
    setFrame: setFrame, frameAt: frameAt,
    /** Client (page) coordinates of robot i's centre at the current frame. */
    clientPoint: function (i) {
      var r = arena.getBoundingClientRect(), k = state.frame;
      return { x: r.left + sx(at("x", k, i)) * r.width / arena.width, y: r.top + sy(at("y", k, i)) * r.height / arena.height };
    }
  };
  slider.max = String(Math.max(F - 1, 0));
  setFrame(0);
  // Timings (ms since navigation start): the viewer started, the data parsed, ready.
  window.replay.startMs = T0; window.replay.parsedMs = T1; window.replay.loadMs = performance.now();
  window.replay.ready = true;
})();
