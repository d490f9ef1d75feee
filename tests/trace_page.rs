//! The trace's web page (`index.html` of `curvipeel trace`) in a real
//! browser: Debian's chromium, headless, driven over its DevTools protocol
//! (`chromium/mod.rs`: the protocol's pipe transport, no downloaded browser).
//!
//! - the picture the page shows for an iteration and a layer is that
//!   iteration's PNG, pixel for pixel (device scale factor 1, the page's
//!   integer zoom undone: every zoom×zoom block must be one PNG pixel);
//! - a ray's story in the DOM is its records in `trace.json`, and a ray not
//!   chosen with `--ray` tells the story a trace choosing it records;
//! - ← and → step through the iterations, and the fragment follows;
//! - the page requests nothing but itself and its data: URLs;
//! - under `--literal` it shows the deadlock: the held cells and the
//!   deadlocked rays, as `trace.json` lists them.
//!
//! Needs EGL + Mesa and chromium: fails loudly naming the Debian packages
//! when missing. Small on purpose: the walkthrough's 3×3×3 grid at 64².

mod chromium;

use chromium::Browser;
use curvipeel::harness::trace::{self, images, page, walkthrough, Trace};
use curvipeel::peel::RepairSet;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

fn browser() -> Browser {
    Browser::launch(&chromium::chromium_path()).unwrap_or_else(|e| panic!("{e}"))
}

/// The walkthrough's frame traced with every ray, written as `trace`
/// writes it (PNGs, trace.json, index.html) into a fresh folder.
fn written(repairs: RepairSet, name: &str) -> (Trace, PathBuf) {
    let (grid, config, tf) = walkthrough::example();
    let t = trace::trace_every_ray(
        &grid,
        &config,
        &tf,
        repairs,
        &walkthrough::RAYS,
        curvipeel::preprocess::seams::SeamMode::On,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(t.every_ray.is_some(), "64² is below the every-ray limit");
    let dir = std::env::temp_dir().join(format!("curvipeel-page-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    images::write_trace(&t, &dir).unwrap_or_else(|e| panic!("{e}"));
    page::write_page(&t, &dir, "walkthrough.md").unwrap_or_else(|e| panic!("{e}"));
    (t, dir)
}

fn page_url(dir: &Path) -> String {
    format!("file://{}", dir.join("index.html").display())
}

/// Opens the page at `fragment`.
fn open(dir: &Path, fragment: &str) -> Browser {
    let mut b = browser();
    b.navigate(&format!("{}#{fragment}", page_url(dir)));
    b
}

/// Sets the fragment and waits until the page has shown it (the picture
/// decoded, two frames painted); returns what the picture shows, as
/// "iteration/layer".
fn show(b: &mut Browser, fragment: &str) -> String {
    let js = format!(
        "new Promise((done) => {{
           const shown = () => {{
             const img = document.getElementById('layer');
             img.decode().then(() => requestAnimationFrame(() => requestAnimationFrame(() =>
               done(img.dataset.iteration + '/' + img.dataset.layer))));
           }};
           if (location.hash === '#{fragment}') shown();
           else {{ window.addEventListener('hashchange', shown, {{ once: true }}); location.hash = '{fragment}'; }}
         }})"
    );
    b.eval(&js).as_str().unwrap_or_default().to_string()
}

/// The page's picture as a screenshot crop, zoom undone: each zoom×zoom
/// block must be one colour (else None at that block).
fn shown_picture(b: &mut Browser, width: usize, height: usize) -> Vec<Option<[u8; 3]>> {
    assert_eq!(
        b.eval("window.devicePixelRatio").as_f64(),
        Some(1.0),
        "device scale factor"
    );
    let rect = b.eval(
        "(() => { const r = document.getElementById('layer').getBoundingClientRect(); \
         return [r.x, r.y, r.width, r.height]; })()",
    );
    let r: Vec<f64> = rect
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let zoom = page::zoom(width, height);
    assert_eq!(
        (r[2], r[3]),
        ((width * zoom) as f64, (height * zoom) as f64),
        "the picture at its integer zoom"
    );
    let shot = image::load_from_memory(&b.screenshot()).unwrap().to_rgb8();
    let (x0, y0) = (r[0].round() as u32, r[1].round() as u32);
    let mut out = Vec::with_capacity(width * height);
    for y in 0..height as u32 {
        for x in 0..width as u32 {
            let at = |dx: u32, dy: u32| {
                shot.get_pixel(x0 + x * zoom as u32 + dx, y0 + y * zoom as u32 + dy)
                    .0
            };
            let first = at(0, 0);
            let uniform = (0..zoom as u32).all(|dy| (0..zoom as u32).all(|dx| at(dx, dy) == first));
            out.push(uniform.then_some(first));
        }
    }
    out
}

#[test]
fn missing_chromium_fails_naming_the_package() {
    let e = Browser::launch(Path::new("no-such-dir/chromium"))
        .err()
        .expect("a browser from nowhere");
    assert!(
        e.contains("no-such-dir/chromium") && e.contains("apt-get install -y chromium"),
        "{e}"
    );
}

#[test]
fn the_picture_of_an_iteration_and_layer_is_its_png() {
    let (t, dir) = written(RepairSet::default(), "pictures");
    let mut b = open(&dir, "iteration=0&layer=image&marks=0");
    let last = t.counters.len() - 1;
    // The entry, one iteration in the middle and the last: every layer.
    for iteration in [0, last / 2, last] {
        for layer in ["image", "ids", "depth", "rays", "cells"] {
            let fragment = format!("iteration={iteration}&layer={layer}&marks=0");
            assert_eq!(show(&mut b, &fragment), format!("{iteration}/{layer}"));
            let shown = shown_picture(&mut b, t.width, t.height);
            let file = dir.join(format!("iter_{iteration:03}_{layer}.png"));
            let png = image::open(&file).unwrap().to_rgb8();
            // Pixel for pixel: not one pixel may differ (the page scales
            // with `image-rendering: pixelated` at an integer zoom).
            let differing = png
                .pixels()
                .zip(&shown)
                .filter(|(p, s)| Some(p.0) != **s)
                .count();
            assert_eq!(
                differing,
                0,
                "{}: pixels the page shows otherwise",
                file.display()
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The story table of the page as rows of cell texts.
fn story(b: &mut Browser, x: usize, y: usize) -> Vec<Vec<String>> {
    let fragment = format!("iteration=0&layer=rays&ray={x},{y}");
    show(b, &fragment);
    let rows = b.eval(
        "JSON.stringify([...document.querySelectorAll('#story tr[data-iteration]')]\
         .map((tr) => [...tr.cells].map((td) => td.textContent)))",
    );
    serde_json::from_str(rows.as_str().unwrap()).unwrap()
}

/// Compares the page's story of a ray with its records (trace.json's
/// form), the iterations after it finished left out.
fn assert_story_is(rows: &[Vec<String>], records: &[Value], what: &str) {
    let records: Vec<&Value> = records
        .iter()
        .filter(|r| r["event"] != "finished")
        .collect();
    assert_eq!(rows.len(), records.len(), "{what}: rows");
    let cell = |v: &Value| v.as_u64().map_or("—".to_string(), |c| c.to_string());
    for (row, r) in rows.iter().zip(records) {
        let expect = [
            r["iteration"].to_string(),
            r["event"].as_str().unwrap().to_string(),
            format!("{} → {}", cell(&r["cell_before"]), cell(&r["cell_after"])),
            cell(&r["sees_cell"]),
            cell(&r["waits_for"]),
            r["repair"].as_str().unwrap_or("—").to_string(),
        ];
        assert_eq!(row[..6], expect[..], "{what}, iteration {}", r["iteration"]);
        // The numbers as shown: within half a unit of the last decimal shown.
        for (k, name, decimals) in [(6, "distance", 3), (7, "depth", 4), (8, "opacity", 3)] {
            let shown: f64 = row[k].parse().unwrap();
            let tolerance = 0.5 * 10f64.powi(-decimals) + 1e-6 * 10f64.powi(-decimals);
            let value = r[name].as_f64().unwrap();
            assert!(
                (shown - value).abs() <= tolerance,
                "{what}, iteration {}: {name} {shown} shown, {value} recorded",
                r["iteration"]
            );
        }
        assert_eq!(row[9], r["segments"].to_string(), "{what}");
    }
}

#[test]
fn a_rays_story_in_the_dom_is_its_record_in_trace_json() {
    let (t, dir) = written(RepairSet::default(), "story");
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("trace.json")).unwrap()).unwrap();
    let mut b = open(&dir, "iteration=0&layer=rays");
    for ray in json["rays"].as_array().unwrap() {
        let (x, y) = (
            ray["x"].as_u64().unwrap() as usize,
            ray["y"].as_u64().unwrap() as usize,
        );
        let rows = story(&mut b, x, y);
        assert!(
            rows.len() > 3,
            "ray ({x}, {y}): a story of a few iterations"
        );
        assert_story_is(
            &rows,
            ray["records"].as_array().unwrap(),
            &format!("ray ({x}, {y})"),
        );
    }
    // A ray not chosen: its story is what a trace choosing it records.
    let other = t.every_ray.as_ref().unwrap()[100].clone();
    assert!(!walkthrough::RAYS.contains(&(other.x, other.y)));
    let (grid, config, tf) = walkthrough::example();
    let alone = trace::trace(
        &grid,
        &config,
        &tf,
        RepairSet::default(),
        &[(other.x, other.y)],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let records = serde_json::to_value(&alone.rays[0].records).unwrap();
    let rows = story(&mut b, other.x, other.y);
    assert_story_is(
        &rows,
        records.as_array().unwrap(),
        &format!("unchosen ray ({}, {})", other.x, other.y),
    );
    // A pixel with no ray says so.
    show(&mut b, "iteration=0&layer=rays&ray=0,0");
    let note = b.eval("document.getElementById('ray-note').textContent");
    assert!(note.as_str().unwrap().contains("No ray"), "{note}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_arrow_keys_step_through_the_iterations() {
    let (t, dir) = written(RepairSet::default(), "keys");
    let mut b = open(&dir, "iteration=0&layer=ids");
    let at = |b: &mut Browser| {
        let v = b.eval("[document.body.dataset.iteration, location.hash]");
        (
            v[0].as_str().unwrap().to_string(),
            v[1].as_str().unwrap().to_string(),
        )
    };
    const LEFT: (&str, u32) = ("ArrowLeft", 37);
    const RIGHT: (&str, u32) = ("ArrowRight", 39);
    assert_eq!(at(&mut b).0, "0");
    for ((key, code), expect) in [(RIGHT, 1), (RIGHT, 2), (LEFT, 1)] {
        b.press_key(key, code);
        let (shown, hash) = at(&mut b);
        assert_eq!(shown, expect.to_string(), "after {key}");
        assert!(
            hash.contains(&format!("iteration={expect}&layer=ids")),
            "{hash}"
        );
    }
    // The ends hold: ← at the entry stays at the entry, → at the last stays.
    b.press_key(LEFT.0, LEFT.1);
    b.press_key(LEFT.0, LEFT.1);
    assert_eq!(at(&mut b).0, "0");
    let last = t.counters.len() - 1;
    show(&mut b, &format!("iteration={last}&layer=ids"));
    b.press_key(RIGHT.0, RIGHT.1);
    assert_eq!(at(&mut b).0, last.to_string());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_page_requests_nothing_beyond_itself() {
    let (_, dir) = written(RepairSet::default(), "network");
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(
        html.contains("Content-Security-Policy\" content=\"default-src 'none'"),
        "the page forbids every request its CSP does not name"
    );
    let mut b = browser();
    b.call("Network.enable", json!({}));
    // CSP violations (a blocked request) are logged by the page itself.
    b.call(
        "Page.addScriptToEvaluateOnNewDocument",
        json!({ "source": "window.__blocked = []; document.addEventListener(\
                 'securitypolicyviolation', (e) => window.__blocked.push(e.blockedURI));" }),
    );
    let url = page_url(&dir);
    b.navigate(&format!("{url}#iteration=3&layer=depth"));
    // Use it: every layer, a click on a pixel, a step, play and pause.
    for layer in ["image", "ids", "depth", "rays", "cells"] {
        show(&mut b, &format!("iteration=2&layer={layer}"));
    }
    let zoom = page::zoom(64, 64) as f64;
    let at = b.eval(
        "(() => { const r = document.getElementById('overlay').getBoundingClientRect(); \
         return [r.x, r.y]; })()",
    );
    let (x0, y0) = (at[0].as_f64().unwrap(), at[1].as_f64().unwrap());
    b.click(x0 + 37.5 * zoom, y0 + 33.5 * zoom);
    assert!(
        b.eval("location.hash")
            .as_str()
            .unwrap()
            .contains("ray=37,33"),
        "the click chose the pixel's ray"
    );
    b.press_key("ArrowRight", 39);
    b.eval(
        "new Promise((done) => { document.getElementById('play').click(); \
         setTimeout(() => { document.getElementById('play').click(); done(true); }, 900); })",
    );
    let requests: Vec<String> = b
        .events
        .iter()
        .filter(|(m, _)| m == "Network.requestWillBeSent")
        .map(|(_, p)| p["request"]["url"].as_str().unwrap_or_default().to_string())
        .collect();
    // The log works: it saw the page itself.
    assert!(requests.iter().any(|u| u.starts_with(&url)), "{requests:?}");
    let outside: Vec<&String> = requests
        .iter()
        .filter(|u| !u.starts_with(&url) && !u.starts_with("data:"))
        .collect();
    assert!(outside.is_empty(), "requests beyond the page: {outside:?}");
    let blocked = b.eval("JSON.stringify(window.__blocked)");
    assert_eq!(blocked, "[]", "requests the page's CSP blocked");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_literal_page_shows_the_deadlocked_rays_and_the_cells_they_hold() {
    let (t, dir) = written(RepairSet::NONE, "literal");
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("trace.json")).unwrap()).unwrap();
    let d = &json["deadlock"];
    let iteration = d["iteration"].as_u64().expect("this view deadlocks");
    let mut b = open(&dir, &format!("iteration={iteration}&layer=rays"));
    show(&mut b, &format!("iteration={iteration}&layer=rays"));
    // The held cells listed are trace.json's, with their rays.
    let listed = b.eval(
        "JSON.stringify([...document.querySelectorAll('#held-cells .held')]\
         .map((e) => [parseInt(e.dataset.cell), parseInt(e.dataset.rays)]))",
    );
    let listed: Value = serde_json::from_str(listed.as_str().unwrap()).unwrap();
    assert_eq!(listed, d["held_cells"]);
    // On the picture: each deadlocked ray outlined red, the held cells'
    // faces tinted; the marks read back from the overlay canvas.
    let trace_deadlock = t.deadlock.as_ref().unwrap();
    assert_eq!(
        trace_deadlock.deadlocked_rays.len(),
        d["unfinished_rays"].as_u64().unwrap() as usize
    );
    assert!(!trace_deadlock.held_cell_pixels.is_empty());
    let zoom = page::zoom(t.width, t.height);
    let probe = |b: &mut Browser, x: usize, y: usize| {
        b.eval(&format!(
            "Array.from(document.getElementById('overlay').getContext('2d')\
                 .getImageData({x}, {y}, 1, 1).data)"
        ))
    };
    for &(x, y) in &trace_deadlock.deadlocked_rays {
        let edge = probe(&mut b, x * zoom + 1, y * zoom + zoom / 2);
        assert_eq!(edge[0], 255, "ray ({x}, {y}) outlined red: {edge}");
        assert_eq!(edge[3], 255, "ray ({x}, {y}) outlined: {edge}");
    }
    let (hx, hy) = trace_deadlock.held_cell_pixels[0];
    let tint = probe(&mut b, hx * zoom + zoom / 2, hy * zoom + zoom / 2);
    assert!(
        tint[3].as_u64().unwrap() > 0,
        "held cell's face tinted: {tint}"
    );
    // One iteration earlier nothing is marked but the chosen rays (a ray
    // two pixels or more from every chosen one, clear of their circles).
    show(&mut b, &format!("iteration={}&layer=rays", iteration - 1));
    let &(x, y) = trace_deadlock
        .deadlocked_rays
        .iter()
        .find(|&&(x, y)| {
            walkthrough::RAYS
                .iter()
                .all(|&(cx, cy)| x.abs_diff(cx).max(y.abs_diff(cy)) >= 2)
        })
        .expect("a deadlocked ray away from the chosen ones");
    assert_eq!(probe(&mut b, x * zoom + 1, y * zoom + zoom / 2)[3], 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_example_pages_in_docs_match_what_trace_writes() {
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
    for (name, fresh) in page::example_pages().unwrap_or_else(|e| panic!("{e}")) {
        let path = docs.join(name);
        let committed =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if fresh != committed {
            let out = std::env::temp_dir().join(name);
            std::fs::write(&out, &fresh).ok();
            panic!(
                "{} no longer matches what `trace` writes (the fresh page is in {}). If the \
                 change in the code is intended, regenerate it with `{}` and commit it.",
                path.display(),
                out.display(),
                page::EXAMPLE_COMMAND
            );
        }
    }
}
