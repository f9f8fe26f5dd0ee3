//! Figures and the replay from real-looking data: an embedded scenario, real
//! A*/Theta* plans and a tracked trace (tests/support/render_sample.rs), each
//! checked as a file a reader would open: well-formed SVG with the expected
//! elements and legend text, a decodable non-blank PNG with the expected
//! colours, and a self-contained replay page. Set `RENDER_SAMPLES=DIR` to keep
//! the files for a look.

use crate::support;

use crate::render_sample as sample;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use iaco_qdwa::experiment::{Row, Table};
use iaco_qdwa::render::{self, Band, ConvergenceSeries, Format, RenderInput, RunFile, parse_input};
use iaco_qdwa::rng::stream_rng;
use rand::RngExt;
use support::bin;

/// Keeps a copy under `$RENDER_SAMPLES` when set.
fn keep(name: &str, bytes: &[u8]) {
    if let Ok(dir) = std::env::var("RENDER_SAMPLES") {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(Path::new(&dir).join(name), bytes).unwrap();
    }
}

/// A small well-formedness check of XML: every tag closes in order, attributes
/// are quoted, comments and declarations are skipped. Returns the element names.
fn check_xml(text: &str) -> Vec<String> {
    let mut stack: Vec<String> = Vec::new();
    let mut names = Vec::new();
    let b = text.as_bytes();
    let mut i = 0;
    let mut root_closed = false;
    while i < b.len() {
        if b[i] != b'<' {
            assert!(
                !root_closed || b[i].is_ascii_whitespace(),
                "text after the root element at byte {i}"
            );
            i += 1;
            continue;
        }
        if text[i..].starts_with("<!--") {
            i += text[i..].find("-->").expect("unclosed comment") + 3;
            continue;
        }
        if text[i..].starts_with("<?") || text[i..].starts_with("<!") {
            i += text[i..].find('>').expect("unclosed declaration") + 1;
            continue;
        }
        // Find the end of the tag, skipping quoted attribute values.
        let mut j = i + 1;
        let mut quote = None;
        while j < b.len() {
            match (quote, b[j]) {
                (None, b'"') | (None, b'\'') => quote = Some(b[j]),
                (Some(q), c) if c == q => quote = None,
                (None, b'>') => break,
                (None, b'<') => panic!("'<' inside a tag at byte {j}"),
                _ => {}
            }
            j += 1;
        }
        assert!(j < b.len(), "unclosed tag at byte {i}");
        let tag = &text[i + 1..j];
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack
                .pop()
                .unwrap_or_else(|| panic!("</{name}> closes nothing"));
            assert_eq!(open, name.trim(), "</{}> closes <{open}>", name.trim());
            if stack.is_empty() {
                root_closed = true;
            }
        } else {
            let name: String = tag
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '/')
                .collect();
            assert!(!name.is_empty(), "empty tag name at byte {i}");
            names.push(name.clone());
            if !tag.ends_with('/') {
                stack.push(name);
            } else if stack.is_empty() {
                root_closed = true;
            }
        }
        i = j + 1;
    }
    assert!(stack.is_empty(), "unclosed elements: {stack:?}");
    assert!(root_closed, "no root element");
    names
}

/// The SVG as text, checked well-formed with an `<svg>` root of `w x h`.
fn check_svg(bytes: &[u8]) -> String {
    let s = String::from_utf8(bytes.to_vec()).expect("SVG is UTF-8");
    let names = check_xml(&s);
    assert_eq!(names.first().map(String::as_str), Some("svg"));
    s
}

/// A decoded PNG: width, height and RGB(A) pixels.
struct Png {
    width: u32,
    height: u32,
    rgb: Vec<[u8; 3]>,
}

fn decode_png(bytes: &[u8]) -> Png {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes.to_vec()));
    let mut reader = decoder.read_info().expect("PNG header decodes");
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).expect("PNG data decodes");
    assert_eq!((info.width, info.height), (w, h));
    let ch = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("unexpected colour type {other:?}"),
    };
    let rgb = buf[..info.buffer_size()]
        .chunks(ch)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    Png {
        width: w,
        height: h,
        rgb,
    }
}

impl Png {
    /// Variance of the grey level: 0 for a blank image.
    fn variance(&self) -> f64 {
        let g: Vec<f64> = self
            .rgb
            .iter()
            .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
            .collect();
        let m = g.iter().sum::<f64>() / g.len() as f64;
        g.iter().map(|v| (v - m).powi(2)).sum::<f64>() / g.len() as f64
    }

    /// Pixels within `tol` of `c` in every channel.
    fn count(&self, c: [u8; 3], tol: u8) -> usize {
        self.rgb
            .iter()
            .filter(|p| (0..3).all(|i| p[i].abs_diff(c[i]) <= tol))
            .count()
    }
}

fn run() -> RunFile {
    sample::sample_run("dynamic-state1", false)
}

#[test]
fn run_map_svg_has_map_paths_and_legend() {
    // With the planner's own path recorded, the route is named as made from it.
    let mut planned = run();
    planned.plan_path = planned.global_path.clone();
    planned.plan_length_m = Some(planned.global_path_length_m);
    let svg = render::render_run_map(&planned, Format::Svg).unwrap();
    assert!(
        check_svg(&svg).contains("global path, route from the astar plan"),
        "the legend names the route as made from the plan"
    );
    let r = run();
    assert_eq!(
        r.outcome.name(),
        "success",
        "the sample run reaches the goal"
    );
    assert!(
        r.trace.mode.iter().any(|m| m.name() == "avoid"),
        "the sample meets obstacles"
    );
    let svg = render::render_run_map(&r, Format::Svg).unwrap();
    keep("run-map.svg", &svg);
    let s = check_svg(&svg);
    assert!(s.contains("<polyline"), "paths are polylines");
    assert!(s.contains("<rect"), "cells are rectangles");
    for label in [
        "obstacle (known map)",
        "global path, astar",
        "executed trajectory",
        "moving obstacle track",
        "moving obstacle at start",
        "sensing range 4 m",
        "start",
        "goal",
        "x (m)",
        "y (m)",
        "dynamic-state1",
    ] {
        assert!(s.contains(label), "legend or axes lack {label:?}");
    }
    assert!(!s.contains("collision"), "no collision in a successful run");
    // The trajectory is drawn as one polyline with a point per trace entry.
    let longest = s
        .split("<polyline")
        .skip(1)
        .map(|p| {
            p.split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .split(' ')
                .count()
        })
        .max()
        .unwrap();
    assert!(
        longest >= r.trace.len() - 1,
        "{longest} vs {}",
        r.trace.len()
    );
}

#[test]
fn run_map_png_is_a_picture_of_the_run() {
    let r = sample::sample_run("dynamic-unknown-static", false);
    assert!(
        !r.unknown_cells.is_empty(),
        "this scenario has unknown cells"
    );
    let bytes = render::render_run_map(&r, Format::Png).unwrap();
    keep("run-map-unknown.png", &bytes);
    let png = decode_png(&bytes);
    assert!(
        png.width >= 600 && png.height >= 400,
        "{} x {}",
        png.width,
        png.height
    );
    assert!(png.variance() > 500.0, "not blank: {}", png.variance());
    assert!(png.count([0, 0, 0], 10) > 2000, "blocked cells are black");
    assert!(
        png.count([240, 190, 0], 12) > 200,
        "unknown cells are yellow"
    );
    assert!(png.count([220, 20, 20], 40) > 100, "the global path is red");
    assert!(png.count([0, 90, 200], 40) > 100, "the trajectory is blue");
    assert!(
        png.count([255, 255, 255], 0) > png.rgb.len() / 4,
        "mostly white paper"
    );
}

#[test]
fn run_map_has_equal_axis_scales() {
    // 30 x 20 m map: the plotting area's aspect must be 3:2. Find the map frame
    // in the SVG: the rectangle drawn last before the obstacles with the frame colour.
    let r = run();
    let s = String::from_utf8(render::render_run_map(&r, Format::Svg).unwrap()).unwrap();
    let frame = s
        .lines()
        .find(|l| l.contains("<rect") && l.contains("stroke=\"#5A5A5A\""))
        .expect("map frame");
    let num = |k: &str| -> f64 {
        frame
            .split(&format!(" {k}=\""))
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let (w, h) = (num("width"), num("height"));
    assert!(((w / h) - 1.5).abs() < 0.01, "{w} x {h}");
}

#[test]
fn collision_is_marked() {
    let r = sample::sample_run("dynamic-state1-centred", true);
    assert_eq!(r.outcome.name(), "collision");
    let svg = render::render_run_map(&r, Format::Svg).unwrap();
    keep("run-map-collision.svg", &svg);
    assert!(check_svg(&svg).contains("collision"));
    let bytes = render::render_run_map(&r, Format::Png).unwrap();
    keep("run-map-collision.png", &bytes);
    let png = decode_png(&bytes);
    assert!(png.count([200, 0, 0], 20) > 30, "the X is drawn");
}

#[test]
fn old_runs_without_extension_fields_render() {
    // Only docs/design.md's fields: no map, start, goal, sensing range.
    let mut v = serde_json::to_value(run()).unwrap();
    for k in [
        "map",
        "unknown_cells",
        "sensing_range",
        "goal",
        "start",
        "collision",
    ] {
        v.as_object_mut().unwrap().remove(k);
    }
    let text = serde_json::to_string(&v).unwrap();
    let RenderInput::Run(old) = parse_input(&text, Path::new("old.json")).unwrap() else {
        panic!("a run");
    };
    assert!(old.map.is_none());
    let s = check_svg(&render::render_run_map(&old, Format::Svg).unwrap());
    assert!(s.contains("executed trajectory") && s.contains("goal"));
    assert!(!s.contains("obstacle (known map)"));
    let html = render::replay_html(&old).unwrap();
    assert!(html.contains("run-data"));
}

#[test]
fn speed_figure_has_three_panels_and_avoid_shading() {
    let r = run();
    let svg = render::render_speed(&r, Format::Svg).unwrap();
    keep("speed.svg", &svg);
    let s = check_svg(&svg);
    for label in [
        "v (m/s)",
        "omega (rad/s)",
        "theta (rad)",
        "t (s)",
        "avoid mode",
    ] {
        assert!(s.contains(label), "lacks {label:?}");
    }
    let bytes = render::render_speed(&r, Format::Png).unwrap();
    keep("speed.png", &bytes);
    let png = decode_png(&bytes);
    assert!(png.variance() > 100.0);
    assert!(
        png.count([255, 205, 150], 6) > 1000,
        "avoid spans are shaded"
    );
    assert!(png.count([0, 90, 200], 40) > 300, "the curves are drawn");
    // Two runs compared on one time axis (Fig. 7: DWA against QDWA).
    let mut other = sample::sample_run("dynamic-state2", false);
    other.local = "qdwa".into();
    let pair = [r.clone(), other];
    keep(
        "speed-compare.png",
        &render::render_speed_compare(&pair, Format::Png).unwrap(),
    );
    let svg = render::render_speed_compare(&pair, Format::Svg).unwrap();
    keep("speed-compare.svg", &svg);
    let s = check_svg(&svg);
    assert!(s.contains("astar + dwa, seed 7") && s.contains("astar + qdwa, seed 7"));
    assert!(!s.contains("avoid mode"), "no shading when runs overlap");
    let spans = render::timeseries::avoid_spans(&r);
    assert!(!spans.is_empty());
    for (a, b) in &spans {
        assert!(a < b);
    }
}

#[test]
fn plan_figure_shows_both_planners_and_explored_cells() {
    let fig = sample::sample_plans();
    let svg = render::render_plan_map(&fig, Format::Svg).unwrap();
    keep("plan-map.svg", &svg);
    let s = check_svg(&svg);
    for label in [
        "astar, length",
        "theta-star, length",
        "explored cell",
        "x (column)",
        "y (row from the top)",
    ] {
        assert!(s.contains(label), "lacks {label:?}");
    }
    let bytes = render::render_plan_map(&fig, Format::Png).unwrap();
    keep("plan-map.png", &bytes);
    let png = decode_png(&bytes);
    assert!(
        png.count([205, 205, 205], 3) > 2000,
        "explored cells are grey"
    );
    assert!(png.count([0, 0, 0], 10) > 2000, "blocked cells are black");
    // Square map, square plot: the image is wider than tall only by the legend.
    assert!(png.height > 700);
}

#[test]
fn plan_figure_rejects_cells_off_the_map() {
    let mut fig = sample::sample_plans();
    fig.plans[0].explored.push([99, 0]);
    let e = render::render_plan_map(&fig, Format::Svg).unwrap_err();
    let n = fig.plans[0].explored.len() - 1;
    assert_eq!(e.field(), Some(format!("plans[0].explored[{n}]").as_str()));
    assert!(e.message().contains("off the 32 x 32 map"), "{e}");
}

#[test]
fn plan_figure_rejects_path_points_off_the_map_and_found_without_path() {
    // The tester's cases: a negative column, a point far off a 32 x 32 map,
    // one just past the last column; each names its path index.
    for (point, i) in [([-1.0, 2.0], 1), ([100.0, 200.0], 1), ([32.0, 0.0], 1)] {
        let mut fig = sample::sample_plans();
        let path = &mut fig.plans[0].path;
        assert!(path.len() > 2);
        path[i] = point;
        let e = render::render_plan_map(&fig, Format::Svg).unwrap_err();
        assert_eq!(e.kind(), iaco_qdwa::ErrorKind::BadInput, "{e}");
        assert_eq!(
            e.field(),
            Some(format!("plans[0].path[{i}]").as_str()),
            "{e}"
        );
        assert!(e.message().contains("off the 32 x 32 map"), "{e}");
        assert!(e.message().contains("expected x in [0, 31]"), "{e}");
    }
    // The last cell and a point between centres are on the map.
    let mut fig = sample::sample_plans();
    fig.plans[0].path.insert(1, [31.0, 31.0]);
    fig.plans[0].path.insert(1, [0.5, 30.5]);
    render::render_plan_map(&fig, Format::Svg).unwrap();
    // `found: true` needs a path; `found: false` may have none.
    let mut fig = sample::sample_plans();
    fig.plans[1].path.clear();
    let e = render::render_plan_map(&fig, Format::Svg).unwrap_err();
    assert_eq!(e.field(), Some("plans[1].path"), "{e}");
    assert!(
        e.message()
            .contains("`found` is true but the path is empty"),
        "{e}"
    );
    fig.plans[1].found = false;
    render::render_plan_map(&fig, Format::Svg).unwrap();
}

/// Best-so-far curves of a noisy decreasing search, per run.
fn fake_runs(seed: u64, runs: usize, iters: usize, start: f64, end: f64) -> Vec<Vec<f64>> {
    (0..runs)
        .map(|r| {
            let mut rng = stream_rng(seed, r as u64);
            let mut best = f64::INFINITY;
            (0..iters)
                .map(|i| {
                    let f = (-(i as f64) / (iters as f64 / 5.0)).exp();
                    let v = end + (start - end) * f * (0.6 + 0.8 * rng.random::<f64>());
                    if i > 0 || rng.random::<f64>() < 0.7 {
                        best = best.min(v);
                    }
                    best
                })
                .collect()
        })
        .collect()
}

#[test]
fn convergence_figure_has_one_curve_and_band_per_algorithm() {
    let series = vec![
        ConvergenceSeries {
            algorithm: "aco".into(),
            runs: fake_runs(1, 10, 100, 60.0, 36.0),
        },
        ConvergenceSeries {
            algorithm: "iaco".into(),
            runs: fake_runs(2, 10, 100, 50.0, 33.0),
        },
    ];
    assert!(
        series[0].runs.iter().any(|r| !r[0].is_finite()),
        "some runs start without a path"
    );
    let svg = render::render_convergence(&series, Band::MinMax, "", Format::Svg).unwrap();
    keep("convergence.svg", &svg);
    let s = check_svg(&svg);
    for label in [
        "aco (mean of 10 runs)",
        "iaco (mean of 10 runs)",
        "min to max",
        "iteration",
    ] {
        assert!(s.contains(label), "lacks {label:?}");
    }
    assert_eq!(s.matches("<polygon").count(), 2, "one band per algorithm");
    let bytes = render::render_convergence(&series, Band::Std, "static map", Format::Png).unwrap();
    keep("convergence.png", &bytes);
    let png = decode_png(&bytes);
    assert!(png.variance() > 100.0);
    assert!(png.count([0, 114, 178], 20) > 300, "first series colour");
    assert!(png.count([213, 94, 0], 20) > 300, "second series colour");
    // No finite value at all is bad input.
    let empty = vec![ConvergenceSeries {
        algorithm: "x".into(),
        runs: vec![vec![f64::NAN]],
    }];
    assert!(render::render_convergence(&empty, Band::Std, "", Format::Svg).is_err());
}

fn table() -> Table {
    let mut rng = stream_rng(3, 0);
    let mut sample = |m: f64, s: f64| -> Vec<f64> {
        (0..20)
            .map(|_| m + s * (rng.random::<f64>() - 0.5) * 3.4)
            .collect()
    };
    Table {
        id: "table3".into(),
        title: "Static map: path length".into(),
        scenario: "static-simple".into(),
        rows: vec![
            Row::new(
                "aco",
                20,
                20,
                &[("length", sample(38.0, 1.5)), ("turns", sample(9.0, 2.0))],
            )
            .with_paper("length", 37.8),
            Row::new(
                "iaco",
                20,
                20,
                &[("length", sample(33.2, 0.4)), ("turns", sample(5.0, 1.0))],
            )
            .with_paper("length", 32.9),
            Row::new("astar", 20, 20, &[("length", sample(32.5, 0.0))]),
            Row::new("pso", 20, 0, &[]),
        ],
        notes: vec![],
    }
}

#[test]
fn bar_chart_has_bars_intervals_and_paper_values() {
    let t = table();
    let svg = render::render_bars(&t, "length", Format::Svg).unwrap();
    keep("bars.svg", &svg);
    let s = check_svg(&svg);
    for label in [
        "aco",
        "iaco",
        "astar",
        "pso",
        "no data",
        "paper",
        "95% CI",
        "length (cells)",
    ] {
        assert!(s.contains(label), "lacks {label:?}");
    }
    let bytes = render::render_bars(&t, "turns", Format::Png).unwrap();
    keep("bars.png", &bytes);
    let png = decode_png(&bytes);
    assert!(png.variance() > 100.0);
    let e = render::render_bars(&t, "speed", Format::Svg).unwrap_err();
    assert!(
        e.message().contains("expected one of: length, turns"),
        "{e}"
    );
}

#[test]
fn replay_is_self_contained_and_embeds_the_run() {
    let r = run();
    let html = render::replay_html(&r).unwrap();
    keep("replay.html", html.as_bytes());
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "no network references"
    );
    assert!(!html.contains("<script src"), "no external scripts");
    assert!(!html.contains("<link"), "no external style sheets");
    for control in [
        "id=\"play\"",
        "id=\"slider\"",
        "id=\"speed\"",
        "value=\"0.25\"",
        "value=\"8\"",
        "id=\"ro-v\"",
        "id=\"ro-omega\"",
        "id=\"ro-mode\"",
    ] {
        assert!(html.contains(control), "lacks {control}");
    }
    // The embedded JSON is the run.
    let start = html
        .find("<script type=\"application/json\" id=\"run-data\"")
        .unwrap();
    let body = &html[start..];
    let json = &body[body.find('>').unwrap() + 1..body.find("</script>").unwrap()];
    let back: RunFile = serde_json::from_str(json).unwrap();
    assert_eq!(back.scenario, r.scenario);
    assert_eq!(back.trace.len(), r.trace.len());
    assert_eq!(back.obstacles.len(), r.obstacles.len());
    assert_eq!(back.map, r.map);
    let worst = back
        .trace
        .x
        .iter()
        .zip(&r.trace.x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "positions survive the embedding: {worst}");
}

// ---- the command line ----

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-qdwa-render-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn cli_renders_a_run_as_svg_png_html_and_speed() {
    let run_path = tmp("run.json");
    std::fs::write(&run_path, serde_json::to_string(&run()).unwrap()).unwrap();
    for (out, figure, check) in [
        ("map.svg", None, "svg"),
        ("map.png", None, "png"),
        ("replay.html", None, "html"),
        ("speed.png", Some("speed"), "png"),
    ] {
        let out = tmp(out);
        let mut cmd = bin();
        cmd.arg("render").arg(&run_path).arg("--out").arg(&out);
        if let Some(f) = figure {
            cmd.args(["--figure", f]);
        }
        let o = cmd.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(&out).unwrap();
        match check {
            "svg" => {
                check_svg(&bytes);
            }
            "png" => assert!(decode_png(&bytes).variance() > 100.0),
            _ => assert!(String::from_utf8(bytes).unwrap().contains("run-data")),
        }
    }
    // Speed of two runs.
    let out = tmp("speed2.svg");
    let o = bin()
        .arg("render")
        .arg(&run_path)
        .args(["--figure", "speed", "--with"])
        .arg(&run_path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(check_svg(&std::fs::read(&out).unwrap()).contains("2 runs on the same time axis"));
    // A replay into a PNG, or a speed figure into HTML, is bad input.
    let o = bin()
        .arg("render")
        .arg(&run_path)
        .args(["--figure", "replay", "--out"])
        .arg(tmp("x.png"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = bin()
        .arg("render")
        .arg(&run_path)
        .args(["--figure", "bars", "--out"])
        .arg(tmp("x.svg"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--figure"));
}

#[test]
fn cli_bad_json_names_file_line_and_column() {
    let p = tmp("bad.json");
    std::fs::write(&p, "{\n  \"trace\": {\n    \"t\": [0.0, 0.1,,]\n  }\n}\n").unwrap();
    let o = bin()
        .arg("render")
        .arg(&p)
        .arg("--out")
        .arg(tmp("bad.svg"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("{}:3:", p.display())), "{err}");
    assert!(err.contains("column 20"), "{err}");
    assert!(!err.contains("panicked"));
    // A type error: a string where a number belongs.
    let mut v = serde_json::to_value(run()).unwrap();
    v["trace"]["v"][2] = serde_json::json!("fast");
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let o = bin()
        .arg("render")
        .arg(&p)
        .arg("--out")
        .arg(tmp("bad.svg"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("invalid type") && err.contains("expected a `navigate --json` run"),
        "{err}"
    );
    // Arrays of different lengths.
    let mut v = serde_json::to_value(run()).unwrap();
    v["trace"]["omega"].as_array_mut().unwrap().pop();
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
    let o = bin()
        .arg("render")
        .arg(&p)
        .arg("--out")
        .arg(tmp("bad.svg"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("trace.omega"));
    // Missing file, unknown extension.
    let o = bin()
        .arg("render")
        .arg(tmp("missing.json"))
        .arg("--out")
        .arg(tmp("x.svg"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = bin()
        .arg("render")
        .arg(&p)
        .arg("--out")
        .arg(tmp("x.pdf"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".svg, .png, .html or .csv"));
}

/// The `plan --json` line of `planner` from (1, 1) to (30, 30) on `map`.
fn plan_line(map: &Path, planner: &str) -> String {
    let o = bin()
        .args([
            "plan",
            "--planner",
            planner,
            "--start",
            "1,1",
            "--goal",
            "30,30",
        ])
        .args(["--json", "--map"])
        .arg(map)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn cli_renders_real_plan_output_on_its_map() {
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/random-32-32-20.map");
    let mut lines = String::new();
    for planner in ["astar", "theta-star", "any-angle"] {
        lines.push_str(&plan_line(&map, planner));
    }
    let p = tmp("plans.jsonl");
    std::fs::write(&p, &lines).unwrap();
    // Without a map: bad input naming --map.
    let o = bin()
        .arg("render")
        .arg(&p)
        .arg("--out")
        .arg(tmp("plans.svg"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--map"));
    let out = tmp("plans.svg");
    let o = bin()
        .arg("render")
        .arg(&p)
        .arg("--map")
        .arg(&map)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = check_svg(&std::fs::read(&out).unwrap());
    keep("plans-cli.svg", s.as_bytes());
    for planner in ["astar, length", "theta-star, length", "any-angle, length"] {
        assert!(s.contains(planner), "lacks {planner}");
    }
}

#[test]
fn cli_renders_results_bars_and_convergence() {
    let mut series = BTreeMap::new();
    series.insert(
        "convergence".to_string(),
        serde_json::json!([
            {"algorithm": "aco", "runs": fake_runs(5, 4, 30, 50.0, 35.0)},
            {"algorithm": "iaco", "runs": [[40.0, 36.0, null], [null, 38.0, 34.0]]},
        ]),
    );
    let results = iaco_qdwa::experiment::Results {
        experiment: "static".into(),
        seed: 1,
        runs: 20,
        tables: vec![table()],
        series,
        overrides: Vec::new(),
    };
    let p = tmp("results.json");
    std::fs::write(&p, serde_json::to_string_pretty(&results).unwrap()).unwrap();
    let out = tmp("bars.svg");
    let o = bin()
        .arg("render")
        .arg(&p)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(check_svg(&std::fs::read(&out).unwrap()).contains("length (cells)"));
    let o = bin()
        .arg("render")
        .arg(&p)
        .args(["--metric", "turns", "--table", "table3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(check_svg(&std::fs::read(&out).unwrap()).contains("turns (turning points)"));
    let o = bin()
        .arg("render")
        .arg(&p)
        .args(["--table", "nope", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let conv = tmp("conv.png");
    let o = bin()
        .arg("render")
        .arg(&p)
        .args(["--figure", "convergence", "--band", "std", "--out"])
        .arg(&conv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(decode_png(&std::fs::read(&conv).unwrap()).variance() > 100.0);
    let conv = tmp("conv-p10-p90.svg");
    let o = bin()
        .arg("render")
        .arg(&p)
        .args(["--figure", "convergence", "--band", "p10-p90", "--out"])
        .arg(&conv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = check_svg(&std::fs::read(&conv).unwrap());
    assert!(
        s.contains("10 % to 90 % quantile"),
        "no quantile band legend"
    );
    let o = bin()
        .arg("render")
        .arg(&p)
        .args(["--figure", "convergence", "--band", "p10p90", "--out"])
        .arg(&conv)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "a misspelt band is a usage error");
}

#[test]
fn truncated_or_odd_inputs_are_errors_not_panics() {
    let text = serde_json::to_string(&run()).unwrap();
    let p = Path::new("cut.json");
    let mut rng = stream_rng(11, 0);
    for _ in 0..60 {
        let mut cut = rng.random_range(0..text.len());
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        let e = parse_input(&text[..cut], p).unwrap_err();
        assert_eq!(e.file(), Some(p));
        assert!(e.line().is_some(), "{e}");
    }
    // A strip of a map, a one-entry trace, no global path: drawn, padded, not stretched.
    let mut v = serde_json::to_value(run()).unwrap();
    v["map"] = serde_json::json!({"rows": ["..@@@@@@@@@@@@@@@@@@@@@@@@@@@@@@@@@@@@.."]});
    v["unknown_cells"] = serde_json::json!([[1, 0]]);
    v["global_path"] = serde_json::json!([]);
    for k in ["t", "x", "y", "theta", "v", "omega", "mode"] {
        let first = v["trace"][k][0].clone();
        v["trace"][k] = serde_json::json!([first]);
    }
    v["trace"]["x"] = serde_json::json!([0.5]);
    v["trace"]["y"] = serde_json::json!([0.5]);
    v["obstacles"] = serde_json::json!([{"radius": 0.0, "x": [3.0], "y": [0.5]}]);
    let RenderInput::Run(strip) = parse_input(&v.to_string(), p).unwrap() else {
        panic!("a run")
    };
    for f in [Format::Svg, Format::Png] {
        render::render_run_map(&strip, f).unwrap();
        render::render_speed(&strip, f).unwrap();
    }
    let bytes = render::render_run_map(&strip, Format::Png).unwrap();
    keep("strip.png", &bytes);
    let png = decode_png(&bytes);
    assert!(
        png.height >= 300,
        "a 40 x 1 map gets a readable plot: {}",
        png.height
    );
    render::replay_html(&strip).unwrap();
    // A mode that is neither `track` nor `avoid` is refused when the run is
    // read (the trace's modes are typed), naming the entry.
    let mut w = v.clone();
    *w.pointer_mut("/trace/mode").unwrap() = serde_json::json!(["fly"]);
    let e = parse_input(&w.to_string(), p).unwrap_err();
    assert_eq!(e.field(), Some("trace.mode[0]"), "{e}");
    assert!(e.to_string().contains("`track`"), "{e}");
    // Unknown cells off the map, unequal obstacle arrays: bad input naming the field.
    for (path, value, field) in [
        (
            "/unknown_cells",
            serde_json::json!([[40, 0]]),
            "unknown_cells[0]",
        ),
        (
            "/obstacles",
            serde_json::json!([{"radius": 1.0, "x": [1.0], "y": []}]),
            "obstacles[0]",
        ),
        ("/map/rows", serde_json::json!(["..", "..."]), "map.rows[1]"),
        ("/map/rows", serde_json::json!(["..?"]), "map.rows[0]"),
        ("/sensing_range", serde_json::json!(-1.0), "sensing_range"),
    ] {
        let mut w = v.clone();
        *w.pointer_mut(path).unwrap() = value;
        let RenderInput::Run(bad) = parse_input(&w.to_string(), p).unwrap() else {
            panic!("a run")
        };
        let e = render::render_run_map(&bad, Format::Svg).unwrap_err();
        assert_eq!(e.field(), Some(field), "{e}");
        assert!(render::replay_html(&bad).is_err());
    }
}

#[test]
fn cli_renders_a_real_navigate_run() {
    // The simulator's own `navigate --json` output (without the map
    // extension until navigate emits it) loads as a RunFile and renders.
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/dynamic-state1.toml");
    let o = bin()
        .arg("navigate")
        .arg(&scenario)
        .args(["--global", "astar", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = tmp("navigate.json");
    std::fs::write(&p, &o.stdout).unwrap();
    let text = String::from_utf8(o.stdout).unwrap();
    let RenderInput::Run(run) = parse_input(&text, &p).unwrap() else {
        panic!("navigate --json is a run");
    };
    assert!(run.trace.len() > 10);
    assert_eq!(run.obstacles.len(), 3);
    assert!(run.obstacles.iter().all(|o| o.x.len() == run.trace.len()));
    for (out, figure) in [
        ("nav-map.svg", "map"),
        ("nav-speed.png", "speed"),
        ("nav.html", "replay"),
    ] {
        let out = tmp(out);
        let o = bin()
            .arg("render")
            .arg(&p)
            .args(["--figure", figure, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(&out).unwrap();
        keep(out.file_name().unwrap().to_str().unwrap(), &bytes);
        match figure {
            "map" => {
                let s = check_svg(&bytes);
                assert!(s.contains("executed trajectory") && s.contains("moving obstacle track"));
            }
            "speed" => assert!(decode_png(&bytes).variance() > 100.0),
            _ => assert!(String::from_utf8(bytes).unwrap().contains("dynamic-state1")),
        }
    }
}

/// `render results.json --figure convergence` draws the curves an
/// `experiment static` keeps per map (`series.MAP-convergence`).
#[test]
fn the_convergence_curves_of_an_experiment_are_drawn() {
    let dir = tmp("conv-exp");
    let _ = std::fs::remove_dir_all(&dir);
    let o = bin()
        .args([
            "experiment",
            "static",
            "--runs",
            "2",
            "--jobs",
            "1",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let results = dir.join("results.json");
    let render = |extra: &[&str], out: &str| {
        bin()
            .arg("render")
            .arg(&results)
            .args(["--figure", "convergence"])
            .args(extra)
            .arg("--out")
            .arg(dir.join(out))
            .output()
            .unwrap()
    };
    let o = render(&["--table", "static-simple"], "simple.svg");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(dir.join("simple.svg")).unwrap();
    assert!(svg.contains("static-simple: best length per iteration"));
    assert!(svg.contains("iaco (mean of 2 runs)"), "legend");
    // A table's id picks its map.
    let o = render(&["--table", "table3"], "by-id.svg");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(dir.join("by-id.svg")).unwrap(),
        std::fs::read(dir.join("simple.svg")).unwrap()
    );
    let o = render(&["--table", "table9"], "none.svg");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("a table measured on it: static-complex, static-simple"),
        "{err}"
    );
    assert!(
        err.contains("results.json: --table: "),
        "names the file: {err}"
    );
}

/// Options a figure does not read are refused, naming the option; a
/// byte-order mark at the start of an input is not content.
#[test]
fn options_the_figure_does_not_read_are_refused_and_a_bom_is_skipped() {
    let run_path = tmp("opts-run.json");
    let json = serde_json::to_string(&run()).unwrap();
    std::fs::write(&run_path, format!("\u{feff}{json}")).unwrap();
    let out = tmp("opts.svg");
    let o = bin()
        .arg("render")
        .arg(&run_path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (option, value) in [
        ("--metric", "length"),
        ("--table", "table3"),
        ("--band", "std"),
        ("--map", "x.map"),
    ] {
        let o = bin()
            .arg("render")
            .arg(&run_path)
            .args([option, value, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{option}: {err}");
        assert!(
            err.contains(&format!("{option}: applies to")) && err.contains("not to figure map"),
            "{err}"
        );
    }
}

/// The lines of a CSV file written by `render`, split at commas (the data
/// these tests write holds no quoted field), after checking the CRLF ends.
fn csv_lines(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with("\r\n"), "RFC 4180 line ends");
    text.split("\r\n")
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

/// `render INPUT --out FILE.csv` writes the input's data: a run's trace with
/// the obstacles' positions, plan paths, convergence curves and result tables,
/// every value read back equal to the one in the input; a figure option is
/// refused (exit 2) and nothing is written.
#[test]
fn cli_writes_the_data_of_every_input_as_csv() {
    let render_csv = |input: &Path, out: &Path, extra: &[&str]| {
        bin()
            .arg("render")
            .arg(input)
            .arg("--out")
            .arg(out)
            .args(extra)
            .output()
            .unwrap()
    };
    // A run: a line per trace step.
    let r = run();
    let run_path = tmp("csv-run.json");
    std::fs::write(&run_path, serde_json::to_string(&r).unwrap()).unwrap();
    let out = tmp("trace.csv");
    let o = render_csv(&run_path, &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines = csv_lines(&out);
    let mut header = vec!["t", "x", "y", "theta", "v", "omega", "mode"];
    let names: Vec<String> = (0..r.obstacles.len())
        .flat_map(|i| [format!("obstacle{i}_x"), format!("obstacle{i}_y")])
        .collect();
    header.extend(names.iter().map(String::as_str));
    assert_eq!(lines[0], header);
    assert_eq!(lines.len(), r.trace.len() + 1);
    assert!(!r.obstacles.is_empty());
    for k in [0, r.trace.len() / 2, r.trace.len() - 1] {
        let l = &lines[k + 1];
        let val = |i: usize| l[i].parse::<f64>().unwrap();
        assert_eq!(val(0), r.trace.t[k]);
        assert_eq!(val(1), r.trace.x[k]);
        assert_eq!(val(2), r.trace.y[k]);
        assert_eq!(val(5), r.trace.omega[k]);
        assert_eq!(l[6], r.trace.mode[k].name());
        let last = r.obstacles.len() - 1;
        let [ox, oy] = r.obstacles[last].at(k).unwrap();
        assert_eq!((val(7 + 2 * last), val(8 + 2 * last)), (ox, oy));
    }
    // Results: a line per metric of each row, the paper's value beside it.
    let mut results = iaco_qdwa::experiment::Results {
        experiment: "static".into(),
        seed: 1,
        runs: 20,
        tables: vec![table()],
        series: BTreeMap::new(),
        overrides: vec![],
    };
    results.tables[0].scenario = "static-simple".into();
    let res_path = tmp("csv-results.json");
    std::fs::write(&res_path, serde_json::to_string(&results).unwrap()).unwrap();
    let out = tmp("results.csv");
    assert!(render_csv(&res_path, &out, &[]).status.success());
    let lines = csv_lines(&out);
    assert_eq!(lines[0][..3], ["table", "scenario", "algorithm"]);
    // aco and iaco: length, turns; astar: length; pso: no metric.
    assert_eq!(lines.len(), 1 + 2 + 2 + 1 + 1);
    let aco_length = lines
        .iter()
        .find(|l| l[2] == "aco" && l[8] == "length")
        .unwrap();
    let row = &results.tables[0].rows[0];
    assert_eq!(
        aco_length[9].parse::<f64>().unwrap(),
        row.metrics["length"].mean
    );
    assert_eq!(aco_length[15], "37.8");
    let pso = lines.iter().find(|l| l[2] == "pso").unwrap();
    assert_eq!((pso[4].as_str(), pso[8].as_str()), ("0", ""));
    // Convergence curves: a line per iteration of each run, null as empty.
    let conv = serde_json::json!({
        "title": "t",
        "series": [{"algorithm": "iaco", "runs": [[40.0, 36.0, null], [null, 38.0]]}]
    });
    let conv_path = tmp("csv-conv.json");
    std::fs::write(&conv_path, conv.to_string()).unwrap();
    let out = tmp("conv.csv");
    assert!(render_csv(&conv_path, &out, &[]).status.success());
    let lines = csv_lines(&out);
    assert_eq!(lines[0], ["algorithm", "run", "iteration", "best"]);
    assert_eq!(lines[3], ["iaco", "0", "2", ""]);
    assert_eq!(lines[5], ["iaco", "1", "1", "38"]);
    // Plans: a line per path point.
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/random-32-32-20.map");
    let line = plan_line(&map, "astar");
    let plan: render::PlanResult = serde_json::from_str(&line).unwrap();
    let plan_path = tmp("csv-plan.jsonl");
    std::fs::write(&plan_path, &line).unwrap();
    let out = tmp("plan.csv");
    assert!(render_csv(&plan_path, &out, &[]).status.success());
    let lines = csv_lines(&out);
    assert_eq!(lines.len(), plan.path.len() + 1);
    assert_eq!(lines[1][..7], ["0", "astar", "1", "1", "30", "30", "true"]);
    let last = lines.last().unwrap();
    assert_eq!(
        last[10].parse::<f64>().unwrap(),
        plan.path.last().unwrap()[0]
    );
    // A figure option with a CSV output: refused, nothing written.
    let out = tmp("refused.csv");
    let o = render_csv(&run_path, &out, &["--figure", "map"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--figure"));
    assert!(!out.exists());
}
