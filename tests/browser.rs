//! The HTML replay in a real browser: headless Chromium loads the page from a
//! file, runs its script for a few seconds of virtual time, and we read the
//! DOM (`<body data-status>` and `<pre id="errors">`) and a screenshot.
//!
//! Skips with a message only when Chromium is missing and this is not CI;
//! with `CI=true` a missing browser fails the test (.ci/run installs it).

use crate::render_sample as sample;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The browser binary: `$CHROMIUM`, else `chromium` or `chromium-browser` on PATH.
fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser"] {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// The browser, or `None` after printing why the test is skipped; panics in CI.
fn browser_or_skip() -> Option<PathBuf> {
    match chromium() {
        Some(p) => Some(p),
        None if std::env::var("CI").is_ok_and(|v| v == "true") => {
            panic!("CI=true but chromium is not installed (apt-get install -y chromium)")
        }
        None => {
            println!(
                "SKIPPED: chromium is not installed, so the replay was not opened in a browser \
                 (apt-get install -y chromium to run this test)"
            );
            None
        }
    }
}

fn work_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-qdwa-browser-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs headless Chromium on `page` with `extra` flags; returns its standard
/// output (written to a file: a dumped DOM is larger than a pipe's buffer).
fn run_chromium(browser: &Path, page: &Path, extra: &[String], dir: &Path) -> String {
    let profile = dir.join(format!("profile-{}", extra.len()));
    std::fs::create_dir_all(&profile).unwrap();
    let stdout_path = dir.join(format!("stdout-{}.txt", extra.len()));
    let stderr_path = dir.join(format!("stderr-{}.txt", extra.len()));
    let mut cmd = Command::new(browser);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--virtual-time-budget=3000",
    ])
    .arg(format!("--user-data-dir={}", profile.display()))
    .args(extra)
    .arg(format!("file://{}", page.display()))
    .stdin(Stdio::null())
    .stdout(std::fs::File::create(&stdout_path).unwrap())
    .stderr(std::fs::File::create(&stderr_path).unwrap());
    let mut child = cmd.spawn().expect("chromium starts");
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("chromium did not finish within 120 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let status = child.wait().unwrap();
    assert!(
        status.success(),
        "chromium failed: {}",
        std::fs::read_to_string(&stderr_path).unwrap_or_default()
    );
    std::fs::read_to_string(&stdout_path).unwrap()
}

/// The `data-status` of `<body>` and the text of `<pre id="errors">` in a dumped DOM.
fn status_and_errors(dom: &str) -> (String, String) {
    let body = dom.find("<body").expect("a body element");
    let tag = &dom[body..body + dom[body..].find('>').unwrap()];
    let status = tag
        .split("data-status=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap_or("")
        .to_string();
    let pre = dom.find("<pre id=\"errors\">").expect("the errors element");
    let rest = &dom[pre + "<pre id=\"errors\">".len()..];
    let errors = rest[..rest.find("</pre>").unwrap()].trim().to_string();
    (status, errors)
}

/// A 1000 x 800 screenshot of `page`: its pixels, the bytes per pixel and
/// its size.
fn screenshot(browser: &Path, page: &Path, dir: &Path) -> (Vec<u8>, usize, (u32, u32)) {
    let shot = dir.join("shot.png");
    run_chromium(
        browser,
        page,
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=1000,800".to_string(),
        ],
        dir,
    );
    let bytes = std::fs::read(&shot).expect("a screenshot was written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (buf, info.color_type.samples(), (info.width, info.height))
}

#[test]
fn replay_runs_in_headless_chromium() {
    let Some(browser) = browser_or_skip() else {
        return;
    };
    let dir = work_dir("ok");
    let page = dir.join("replay.html");
    let run = sample::sample_run("dynamic-state1", false);
    std::fs::write(&page, iaco_qdwa::render::replay_html(&run).unwrap()).unwrap();

    let dom = run_chromium(&browser, &page, &["--dump-dom".to_string()], &dir);
    let (status, errors) = status_and_errors(&dom);
    assert_eq!(errors, "", "the page reported script errors");
    assert_eq!(
        status, "ok",
        "the page did not report its first frames drawn"
    );
    // The readout shows the run's numbers.
    assert!(dom.contains("id=\"ro-step\""));
    assert!(
        dom.contains(&format!("/ {}", run.trace.len() - 1)),
        "step count shown"
    );

    let (buf, ch, size) = screenshot(&browser, &page, &dir);
    assert_eq!(size, (1000, 800));
    let px: Vec<&[u8]> = buf.chunks(ch).collect();
    let grey: Vec<f64> = px
        .iter()
        .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
        .collect();
    let mean = grey.iter().sum::<f64>() / grey.len() as f64;
    let var = grey.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / grey.len() as f64;
    assert!(var > 300.0, "the screenshot is blank (variance {var})");
    // The map's blocked cells are black on the canvas; the global path is red.
    let black = px
        .iter()
        .filter(|p| p[0] < 20 && p[1] < 20 && p[2] < 20)
        .count();
    assert!(black > 20_000, "black map cells: {black} pixels");
    let red = px
        .iter()
        .filter(|p| p[0] > 190 && p[1] < 60 && p[2] < 60)
        .count();
    assert!(red > 200, "the red global path: {red} pixels");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_script_error_is_seen_in_the_dom() {
    let Some(browser) = browser_or_skip() else {
        return;
    };
    // The detector itself: a page whose drawing code throws must not say ok.
    let dir = work_dir("error");
    let page = dir.join("broken.html");
    let run = sample::sample_run("dynamic-state1", false);
    let html = iaco_qdwa::render::replay_html(&run).unwrap().replacen(
        "ctx.drawImage(base, 0, 0);",
        "ctx.drawImage(missingCanvas, 0, 0);",
        1,
    );
    assert!(html.contains("missingCanvas"));
    std::fs::write(&page, html).unwrap();
    let dom = run_chromium(&browser, &page, &["--dump-dom".to_string()], &dir);
    let (status, errors) = status_and_errors(&dom);
    assert_eq!(status, "error");
    assert!(errors.contains("missingCanvas"), "{errors}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run that planned its route again shows the route in force in orange,
/// with its legend entry, and no script error.
#[test]
fn the_replay_draws_the_route_planned_again() {
    let Some(browser) = browser_or_skip() else {
        return;
    };
    let dir = work_dir("replan");
    let page = dir.join("replay.html");
    let mut run = sample::sample_run("dynamic-unknown-static", false);
    run.replans = vec![iaco_qdwa::nav::Replanned {
        t: 0.0,
        step: 0,
        path: vec![[1.5, 1.5], [15.0, 3.0], [28.5, 18.5]],
    }];
    let html = iaco_qdwa::render::replay_html(&run).unwrap();
    assert!(html.contains("lg-replan"));
    std::fs::write(&page, html).unwrap();
    let dom = run_chromium(&browser, &page, &["--dump-dom".to_string()], &dir);
    let (status, errors) = status_and_errors(&dom);
    assert_eq!(errors, "", "the page reported script errors");
    assert_eq!(status, "ok");
    let (buf, ch, _) = screenshot(&browser, &page, &dir);
    let orange = buf
        .chunks(ch)
        .filter(|p| p[0] > 200 && (100..170).contains(&p[1]) && p[2] < 60)
        .count();
    assert!(orange > 200, "the orange route in force: {orange} pixels");
    let _ = std::fs::remove_dir_all(&dir);
}
