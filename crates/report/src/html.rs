//! `report.html`: one self-contained page per run, what an engineer attaches to a
//! fire-engineering report. It says what was run (scene, inputs with SHA-256, version, optics
//! as applied, warnings), shows the λ(t), mean-opacity and obscured-fraction plots, a frame
//! slider over the composited views, the targets with their time of loss, and the floor maps
//! with axes and legends, each figure with a one-sentence caption.
//!
//! Invariants: no network (no external script, style, font or image; the figures are the run's
//! own files beside the page, by relative name, and the page's script and style are inline), so
//! it renders from `file://`; deterministic (no timestamps, no absolute paths: inputs are named
//! relative to the scene file's folder, as in `run.json`); it computes no physics: every number
//! is one the run wrote (`frames.csv`, `targets.csv`, `maps.csv`, `summary.json`). Times in s,
//! lengths in m.
use crate::error::{ReportError, Result};
use crate::folder::frame_stem;
use crate::manifest::FileEntry;
use crate::table::FrameRow;
use serde_json::json;
use sightline_job::{MapLayout, Plan, RunReport};
use std::fmt::Write as _;
use std::path::Path;

/// What the page is made of: the run's plan, inputs, report and per-frame rows, as the folder
/// sink holds them when it finishes.
#[derive(Debug, Clone, Copy)]
pub struct HtmlReport<'a> {
    /// The plan that was run.
    pub plan: &'a Plan,
    /// The input files read, with sizes and SHA-256 (as `run.json` lists them).
    pub inputs: &'a [FileEntry],
    /// The run's report (`summary.json`).
    pub report: &'a RunReport,
    /// Everything the user was told.
    pub warnings: &'a [String],
    /// The rows of `frames.csv`, in order.
    pub frames: &'a [FrameRow],
    /// The rows of `targets.csv` (frame, time_s, target, pixels, mean_optical_depth,
    /// transmission, visibility_factor, visible), in order.
    pub targets: &'a [Vec<String>],
    /// The floor maps.
    pub maps: &'a [MapLayout],
    /// The rows of `maps.csv` (frame, time_s, map, target, points, visible_fraction,
    /// blocked_fraction), in order.
    pub map_rows: &'a [Vec<String>],
    /// The rows of `beams.csv` (frame, time_s, name, length_m, optical_depth, transmission,
    /// obscuration_percent, blocked), in order.
    pub beams: &'a [Vec<String>],
    /// The folder the page is written into: it links only the figures that are there.
    pub dir: &'a Path,
}

/// HTML text with `&`, `<`, `>`, `"` and `'` escaped.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A time for labels: one decimal at most, no trailing zero.
fn time_label(t: f64) -> String {
    let r = (t * 10.0).round() / 10.0;
    if r.fract() == 0.0 {
        format!("{r:.0}")
    } else {
        format!("{r:.1}")
    }
}

/// Writes `report.html` at `path` (atomically).
pub fn write_report_html(path: impl AsRef<Path>, r: &HtmlReport) -> Result<()> {
    let path = path.as_ref();
    let page = render(r).map_err(|source| ReportError::Write {
        path: path.to_path_buf(),
        what: "hashing the inputs for report.html",
        source,
    })?;
    crate::atomic::atomic_write(path, |f| f.write_all(page.as_bytes()))
}

/// A file of the run folder, if it is there.
fn have(r: &HtmlReport, name: &str) -> bool {
    r.dir.join(name).is_file()
}

/// The page's text.
fn render(r: &HtmlReport) -> std::io::Result<String> {
    let mut h = String::new();
    let title = r.report.scene.clone().unwrap_or_else(|| "a plan built in code".into());
    let _ = write!(
        h,
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src 'self' file: data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>sightline report: {}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        esc(&title)
    );
    let _ = writeln!(h, "<h1>What can a person standing here see through the smoke?</h1>");
    let _ = writeln!(
        h,
        "<p class=\"lead\">A sightline run of <b>{}</b>: light extinction integrated along every line of sight of the camera through the CFD smoke field (Bouguer's law, T = exp(−τ)), frame by frame.</p>",
        esc(&title)
    );
    what_was_run(&mut h, r)?;
    plots(&mut h, r);
    frames(&mut h, r);
    targets(&mut h, r);
    maps(&mut h, r);
    figures(&mut h, r);
    let _ = writeln!(
        h,
        "<footer>Written by sightline {} with the run's files beside it; <code>run.json</code> lists every file with its SHA-256.</footer>",
        esc(&r.report.sightline_version)
    );
    let _ = writeln!(h, "<script>{}</script>", script(r));
    h.push_str("</body>\n</html>\n");
    Ok(h)
}

fn row(h: &mut String, key: &str, value: &str) {
    let _ = writeln!(h, "<tr><th>{}</th><td>{value}</td></tr>", esc(key));
}

fn what_was_run(h: &mut String, r: &HtmlReport) -> std::io::Result<()> {
    let rep = r.report;
    let plan = r.plan;
    let _ = writeln!(h, "<section id=\"run\">\n<h2>What was run</h2>\n<table class=\"kv\">");
    row(h, "sightline version", &esc(&rep.sightline_version));
    // The scene file by name only: its text names the output folder, so its SHA-256 (in
    // `run.json`) differs between runs whose results are equal, and this page does not.
    match &plan.origin {
        Some(p) => {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            row(
                h,
                "scene file",
                &format!(
                    "<code>{}</code> (its SHA-256 is in <code>run.json</code> beside this page)",
                    esc(&name)
                ),
            );
        }
        None => row(h, "scene file", "none (a plan built in code)"),
    }
    let d = &rep.data;
    row(
        h,
        "data",
        &esc(&format!(
            "{}, {} ({}), {} in {}s ({}), {} cells, {} frames available",
            d.format, d.source, d.source_kind, d.quantity, d.location, d.units, d.cells, d.frames_available
        )),
    );
    let o = &rep.optics;
    let mut optics = format!(
        "mass extinction coefficient α<sub>m</sub> = {} m²/g",
        o.mass_extinction_m2_per_g
    );
    if let Some(y) = o.soot_yield {
        let _ = write!(optics, "; soot yield Y<sub>s</sub> = {y}");
    }
    if let Some(dm) = o.mass_optical_density_m2_per_g {
        let _ = write!(optics, "; mass optical density δ<sub>m</sub> = {dm:.4} m²/g (Eq. 6)");
    }
    row(h, "optics as applied", &optics);
    let c = &rep.camera;
    row(
        h,
        "camera",
        &esc(&format!(
            "eye ({:.3}, {:.3}, {:.3}) m looking along ({:.3}, {:.3}, {:.3}); {}×{} pixels; field of view {:.1}° × {:.1}°",
            c.eye[0],
            c.eye[1],
            c.eye[2],
            c.forward[0],
            c.forward[1],
            c.forward[2],
            c.resolution[0],
            c.resolution[1],
            c.field_of_view_deg[0],
            c.field_of_view_deg[1]
        )),
    );
    // Whether the table came from the previous run's cache is in `summary.json`: the page
    // is the same either way.
    let t = &rep.trace;
    row(
        h,
        "ray casting",
        &esc(&format!("{}; ray table of {} entries", t.method, t.table_entries)),
    );
    let span = match (rep.first_time_s, rep.last_time_s) {
        (Some(a), Some(b)) => format!("{} frames, t = {}…{} s", rep.frames, time_label(a), time_label(b)),
        _ => "no frames".into(),
    };
    row(h, "frames", &esc(&span));
    row(
        h,
        "thresholds",
        &esc(&format!(
            "a pixel is obscured at opacity ≥ {}; the visibility distance is where τ reaches C = {}",
            rep.obscured_threshold, plan.output.visibility_factor
        )),
    );
    let _ = writeln!(h, "</table>");
    let _ = writeln!(h, "<h3>Inputs</h3>");
    if r.inputs.is_empty() {
        let _ = writeln!(h, "<p>No input files (the case was built in memory).</p>");
    } else {
        let mut rows = String::new();
        let mut total = 0u64;
        for e in r.inputs {
            total += e.bytes;
            let _ = writeln!(
                rows,
                "<tr><td><code>{}</code></td><td>{}</td><td><code>{}</code></td></tr>",
                esc(&e.path),
                e.bytes,
                esc(e.sha256.as_deref().unwrap_or("–"))
            );
        }
        let _ = writeln!(
            h,
            "<details{}><summary>{} input file(s), {total} bytes in all, each with its SHA-256</summary>\n<table class=\"files\"><thead><tr><th>file (relative to the scene file)</th><th>bytes</th><th>SHA-256</th></tr></thead><tbody>\n{rows}</tbody></table></details>",
            if r.inputs.len() <= 12 { " open" } else { "" },
            r.inputs.len()
        );
    }
    let _ = writeln!(h, "<h3>Warnings</h3>");
    if r.warnings.is_empty() {
        let _ = writeln!(h, "<p>None.</p>");
    } else {
        let _ = writeln!(h, "<ul class=\"warnings\">");
        for w in r.warnings {
            let _ = writeln!(h, "<li>{}</li>", esc(w));
        }
        let _ = writeln!(h, "</ul>");
    }
    let _ = writeln!(h, "</section>");
    Ok(())
}

/// The figure file of `stem`: the SVG when there is one, else the PNG.
fn figure_file(r: &HtmlReport, stem: &str) -> Option<String> {
    [format!("{stem}.svg"), format!("{stem}.png")]
        .into_iter()
        .find(|f| have(r, f))
}

fn plots(h: &mut String, r: &HtmlReport) {
    let _ = writeln!(h, "<section id=\"plots\">\n<h2>Over time</h2>");
    let rep = r.report;
    if let Some(f) = figure_file(r, "lambda") {
        let marks = match (&rep.lambda_max_a, &rep.lambda_min_after_a_b) {
            (Some(a), Some(b)) => format!(
                " A marks its maximum, λ = {:.4} at t = {} s, and B the lowest value after it, λ = {:.4} at t = {} s.",
                a.lambda,
                time_label(a.time_s),
                b.lambda,
                time_label(b.time_s)
            ),
            (Some(a), None) => format!(
                " A marks its maximum, λ = {:.4} at t = {} s.",
                a.lambda,
                time_label(a.time_s)
            ),
            _ => String::new(),
        };
        let _ = writeln!(
            h,
            "<figure><img src=\"{f}\" alt=\"lambda over time\"><figcaption>λ(t), the standard deviation of the pixel opacities of each frame (the paper's image statistic, Fig. 6a), which peaks while the smoke layer forms and breaks up.{}</figcaption></figure>",
            esc(&marks)
        );
    }
    if let Some(f) = figure_file(r, "opacity_series") {
        let _ = writeln!(
            h,
            "<figure><img src=\"{f}\" alt=\"mean opacity and obscured fraction over time\"><figcaption>The mean opacity of the view and the fraction of its pixels with opacity ≥ {} (obscured), frame by frame.</figcaption></figure>",
            rep.obscured_threshold
        );
    }
    let _ = writeln!(h, "</section>");
}

fn frames(h: &mut String, r: &HtmlReport) {
    let _ = writeln!(h, "<section id=\"frames\">\n<h2>The view, frame by frame</h2>");
    let first = r.frames.first().map(|f| frame_stem(f.frame));
    let have_views = first.as_ref().is_some_and(|s| have(r, &format!("view_{s}.png")));
    if !have_views {
        let _ = writeln!(
            h,
            "<p>This run wrote no per-frame images (<code>[output] images = false</code>).</p></section>"
        );
        return;
    }
    let s = first.unwrap_or_default();
    let n = r.frames.len();
    let _ = writeln!(
        h,
        "<div class=\"slider\"><label>frame <input id=\"frame\" type=\"range\" min=\"0\" max=\"{}\" step=\"1\" value=\"0\"></label> <output id=\"frame-label\"></output>\n\
         <label><input type=\"radio\" name=\"kind\" value=\"view\" checked> view through smoke</label> <label><input type=\"radio\" name=\"kind\" value=\"opacity\"> opacity (black = opaque)</label></div>",
        n.saturating_sub(1)
    );
    let _ = writeln!(
        h,
        "<figure class=\"frame\"><img id=\"frame-img\" src=\"view_{s}.png\" alt=\"the composited view\"><figcaption id=\"frame-caption\">The camera's view at the chosen time: the clear scene seen through the smoke, T·clear + (1 − T)·smoke per pixel, with T the transmission along that pixel's line of sight.</figcaption></figure>"
    );
    if have(r, "clear.png") {
        let _ = writeln!(
            h,
            "<figure class=\"frame\"><img src=\"clear.png\" alt=\"the clear scene\"><figcaption>The same view without smoke: walls, floor, ceiling, obstructions, openings and signs in the scene's colours.</figcaption></figure>"
        );
    }
    let _ = writeln!(h, "</section>");
}

/// Per target: name, C, pixels, and the first frame time at which it is not visible.
fn targets(h: &mut String, r: &HtmlReport) {
    if r.plan.targets.is_empty() {
        return;
    }
    let _ = writeln!(
        h,
        "<section id=\"targets\">\n<h2>Targets</h2>\n<table class=\"targets\"><thead><tr><th>target</th><th>kind</th><th>C</th><th>pixels</th><th>τ at the first frame</th><th>τ at the last frame</th><th>time of loss</th></tr></thead><tbody>"
    );
    for t in &r.plan.targets {
        let name = &t.rect.name;
        let rows: Vec<&Vec<String>> = r.targets.iter().filter(|row| row.get(2) == Some(name)).collect();
        let pixels = rows.first().and_then(|row| row.get(3)).cloned().unwrap_or_default();
        let tau = |row: Option<&&Vec<String>>| {
            row.and_then(|x| x.get(4))
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .map(|v| format!("{v:.3}"))
                .unwrap_or_else(|| "–".into())
        };
        let seen = rows.iter().any(|row| row.get(7).is_some_and(|v| !v.is_empty()));
        let lost = r
            .report
            .targets
            .iter()
            .find(|x| &x.name == name)
            .and_then(|x| x.time_of_loss_s);
        let (class, loss) = match (seen, lost) {
            (false, _) => ("", "not in view".to_string()),
            (true, None) => ("visible", "visible throughout".to_string()),
            (true, Some(t)) => ("lost", format!("{} s", time_label(t))),
        };
        let _ =
            writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"{class}\">{}</td></tr>",
            esc(name),
            if t.drawn { "sign (light-emitting)" } else { "target (light-reflecting)" },
            t.visibility_factor,
            esc(&pixels),
            tau(rows.first()),
            tau(rows.last()),
            esc(&loss)
        );
    }
    let _ = writeln!(
        h,
        "</tbody></table>\n<p class=\"caption\">Each target's time of loss: the first time from which it is not seen again until the end of the run (visible while the mean optical depth τ over the pixels that see it is ≤ C, or C·cos θ for a sign facing one way; C is the constant of FDS's visibility S = C/K, here integrated along the actual line of sight).</p>\n</section>"
    );
}

fn maps(h: &mut String, r: &HtmlReport) {
    if r.maps.is_empty() && r.plan.routes.is_empty() && r.plan.beams.is_empty() {
        return;
    }
    let _ = writeln!(h, "<section id=\"maps\">\n<h2>Floor maps, routes and beams</h2>");
    for (i, m) in r.maps.iter().enumerate() {
        let first = r.frames.first().map(|f| frame_stem(f.frame)).unwrap_or_default();
        let png = format!("map_{}_{first}.png", m.slug);
        let targets = m.spec.targets.join("” or “");
        if !have(r, &png) {
            let _ = writeln!(
                h,
                "<p>Map {}: no pictures were written (<code>[output] images = false</code>); see <code>maps.csv</code> and <code>map_{}_time_of_loss.npy</code>.</p>",
                esc(&m.spec.name),
                esc(&m.slug)
            );
            continue;
        }
        let g = &m.grid;
        let _ = writeln!(
            h,
            "<figure class=\"map\"><img id=\"map-img-{i}\" src=\"{png}\" alt=\"floor map {}\"><figcaption id=\"map-caption-{i}\">Where on the floor, at {} m eye height, a person sees “{}” (north up, one square per {} m, axes in m, the targets marked); follows the frame slider above.</figcaption></figure>",
            esc(&m.spec.name),
            m.spec.z_m,
            esc(&targets),
            g.spacing_m
        );
        let loss = format!("map_{}_time_of_loss.png", m.slug);
        if have(r, &loss) {
            let earliest = r
                .report
                .maps
                .get(i)
                .and_then(|x| x.earliest_time_of_loss_s)
                .map_or("no point loses its targets".to_string(), |t| {
                    format!("the first point loses them at {} s", time_label(t))
                });
            let _ = writeln!(
                h,
                "<figure class=\"map\"><img id=\"loss-img-{i}\" src=\"{loss}\" alt=\"time of loss {}\"><figcaption id=\"loss-caption-{i}\">Time of loss (ASET map): from when on each point at {} m eye height sees none of “{}” for the rest of the run; {earliest}.</figcaption></figure>",
                esc(&m.spec.name),
                m.spec.z_m,
                esc(&targets)
            );
        }
    }
    if !r.report.routes.is_empty() {
        let _ = writeln!(
            h,
            "<table class=\"routes\"><thead><tr><th>route</th><th>targets</th><th>length</th><th>points</th><th>time of loss</th></tr></thead><tbody>"
        );
        for route in &r.report.routes {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{:.1} m</td><td>{}</td><td>{}</td></tr>",
                esc(&route.name),
                esc(&route.targets.join(", ")),
                route.length_m,
                route.points,
                route
                    .time_of_loss_s
                    .map_or("not lost".into(), |t| format!("{} s", time_label(t)))
            );
        }
        let _ = writeln!(
            h,
            "</tbody></table>\n<p class=\"caption\">Each route's time of loss: the earliest time from which some stretch of it sees none of its signs for the rest of the run (<code>routes.csv</code> gives the share that sees one, per frame).</p>"
        );
    }
    if !r.report.beams.is_empty() {
        let _ = writeln!(
            h,
            "<table class=\"beams\"><thead><tr><th>beam</th><th>length</th><th>blocked</th><th>largest obscuration</th><th>at</th></tr></thead><tbody>"
        );
        for b in &r.report.beams {
            let rows = r.beams.iter().filter(|row| row.get(2) == Some(&b.name));
            let most = rows
                .filter_map(|row| Some((row.get(6)?.parse::<f64>().ok()?, row.get(1)?.parse::<f64>().ok()?)))
                .fold(None, |best: Option<(f64, f64)>, (o, t)| match best {
                    Some((bo, _)) if bo >= o => best,
                    _ => Some((o, t)),
                });
            let (o, t) = most.map_or(("–".into(), "–".into()), |(o, t)| {
                (format!("{o:.1} %"), format!("{} s", time_label(t)))
            });
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{:.2} m</td><td>{}</td><td>{o}</td><td>{t}</td></tr>",
                esc(&b.name),
                b.length_m,
                if b.blocked { "yes, by a solid" } else { "no" }
            );
        }
        let _ = writeln!(
            h,
            "</tbody></table>\n<p class=\"caption\">Beams like FDS's PATH OBSCURATION device: 100·(1 − exp(−τ)) % along the straight line between the ends (<code>beams.csv</code> per frame).</p>"
        );
    }
    let _ = writeln!(h, "</section>");
}

fn figures(h: &mut String, r: &HtmlReport) {
    let mut any = false;
    let mut section = String::new();
    if have(r, "grid.png") {
        any = true;
        let _ = writeln!(
            section,
            "<figure><img src=\"grid.png\" alt=\"views at the figure times\"><figcaption>The view at the scene's figure times side by side (the paper's Fig. 4).</figcaption></figure>"
        );
    }
    let mut names: Vec<String> = std::fs::read_dir(r.dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter_map(|e| e.file_name().into_string().ok())
                .filter(|n| n.starts_with("contour_t") && n.ends_with(".png"))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    for n in names {
        any = true;
        let t = n
            .trim_start_matches("contour_t")
            .trim_end_matches(".png")
            .trim_start_matches('0');
        let t = if t.is_empty() { "0" } else { t };
        let _ = writeln!(
            section,
            "<figure><img src=\"{}\" alt=\"smoke on a plane\"><figcaption>The smoke field on the scene's contour plane at t = {} s (the paper's Fig. 5), the quantity the lines of sight integrate.</figcaption></figure>",
            esc(&n),
            esc(t)
        );
    }
    if any {
        let _ = writeln!(h, "<section id=\"figures\">\n<h2>Figures</h2>\n{section}</section>");
    }
}

/// The inline script: the frame slider switches the view, opacity and map pictures, and the
/// numbers under them, from a table of the run's own files and values.
fn script(r: &HtmlReport) -> String {
    let frames: Vec<serde_json::Value> = r
        .frames
        .iter()
        .map(|f| {
            json!({
                "stem": frame_stem(f.frame),
                "t": time_label(f.time_s),
                "mean": format!("{:.4}", f.mean_opacity),
                "lambda": format!("{:.4}", f.std_opacity),
                "obscured": format!("{:.1}", 100.0 * f.obscured_fraction),
            })
        })
        .collect();
    let maps: Vec<serde_json::Value> = r
        .maps
        .iter()
        .map(|m| {
            let fractions: Vec<String> = r
                .frames
                .iter()
                .map(|f| {
                    let frame = f.frame.to_string();
                    r.map_rows
                        .iter()
                        .find(|row| row.first() == Some(&frame) && row.get(2) == Some(&m.spec.name))
                        .and_then(|row| row.get(5))
                        .and_then(|v| v.parse::<f64>().ok())
                        .map(|v| format!("{:.0}", 100.0 * v))
                        .unwrap_or_default()
                })
                .collect();
            json!({"slug": m.slug, "name": m.spec.name, "target": m.spec.targets.join("” or “"), "z": m.spec.z_m, "visible": fractions})
        })
        .collect();
    let data = json!({"frames": frames, "maps": maps})
        .to_string()
        .replace("</", "<\\/");
    format!("\nconst RUN = {data};\n{SCRIPT}")
}

const SCRIPT: &str = r#"(function () {
  var slider = document.getElementById('frame');
  if (!slider) return;
  var img = document.getElementById('frame-img');
  var label = document.getElementById('frame-label');
  var kind = 'view';
  function show() {
    var f = RUN.frames[Number(slider.value)];
    img.src = kind + '_' + f.stem + '.png';
    label.textContent = 't = ' + f.t + ' s · mean opacity ' + f.mean + ' · λ ' + f.lambda + ' · obscured ' + f.obscured + ' %';
    RUN.maps.forEach(function (m, i) {
      var im = document.getElementById('map-img-' + i);
      if (im) im.setAttribute('src', 'map_' + m.slug + '_' + f.stem + '.png');
      var cap = document.getElementById('map-caption-' + i);
      if (cap) cap.textContent = 'Where on the floor, at ' + m.z + ' m eye height, a person sees “' + m.target + '” at t = ' + f.t + ' s: ' + m.visible[Number(slider.value)] + ' % of the floor sees it (north up); follows the frame slider above.';
    });
  }
  slider.addEventListener('input', show);
  document.querySelectorAll('input[name=kind]').forEach(function (el) {
    el.addEventListener('change', function () { kind = el.value; show(); });
  });
  show();
})();"#;

const STYLE: &str = "body{font:15px/1.45 system-ui,sans-serif;max-width:1000px;margin:1.5em auto;padding:0 1em;color:#222}\
h1{font-size:1.5em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}\
table{border-collapse:collapse;margin:.5em 0}th,td{text-align:left;padding:2px 8px;border-bottom:1px solid #e3e3e3;vertical-align:top}\
table.kv th{white-space:nowrap;color:#555}code{font-size:.9em;word-break:break-all}\
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}figure.frame img{width:480px;image-rendering:pixelated}\
figcaption,.caption{color:#444;font-size:.92em;max-width:760px}td.lost{color:#b00}td.visible{color:#070}\
.slider{margin:.5em 0}.slider input[type=range]{width:420px;vertical-align:middle}ul.warnings li{color:#8a5a00}\
footer{margin:2em 0 1em;color:#666;font-size:.9em}";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped() {
        assert_eq!(esc("<a & 'b'>\""), "&lt;a &amp; &#39;b&#39;&gt;&quot;");
        assert_eq!(time_label(30.0042), "30");
        assert_eq!(time_label(2.5), "2.5");
    }
}
