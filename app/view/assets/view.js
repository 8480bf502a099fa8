"use strict";
// bnet view: draws a recorded run at one instant; the slider and the play button move it.
(function () {
  const run = JSON.parse(document.getElementById("run-data").textContent);
  const FONT = '12px "DejaVu Sans", Helvetica, Arial, sans-serif';
  const COLORS = { wall: "#59626e", box: "#b08a5e", post: "#8a8f96", target: "#1f9d55",
                   path: "#c7ccd4", travelled: "#3b6fd4", robot: "#d4332a", person: "#2f6fb0",
                   request: "#d4332a", finish: "#1f9d55", fail: "#111111", step: "#3b6fd4" };
  const slider = document.getElementById("time");
  const clock = document.getElementById("clock");
  const playButton = document.getElementById("play");
  const speed = document.getElementById("speed");
  let now = 0;
  let playing = false;
  let lastFrameTime = null;
  const images = new Map();

  // The last entry whose time is at or before t (entries sorted by time; key picks the time).
  function at(list, t, key) {
    let low = 0, high = list.length - 1, found = -1;
    while (low <= high) {
      const middle = (low + high) >> 1;
      if (key(list[middle]) <= t + 1e-9) { found = middle; low = middle + 1; } else { high = middle - 1; }
    }
    return found < 0 ? null : list[found];
  }

  // ------------------------------------------------------------------ map
  const map = document.getElementById("map");
  const mapContext = map.getContext("2d");
  const [xmin, ymin, xmax, ymax] = run.world.bounds;
  const margin = 14;
  const scale = Math.min((map.width - 2 * margin) / (xmax - xmin),
                         (map.height - 2 * margin) / (ymax - ymin));
  function toPixel(x, y) {
    return [margin + (x - xmin) * scale, map.height - margin - (y - ymin) * scale];
  }

  function drawWorld(g) {
    g.fillStyle = "#fbfbfa";
    g.fillRect(0, 0, map.width, map.height);
    g.lineCap = "round";
    for (const wall of run.world.walls) {
      const [x0, y0] = toPixel(...wall.start), [x1, y1] = toPixel(...wall.end);
      g.strokeStyle = COLORS.wall;
      g.lineWidth = Math.max(2, wall.thickness * scale);
      g.beginPath(); g.moveTo(x0, y0); g.lineTo(x1, y1); g.stroke();
    }
    for (const box of run.world.boxes) {
      const [cx, cy] = toPixel(...box.center);
      g.save(); g.translate(cx, cy); g.rotate(-box.yaw);
      g.fillStyle = COLORS.box;
      g.fillRect(-box.size[0] * scale / 2, -box.size[1] * scale / 2, box.size[0] * scale, box.size[1] * scale);
      g.restore();
    }
    for (const cylinder of run.world.cylinders) {
      const [cx, cy] = toPixel(...cylinder.center);
      g.fillStyle = COLORS.post;
      g.beginPath(); g.arc(cx, cy, Math.max(2, cylinder.radius * scale), 0, 2 * Math.PI); g.fill();
    }
    g.font = FONT;
    for (const target of run.world.targets) {
      const [cx, cy] = toPixel(...target.position);
      g.fillStyle = COLORS.target;
      g.beginPath(); g.arc(cx, cy, 5, 0, 2 * Math.PI); g.fill();
      g.fillText(target.name, cx + 7, cy - 6);
    }
  }

  function robotPose(t) {
    return at(run.poses, t, (pose) => pose[0]) || run.poses[0] || null;
  }

  function drawMap(t) {
    const g = mapContext;
    drawWorld(g);
    g.lineWidth = 1.5;
    for (const [style, until] of [[COLORS.path, Infinity], [COLORS.travelled, t]]) {
      g.strokeStyle = style;
      g.beginPath();
      let started = false;
      for (const pose of run.poses) {
        if (pose[0] > until) break;
        const [px, py] = toPixel(pose[1], pose[2]);
        if (started) { g.lineTo(px, py); } else { g.moveTo(px, py); started = true; }
      }
      g.stroke();
    }
    const crowd = at(run.people, t, (entry) => entry[0]);
    g.font = FONT;
    for (const person of crowd ? crowd[1] : []) {
      const [px, py] = toPixel(person.x, person.y);
      g.fillStyle = COLORS.person;
      g.beginPath(); g.arc(px, py, Math.max(4, 0.25 * scale), 0, 2 * Math.PI); g.fill();
      g.fillStyle = "#1d2430";
      g.fillText(`${person.name} ${person.posture}`, px + 8, py + 4);
    }
    const pose = robotPose(t);
    if (pose) {
      const [px, py] = toPixel(pose[1], pose[2]);
      const size = Math.max(7, 0.3 * scale);
      g.save(); g.translate(px, py); g.rotate(-pose[3]);
      g.fillStyle = COLORS.robot;
      g.beginPath(); g.moveTo(size, 0); g.lineTo(-size * 0.7, size * 0.6); g.lineTo(-size * 0.7, -size * 0.6);
      g.closePath(); g.fill();
      g.restore();
    }
  }

  // ------------------------------------------------------------------ camera
  const camera = document.getElementById("camera");
  const cameraContext = camera.getContext("2d");
  const note = document.getElementById("frame-note");
  const cameraScale = camera.width / run.camera.width;

  function drawBoxes(g, boxes) {
    g.lineWidth = 2;
    g.font = FONT;
    for (const item of boxes) {
      const [x0, y0, x1, y1] = item.box.map((v) => v * cameraScale);
      g.strokeStyle = "#f2c811";
      g.strokeRect(x0, y0, x1 - x0, y1 - y0);
      const width = g.measureText(item.label).width + 6;
      g.fillStyle = "#f2c811";
      g.fillRect(x0, Math.max(0, y0 - 16), width, 16);
      g.fillStyle = "#000";
      g.fillText(item.label, x0 + 3, Math.max(12, y0 - 4));
    }
  }

  function drawCamera(t) {
    const g = cameraContext;
    g.fillStyle = "#2a2f36";
    g.fillRect(0, 0, camera.width, camera.height);
    const frame = at(run.frames, t, (f) => f.t);
    if (frame) {
      let image = images.get(frame.t);
      if (!image) {
        image = new Image();
        image.onload = () => { if (Math.abs(now - t) < 1e-9) drawCamera(now); };
        image.src = frame.src;
        images.set(frame.t, image);
      }
      if (image.complete && image.naturalWidth) g.drawImage(image, 0, 0, camera.width, camera.height);
      drawBoxes(g, frame.boxes);
      note.textContent = `frame at ${frame.t.toFixed(1)} s`;
      return;
    }
    const seen = at(run.detections, t, (d) => d[0]);
    drawBoxes(g, seen ? seen[1] : []);
    note.textContent = run.camera.recorded ? "no frame yet"
      : (seen ? `detections at ${seen[0].toFixed(1)} s (frames not recorded: --record light)`
              : "frames not recorded (--record light)");
  }

  // ------------------------------------------------------------------ runtime
  function showState(t) {
    const state = at(run.states, t, (s) => s.t);
    const text = (id, value) => { document.getElementById(id).textContent = value; };
    text("current", state && state.current ? state.current : "-");
    text("step", state && state.step ? state.step : "-");
    text("queue", state && state.queue.length ? state.queue.join(", ") : "-");
    text("attention", state ? (state.attention.user ? `${state.attention.mode} ${state.attention.user}` : state.attention.mode) : "-");
    const row = at(run.bac, t, (b) => b.t);
    text("fusion", row && row.fusion ? `${row.fusion}: ${row.bits} (${row.bac})` : "");
    const table = document.getElementById("bac");
    table.replaceChildren();
    if (!row || !row.fusion) return;
    const head = table.insertRow();
    for (const label of ["behavior", "applies", "weight"]) {
      const cell = document.createElement("th"); cell.textContent = label; head.appendChild(cell);
    }
    row.behaviors.forEach((behavior, index) => {
      const line = table.insertRow();
      if (row.bits[index] !== "1") line.className = "off";
      for (const value of [behavior, row.bits[index] === "1" ? "yes" : "no", row.weights[index].toFixed(2)]) {
        line.insertCell().textContent = value;
      }
    });
  }

  // ------------------------------------------------------------------ timeline
  const timelineCanvas = document.getElementById("timeline");
  const timelineContext = timelineCanvas.getContext("2d");
  const tasks = run.timeline.tasks;
  const left = 70, right = 20, top = 26, bottom = 30;
  const rowHeight = (timelineCanvas.height - top - bottom) / Math.max(1, tasks.length);
  const minutes = run.end >= 120;
  const timeX = (t) => left + (timelineCanvas.width - left - right) * (run.end > 0 ? t / run.end : 0);
  const rowY = (task) => top + rowHeight * (tasks.indexOf(task) + 0.5);

  function marker(g, kind, x, y) {
    g.fillStyle = COLORS[kind];
    if (kind === "step") {
      g.beginPath(); g.moveTo(x, y - 13); g.lineTo(x - 5, y - 5); g.lineTo(x + 5, y - 5); g.closePath(); g.fill();
    } else if (kind === "fail") {
      g.strokeStyle = COLORS.fail; g.lineWidth = 2;
      g.beginPath(); g.moveTo(x - 5, y - 5); g.lineTo(x + 5, y + 5); g.moveTo(x + 5, y - 5); g.lineTo(x - 5, y + 5); g.stroke();
    } else {
      g.fillRect(x - 5, y - 5, 10, 10);
    }
  }

  function drawTimeline(t) {
    const g = timelineContext;
    g.fillStyle = "#fff";
    g.fillRect(0, 0, timelineCanvas.width, timelineCanvas.height);
    g.font = FONT;
    g.textBaseline = "middle";
    const axisY = timelineCanvas.height - bottom;
    g.strokeStyle = "#e3e7ec"; g.lineWidth = 1; g.fillStyle = "#5a6472";
    const unit = minutes ? 60 : 1;
    const span = run.end / unit;
    const stepSize = [1, 2, 5, 10, 15, 30, 60].find((s) => span / s <= 12) || 120;
    for (let value = 0; value <= span + 1e-9; value += stepSize) {
      const x = timeX(value * unit);
      g.beginPath(); g.moveTo(x, top - 6); g.lineTo(x, axisY); g.stroke();
      g.fillText(String(value), x - 4, axisY + 10);
    }
    g.fillText(minutes ? "time (min)" : "time (s)", timelineCanvas.width - right - 60, axisY + 22);
    tasks.forEach((task) => { g.fillStyle = "#1d2430"; g.fillText(task, 10, rowY(task)); });
    g.strokeStyle = "#1d2430"; g.lineWidth = 3;
    for (const [task, start, end] of run.timeline.runs) {
      if (!tasks.includes(task)) continue;
      g.beginPath(); g.moveTo(timeX(start), rowY(task)); g.lineTo(timeX(end), rowY(task)); g.stroke();
    }
    // Squares first, step triangles after and above them: a step achieved with its task's
    // completion stays visible.
    const order = { request: 0, finish: 0, fail: 0, step: 1 };
    const marks = run.timeline.marks.filter((m) => tasks.includes(m.task))
      .sort((a, b) => order[a.kind] - order[b.kind]);
    for (const mark of marks) {
      const x = timeX(mark.t), y = rowY(mark.task);
      marker(g, mark.kind, x, y);
      if (mark.kind === "step") { g.fillStyle = COLORS.step; g.fillText(String(mark.step), x - 3, y - 19); }
    }
    let legendX = left;
    for (const [kind, label] of [["request", "request"], ["finish", "finished"], ["fail", "failed"], ["step", "step achieved"]]) {
      marker(g, kind, legendX + 6, 12 + (kind === "step" ? 8 : 0));
      g.fillStyle = "#1d2430"; g.fillText(label, legendX + 16, 12);
      legendX += g.measureText(label).width + 40;
    }
    const x = timeX(t);
    g.strokeStyle = COLORS.robot; g.lineWidth = 1.5;
    g.beginPath(); g.moveTo(x, top - 6); g.lineTo(x, axisY); g.stroke();
  }

  // ------------------------------------------------------------------ time
  function setTime(t) {
    now = Math.max(0, Math.min(run.end, Number(t)));
    slider.value = String(now);
    clock.textContent = `${now.toFixed(1)} s`;
    drawMap(now);
    drawCamera(now);
    showState(now);
    drawTimeline(now);
  }

  function animate(stamp) {
    if (!playing) return;
    if (lastFrameTime !== null) {
      const next = now + (stamp - lastFrameTime) / 1000 * Number(speed.value);
      setTime(next);
      if (next >= run.end) { setPlaying(false); return; }
    }
    lastFrameTime = stamp;
    requestAnimationFrame(animate);
  }

  function setPlaying(on) {
    playing = on;
    lastFrameTime = null;
    playButton.innerHTML = on ? "&#10074;&#10074; pause" : "&#9654; play";
    if (on) {
      if (now >= run.end) setTime(0);
      requestAnimationFrame(animate);
    }
  }

  document.getElementById("title").textContent = run.title;
  slider.max = String(run.end);
  slider.addEventListener("input", () => setTime(slider.value));
  playButton.addEventListener("click", () => setPlaying(!playing));
  // For tests and for the console: where the robot is drawn at the current instant.
  window.bnetView = {
    setTime,
    time: () => now,
    robotWorld: () => { const p = robotPose(now); return p ? [p[1], p[2]] : null; },
    robotPixel: () => { const p = robotPose(now); return p ? toPixel(p[1], p[2]) : null; },
  };
  setTime(0);
})();
