// The trace page: one traced frame, iteration by iteration. Everything it
// shows comes from the JSON block above (written by `curvipeel trace`,
// src/harness/trace/page.rs); it requests nothing.
"use strict";
(function () {
  const T = JSON.parse(document.getElementById("trace-data").textContent);
  const LAYERS = [
    ["image", "image"],
    ["ids", "IDs"],
    ["depth", "depth"],
    ["rays", "rays"],
    ["cells", "active cells"],
  ];
  // Columns of a ray record (page.rs, `record_row`).
  const IT = 0, EV = 1, BEFORE = 2, AFTER = 3, SEES = 4, WAITS = 5, REPAIR = 6,
    DIST = 7, DEPTH = 8, OPACITY = 9, SEGMENTS = 10;
  const last = T.frames.length - 1;
  const state = { iteration: 0, layer: "image", ray: null, marks: true };
  const $ = (id) => document.getElementById(id);
  const img = $("layer"), overlay = $("overlay"), slider = $("slider");
  const byPixel = new Map(T.rays.map((r, k) => [r.x + "," + r.y, k]));
  const walk = (anchor) => T.walkthrough + "#" + anchor;
  const link = (anchor, text) =>
    '<a href="' + walk(anchor) + '">' + text + "</a>";
  const esc = (s) => String(s).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
  const pad3 = (n) => String(n).padStart(3, "0");
  const cell = (c) => (c < 0 ? "—" : String(c));
  const rgb = (c) => "rgb(" + c[0] + "," + c[1] + "," + c[2] + ")";
  const colour = new Map(T.legend.map(([name, c]) => [name, c]));
  let timer = null;

  // --- the URL's fragment: #iteration=12&layer=rays&ray=37,33&marks=0
  function readFragment() {
    const p = new URLSearchParams(location.hash.slice(1));
    const it = parseInt(p.get("iteration"), 10);
    if (Number.isInteger(it)) state.iteration = Math.min(Math.max(it, 0), last);
    const layer = p.get("layer");
    if (LAYERS.some(([k]) => k === layer)) state.layer = layer;
    const ray = /^(\d+),(\d+)$/.exec(p.get("ray") || "");
    state.ray = ray ? [parseInt(ray[1], 10), parseInt(ray[2], 10)] : null;
    state.marks = p.get("marks") !== "0";
  }
  function writeFragment() {
    let f = "iteration=" + state.iteration + "&layer=" + state.layer;
    if (state.ray) f += "&ray=" + state.ray[0] + "," + state.ray[1];
    if (!state.marks) f += "&marks=0";
    history.replaceState(null, "", "#" + f);
  }
  function set(change) {
    Object.assign(state, change);
    writeFragment();
    render();
  }

  // --- the controls
  slider.max = String(last);
  slider.addEventListener("input", () => set({ iteration: parseInt(slider.value, 10) }));
  $("layers").innerHTML = LAYERS.map(([k, name]) =>
    '<label><input type="radio" name="layer" value="' + k + '"> ' + name + "</label>").join("");
  for (const r of document.querySelectorAll('input[name="layer"]')) {
    r.addEventListener("change", () => set({ layer: r.value }));
  }
  $("marks").addEventListener("change", (e) => set({ marks: e.target.checked }));
  function step(d) {
    set({ iteration: Math.min(Math.max(state.iteration + d, 0), last) });
  }
  function play() {
    if (timer) {
      clearInterval(timer);
      timer = null;
    } else {
      if (state.iteration === last) set({ iteration: 0 });
      timer = setInterval(() => {
        if (state.iteration >= last) play();
        else step(1);
      }, 400);
    }
    $("play").textContent = timer ? "❚❚ pause" : "▶ play";
  }
  $("play").addEventListener("click", play);
  document.addEventListener("keydown", (e) => {
    if (e.target === slider) return; // the slider steps itself
    if (e.key === "ArrowRight") { step(1); e.preventDefault(); }
    else if (e.key === "ArrowLeft") { step(-1); e.preventDefault(); }
    else if (e.key === " ") { play(); e.preventDefault(); }
  });
  overlay.addEventListener("click", (e) => {
    const x = Math.floor(e.offsetX / T.zoom), y = Math.floor(e.offsetY / T.zoom);
    if (x >= 0 && y >= 0 && x < T.width && y < T.height) set({ ray: [x, y] });
  });
  window.addEventListener("hashchange", () => { readFragment(); render(); });

  // --- what does not change with the iteration
  $("summary").innerHTML =
    "<code>" + esc(T.grid) + "</code>, " + T.width + "×" + T.height + " pixels, repairs: " +
    esc(T.repairs) + ". " + T.iterations + " iterations of rows 10–19, " + T.rendered_cells +
    " rendered cells; " + esc(T.end) + "." +
    (T.chosen.length ? " Chosen rays (<code>--ray</code>, marked ○): " +
      T.chosen.map(([x, y]) => "(" + x + ", " + y + ")").join(", ") + "." : "") +
    " " + link("the-rows", "Figure 6 row by row") + ".";
  $("legend").innerHTML = T.legend.map(([name, c]) =>
    '<span><span class="swatch" style="background:' + rgb(c) + '"></span>' + name + "</span>")
    .join("") + '<span><span class="swatch" style="background:#000"></span>no ray</span>';
  $("recorded").textContent = T.every_ray
    ? "Every ray is recorded for this page: " + T.sizes.rays + " rays, " + T.sizes.records +
      " records (one per ray and iteration until it finished), " + T.sizes.data_kb +
      " kB of the page's data. Click any pixel."
    : "Only the chosen rays (--ray) are recorded: the image has more than " +
      T.every_ray_pixels + " pixels, above which the page keeps no other ray. Trace " +
      "again with --ray X,Y for another pixel.";
  img.style.width = T.width * T.zoom + "px";
  img.style.height = T.height * T.zoom + "px";
  overlay.width = T.width * T.zoom;
  overlay.height = T.height * T.zoom;

  // --- Figure 6's rows for one iteration
  function figure6(c) {
    const ev = (name) => c.events[name] || 0;
    const moved = Object.entries(c.events).map(([name, n]) =>
      '<span class="verdict"><span class="swatch" style="background:' +
      rgb(colour.get(name) || [0, 0, 0]) + '"></span>' + name + " " + n + "</span>").join(", ");
    const repairs = Object.entries(c.repaired_by).map(([name, n]) =>
      "<code>" + name + "</code> moved " + n).join(", ");
    if (c.iteration === 0) {
      return "<ul>" +
        "<li>" + link("row-01", "01") + "–" + link("row-02", "02") +
        ": back-face culling, the outer hull as render list.</li>" +
        "<li>" + link("row-03", "03") + "–" + link("row-06", "06") + ": the hull drawn with IDs (" +
        c.drawn_triangles + " triangles); IDs, depths and values read back.</li>" +
        "<li>" + link("row-07", "07") + ": every pixel that saw a face starts a ray there: " +
        ev("entering") + " rays; the render list is the " + c.active_cells +
        " cells they entered.</li>" +
        "<li>" + link("row-08", "08") + "–" + link("row-09", "09") +
        ": front-face culling, the hull again with GL_GREATER for the re-entries.</li></ul>";
    }
    const next = c.iteration < last ? T.frames[c.iteration + 1].counters.active_cells : 0;
    return "<ul>" +
      "<li>" + link("row-12", "12") + "–" + link("row-16", "16") + ": the exit faces of the " +
      c.active_cells + " active cells drawn (" + c.drawn_triangles +
      " triangles, front-face culling, GL_LESS); IDs, depths and values read back.</li>" +
      "<li>" + link("row-17", "17") + ", what the " + c.rays_before + " rays did: " + moved + ".</li>" +
      (repairs ? "<li>" + link("row-repairs", "repairs") + " (not in the paper): " + repairs + ".</li>" : "") +
      "<li>" + link("row-18", "18") + "–" + link("row-19", "19") + ": " +
      (c.rays_after > 0 && next > 0 ? c.rays_after + " rays go on; the next render list has " + next + " cells."
        : c.rays_after > 0 ? c.rays_after + " rays never finished: the loop stops here."
          : "no ray left: the render list is empty, the loop ends.") + "</li></ul>";
  }
  function counters(c) {
    const sum = (names) => names.reduce((s, n) => s + (c.events[n] || 0), 0);
    const rows = [
      ["active cells", c.active_cells, c.iteration === 0 ? "row-07" : "row-18"],
      ["triangles drawn", c.drawn_triangles, c.iteration === 0 ? "row-03" : "row-12"],
      ["rays before → after", c.rays_before + " → " + c.rays_after, "row-17"],
      ["moving", sum(["moving", "re-entering", "entering"]), "row-17"],
      ["waiting", sum(["waiting", "waiting-tie", "waiting-blind", "waiting-backward", "waiting-behind", "deadlocked"]), "row-17-waits"],
      ["done", sum(["done", "terminated-early", "ended-cycling"]), "row-17"],
      ["repaired", sum(["repaired", "given-up"]), "row-repairs"],
    ];
    return rows.map(([name, v, a]) =>
      '<tr><td>' + link(a, name) + '</td><td class="counter" data-name="' + name + '">' + v + "</td></tr>").join("");
  }

  // --- a ray's story
  function story() {
    const note = $("ray-note"), table = $("story");
    table.innerHTML = "";
    if (!state.ray) {
      $("ray-title").textContent = "A ray's story";
      note.textContent = "Click a pixel of the picture.";
      return;
    }
    const [x, y] = state.ray;
    $("ray-title").textContent = "The ray of pixel (" + x + ", " + y + ")";
    const k = byPixel.get(x + "," + y);
    if (k === undefined) {
      note.textContent = T.every_ray
        ? "No ray enters the grid at this pixel."
        : "This pixel's ray is not recorded (only the --ray rays are, above " +
          T.every_ray_pixels + " pixels).";
      return;
    }
    note.textContent = "";
    const head = "<tr><th>iteration</th><th>state</th><th>cell before → after</th><th>sees cell</th>" +
      "<th>waits for</th><th>repair</th><th>distance</th><th>exit depth</th><th>opacity</th><th>segments</th></tr>";
    table.innerHTML = head + T.rays[k].r.map((r) => {
      const name = T.events[r[EV]];
      return '<tr data-iteration="' + r[IT] + '"' + (r[IT] === state.iteration ? ' class="current"' : "") + ">" +
        '<td class="iteration">' + r[IT] + "</td>" +
        '<td class="event"><span class="swatch" style="background:' + rgb(colour.get(name)) + '"></span>' + name + "</td>" +
        '<td class="cells">' + cell(r[BEFORE]) + " → " + cell(r[AFTER]) + "</td>" +
        '<td class="sees">' + cell(r[SEES]) + "</td>" +
        '<td class="waits">' + cell(r[WAITS]) + "</td>" +
        (r[REPAIR] < 0 ? '<td class="repair">—' :
          '<td class="repair" title="' + esc(T.repair_labels[r[REPAIR]]) + '">' + T.repair_names[r[REPAIR]]) + "</td>" +
        '<td class="distance">' + r[DIST].toFixed(3) + "</td>" +
        '<td class="depth">' + r[DEPTH].toFixed(4) + "</td>" +
        '<td class="opacity">' + r[OPACITY].toFixed(3) + "</td>" +
        '<td class="segments">' + r[SEGMENTS] + "</td></tr>";
    }).join("");
  }

  // --- the marks over the picture
  function drawOverlay() {
    const g = overlay.getContext("2d"), z = T.zoom;
    g.clearRect(0, 0, overlay.width, overlay.height);
    if (!state.marks) return;
    const d = T.deadlock;
    if (d && state.iteration === d.iteration) {
      // The cells the deadlocked rays hold, where the exit pass shows them.
      g.fillStyle = "rgba(230, 30, 30, 0.35)";
      for (let i = 0; i < d.held_pixels.length; i += 2) {
        g.fillRect(d.held_pixels[i] * z, d.held_pixels[i + 1] * z, z, z);
      }
      g.strokeStyle = "rgb(255, 60, 60)";
      g.lineWidth = 2;
      for (const [x, y] of d.deadlocked) g.strokeRect(x * z + 1, y * z + 1, z - 2, z - 2);
    }
    g.lineWidth = 2;
    g.strokeStyle = "rgb(255, 0, 255)";
    for (const [x, y] of T.chosen) {
      g.beginPath();
      g.arc((x + 0.5) * z, (y + 0.5) * z, z * 0.9, 0, 2 * Math.PI);
      g.stroke();
    }
    if (state.ray) {
      g.strokeStyle = "rgb(0, 255, 255)";
      g.strokeRect(state.ray[0] * z - 1, state.ray[1] * z - 1, z + 2, z + 2);
    }
  }

  function deadlockPanel() {
    const d = T.deadlock, box = $("deadlock");
    if (!d) { box.innerHTML = ""; return; }
    const waits = Object.entries(d.waits).map(([k, n]) => n + " " + k).join(", ");
    box.innerHTML = "<b>Deadlock</b> (" + link("row-17-waits", "why") + "): at " +
      '<a href="#iteration=' + d.iteration + '&layer=rays">iteration ' + d.iteration + "</a>" +
      " no ray could move; " + d.unfinished_rays + " rays never finished (" + waits + "). " +
      "They hold " + d.held_cells.length + ' cells: <span id="held-cells">' +
      d.held_cells.map(([c, n]) => '<span class="held" data-cell="' + c + '" data-rays="' + n + '">' +
        c + " (" + n + (n === 1 ? " ray" : " rays") + ")</span>").join(", ") +
      "</span>." + (state.iteration === d.iteration
        ? " Outlined red on the picture: the deadlocked rays; tinted: the held cells' faces."
        : "");
  }

  function render() {
    const c = T.frames[state.iteration].counters;
    slider.value = String(state.iteration);
    $("iteration-label").textContent = "iteration " + pad3(state.iteration) + " / " + pad3(last) +
      (state.iteration === 0 ? " (the entry)" : "");
    for (const r of document.querySelectorAll('input[name="layer"]')) r.checked = r.value === state.layer;
    $("marks").checked = state.marks;
    img.src = T.frames[state.iteration].images[state.layer];
    img.dataset.iteration = String(state.iteration);
    img.dataset.layer = state.layer;
    $("iteration-title").textContent = state.iteration === 0
      ? "Iteration 000: the entry (rows 01–09)"
      : "Iteration " + pad3(state.iteration) + " (rows 10–19)";
    $("figure6").innerHTML = figure6(c);
    $("counters").innerHTML = counters(c);
    deadlockPanel();
    story();
    drawOverlay();
    document.body.dataset.iteration = String(state.iteration);
  }

  readFragment();
  render();
})();
