//! Issue 12: `sightline view`, the viewer's server. Its API refuses requests without the run's
//! token (401), answers bad parameters with 400 and a message, serves only the embedded assets
//! and the API, bounds concurrent renders, and its `optical_depth` equals the command's array
//! for the same camera and time to 1e-6. The command prints its address first and stops on
//! SIGINT. On the paper's 0.5 m case (shared data) it prints the timings of a moving frame and
//! of time scrubbing.
mod common;
use common::*;
use sightline::view::Viewer;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A scene on the shipped room fire seen from `eye` towards `look_at`, with `frames` and
/// `extra_output` TOML lines.
fn scene(
    dir: &Path,
    eye: [f64; 3],
    look_at: [f64; 3],
    resolution: [usize; 2],
    frames: &str,
    extra_output: &str,
) -> PathBuf {
    let text = format!(
        r#"[data]
path = "{data}"
[optics]
preset = "polystyrene"
[camera]
eye = {eye:?}
look_at = {look_at:?}
viewport_distance_m = 1.0
viewport_width_m = 2.4
viewport_height_m = 1.6
resolution = {resolution:?}
[frames]
{frames}
[output]
dir = "{out}"
animation = "none"
{extra_output}
[[sign]]
name = "exit sign"
centre = [15.0, 0.0, 2.5]
width_m = 1.2
height_m = 0.4
width_direction = [1.0, 0.0, 0.0]
[[target]]
name = "window centre"
centre = [30.0, 15.0, 6.0]
width_m = 2.0
height_m = 2.0
width_direction = [0.0, 1.0, 0.0]
[[map]]
name = "exit sign"
target = "exit sign"
z_m = 1.8
spacing_m = 1.0
"#,
        data = room_fire_data().display(),
        out = dir.join("out").display(),
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

const EYE: [f64; 3] = [0.5, 15.0, 2.0];
const LOOK: [f64; 3] = [30.0, 15.0, 2.0];

fn viewer(dir: &Path, frames: &str) -> Viewer {
    let path = scene(dir, EYE, LOOK, [60, 40], frames, "");
    let plan = sightline::scene::plan_from_file(&path).unwrap();
    Viewer::start(plan, 0).unwrap()
}

/// An HTTP/1.0 GET (the server then closes the connection after its answer).
fn request(port: u16, method: &str, path: &str, host: &str) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    write!(
        s,
        "{method} {path} HTTP/1.0\r\nHost: {host}\r\nContent-Length: 0\r\n\r\n"
    )
    .unwrap();
    let mut buf = Vec::new();
    s.read_to_end(&mut buf).unwrap();
    let end = buf.windows(4).position(|w| w == b"\r\n\r\n").expect("an HTTP answer") + 4;
    let head = String::from_utf8_lossy(&buf[..end]).to_string();
    let status = head.split_whitespace().nth(1).unwrap().parse().unwrap();
    (status, buf[end..].to_vec())
}

fn get(port: u16, path: &str) -> (u16, Vec<u8>) {
    request(port, "GET", path, &format!("127.0.0.1:{port}"))
}

fn error_of(body: &[u8]) -> String {
    let v: serde_json::Value = serde_json::from_slice(body).unwrap();
    v["error"].as_str().unwrap().to_string()
}

/// The float32 values and shape of a `.npy` body.
fn npy(body: &[u8]) -> (Vec<usize>, Vec<f32>) {
    assert_eq!(&body[..6], b"\x93NUMPY");
    let len = u16::from_le_bytes([body[8], body[9]]) as usize;
    let header = std::str::from_utf8(&body[10..10 + len]).unwrap();
    assert!(header.contains("'descr': '<f4'"), "{header}");
    assert!(header.contains("'fortran_order': False"), "{header}");
    let shape: Vec<usize> = header
        .split('(')
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let data = body[10 + len..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    (shape, data)
}

fn xyz(p: [f64; 3]) -> String {
    format!("{},{},{}", p[0], p[1], p[2])
}

#[test]
fn issue_12_every_api_request_needs_the_token() {
    let dir = tempfile::tempdir().unwrap();
    let v = viewer(dir.path(), "times_s = [60.0, 240.0]");
    let port = v.port();
    assert!(v.url().starts_with(&format!("http://127.0.0.1:{port}/?token=")));
    assert_eq!(v.token().len(), 32);
    assert!(v.token().bytes().all(|b| b.is_ascii_hexdigit()));
    let wrong = "0".repeat(32);
    for api in [
        "/api/scene",
        "/api/geometry",
        "/api/optical_depth?t=60",
        "/api/frame?t=60",
        "/api/targets",
        "/api/nothing",
    ] {
        let sep = if api.contains('?') { '&' } else { '?' };
        let (status, body) = get(port, api);
        assert_eq!(status, 401, "{api} without a token");
        assert!(error_of(&body).contains("token"), "{api}");
        assert_eq!(
            get(port, &format!("{api}{sep}token={wrong}")).0,
            401,
            "{api} with a wrong token"
        );
        assert_eq!(
            get(port, &format!("{api}{sep}token=")).0,
            401,
            "{api} with an empty token"
        );
    }
    // A token from another run of the viewer does not work either.
    let other = viewer(dir.path(), "times_s = [60.0]");
    assert_ne!(other.token(), v.token());
    assert_eq!(get(port, &format!("/api/scene?token={}", other.token())).0, 401);
    // Accepted.
    let (status, body) = get(port, &format!("/api/scene?token={}", v.token()));
    assert_eq!(status, 200);
    let scene: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(scene["times"], serde_json::json!([60.0, 240.0]));
    assert_eq!(scene["camera"]["resolution"], serde_json::json!([60, 40]));
    assert_eq!(scene["targets"].as_array().unwrap().len(), 2);
    assert_eq!(scene["maps"][0]["name"], "exit sign");
    let (status, body) = get(port, &format!("/api/optical_depth?t=60&token={}", v.token()));
    assert_eq!(status, 200);
    assert_eq!(npy(&body).0, vec![40, 60]);
    other.stop();
    v.stop();
}

#[test]
fn issue_12_bad_parameters_are_400_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let v = viewer(dir.path(), "times_s = [60.0, 240.0]");
    let (port, tok) = (v.port(), v.token().to_string());
    let cases = [
        ("t=abc", "`t`"),
        ("t=NaN", "`t`"),
        ("t=1e9", "outside the frames"),
        ("t=-100", "outside the frames"),
        ("", "`t` (s) is required"),
        ("t=60&eye=1,2&look_at=30,15,2", "`eye`"),
        ("t=60&eye=1,2,x&look_at=30,15,2", "`eye`"),
        ("t=60&eye=1,15,2", "together"),
        ("t=60&look_at=30,15,2", "together"),
        ("t=60&eye=1,15,2&look_at=1,15,2", "camera"),
        ("t=60&eye=1,15,2&look_at=1,15,9", "camera"),
        ("t=60&eye=-5,15,2&look_at=30,15,2", "camera.eye"),
        ("t=60&eye=15,15,50&look_at=30,15,2", "camera.eye"),
        ("t=60&width=0", "`width`"),
        ("t=60&width=-3", "`width`"),
        ("t=60&height=100000", "`height`"),
        ("t=60&width=2000&height=2000", "over the limit"),
        ("t=60&zoom=2", "unknown parameter `zoom`"),
        ("t=60&t=240", "twice"),
    ];
    for endpoint in ["optical_depth", "frame"] {
        for (q, expect) in cases {
            let (status, body) = get(port, &format!("/api/{endpoint}?token={tok}&{q}"));
            assert_eq!(status, 400, "{endpoint}?{q}: {}", String::from_utf8_lossy(&body));
            let msg = error_of(&body);
            assert!(msg.contains(expect), "{endpoint}?{q}: {msg}");
        }
    }
    let (status, body) = get(port, &format!("/api/targets?token={tok}&width=10"));
    assert_eq!(status, 400);
    assert!(error_of(&body).contains("unknown parameter `width`"));
    assert_eq!(get(port, &format!("/api/scene?token={tok}&x=1")).0, 400);
    // A refused camera leaves the server working.
    assert_eq!(get(port, &format!("/api/optical_depth?token={tok}&t=60")).0, 200);
    v.stop();
}

#[test]
fn issue_12_only_the_embedded_assets_and_the_api_are_served() {
    let dir = tempfile::tempdir().unwrap();
    let v = viewer(dir.path(), "times_s = [60.0]");
    let port = v.port();
    let (status, page) = get(port, "/");
    assert_eq!(status, 200);
    let page = String::from_utf8(page).unwrap();
    assert!(page.contains("<canvas id=\"view\""));
    assert!(
        !page.contains("http://") && !page.contains("https://"),
        "the page loads nothing from elsewhere"
    );
    assert_eq!(get(port, "/viewer.js").0, 200);
    assert_eq!(get(port, "/viewer.css").0, 200);
    for path in [
        "/Cargo.toml",
        "/../Cargo.toml",
        "/%2e%2e/Cargo.toml",
        "/assets/view/viewer.js",
        "/src/main.rs",
        "/etc/passwd",
        "//etc/passwd",
        "/index.html/../../Cargo.toml",
    ] {
        assert_eq!(get(port, path).0, 404, "{path}");
    }
    assert_eq!(get(port, &format!("/api/../Cargo.toml?token={}", v.token())).0, 404);
    assert_eq!(request(port, "POST", "/api/scene", &format!("127.0.0.1:{port}")).0, 405);
    // A page of another site that resolves its name to 127.0.0.1 (DNS rebinding) is refused.
    assert_eq!(
        request(
            port,
            "GET",
            &format!("/api/scene?token={}", v.token()),
            "evil.example:80"
        )
        .0,
        403
    );
    assert_eq!(
        request(
            port,
            "GET",
            &format!("/api/scene?token={}", v.token()),
            &format!("localhost:{port}")
        )
        .0,
        200
    );
    // The server listens on 127.0.0.1 only, and the port closes when it stops.
    v.stop();
    assert!(
        TcpStream::connect(("127.0.0.1", port)).is_err(),
        "the port is closed after stop"
    );
}

#[test]
fn issue_12_optical_depth_equals_the_commands_array() {
    let moved = ([5.0, 10.0, 2.5], [25.0, 21.0, 3.5]);
    for (eye, look) in [(EYE, LOOK), moved] {
        for per_frame in [false, true] {
            let dir = tempfile::tempdir().unwrap();
            let extra = if per_frame { "per_frame_arrays = true" } else { "" };
            let path = scene(dir.path(), eye, look, [60, 40], "times_s = [60.0, 240.0]", extra);
            let plan = sightline::scene::plan_from_file(&path).unwrap();
            sightline::render(&plan, true).unwrap();
            let out = dir.path().join("out");
            // The viewer of the scene's own camera, asked for this camera and time.
            let v = Viewer::start(plan, 0).unwrap();
            for (k, t) in [(0, 60.0), (1, 240.0)] {
                let cli = frame_f32(&out, "optical_depth", k);
                let q = format!(
                    "/api/optical_depth?token={}&t={t}&eye={}&look_at={}&width=60&height=40",
                    v.token(),
                    xyz(eye),
                    xyz(look)
                );
                let (status, body) = get(v.port(), &q);
                assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
                let (shape, api) = npy(&body);
                assert_eq!(shape, vec![40, 60]);
                assert_eq!(api.len(), cli.len());
                let worst = api
                    .iter()
                    .zip(&cli)
                    .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
                    .fold(0.0f32, f32::max);
                assert!(worst <= 1e-6, "eye {eye:?} t {t}: worst difference {worst}");
                assert!(cli.iter().any(|&x| x > 0.1), "the frame has smoke");
            }
            v.stop();
        }
    }
}

/// The page's frame: τ, opacity and visibility distance of the job, and the targets' times of
/// loss equal to the first frame the command's `targets.csv` says is not visible.
#[test]
fn issue_12_frames_and_targets_come_from_the_job() {
    let dir = tempfile::tempdir().unwrap();
    let path = scene(
        dir.path(),
        EYE,
        LOOK,
        [60, 40],
        "start_s = 0.0\nend_s = 300.0\nstride = 3",
        "",
    );
    let plan = sightline::scene::plan_from_file(&path).unwrap();
    sightline::render(&plan, true).unwrap();
    let v = Viewer::start(plan, 0).unwrap();
    let tok = v.token().to_string();
    let (status, body) = get(v.port(), &format!("/api/frame?token={tok}&t=240"));
    assert_eq!(status, 200);
    let n = u32::from_le_bytes([body[0], body[1], body[2], body[3]]) as usize;
    let header: serde_json::Value = serde_json::from_slice(&body[4..4 + n]).unwrap();
    let (w, h) = (
        header["width"].as_u64().unwrap() as usize,
        header["height"].as_u64().unwrap() as usize,
    );
    assert_eq!((w, h), (60, 40));
    assert_eq!(header["time_s"], 240.0);
    assert_eq!(
        header["arrays"],
        serde_json::json!(["optical_depth", "opacity", "visibility_distance_m"])
    );
    let start = (4 + n).div_ceil(4) * 4;
    let floats: Vec<f32> = body[start..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    assert_eq!(floats.len(), 3 * w * h);
    let (tau, opacity, distance) = (&floats[..w * h], &floats[w * h..2 * w * h], &floats[2 * w * h..]);
    let out = dir.path().join("out");
    let k = (240.0f64 / 15.0).round() as usize;
    assert_eq!(tau, frame_f32(&out, "optical_depth", k).as_slice());
    assert_eq!(opacity, frame_f32(&out, "opacity", k).as_slice());
    assert_eq!(distance, frame_f32(&out, "visibility_distance", k).as_slice());
    let mean: f64 = opacity.iter().map(|&o| f64::from(o)).sum::<f64>() / (w * h) as f64;
    assert!((header["stats"]["mean_opacity"].as_f64().unwrap() - mean).abs() < 1e-6);
    assert_eq!(header["maps"][0]["states"].as_array().unwrap().len(), 30 * 30);
    // Times of loss.
    let csv = std::fs::read_to_string(out.join("targets.csv")).unwrap();
    let (status, body) = get(v.port(), &format!("/api/targets?token={tok}"));
    assert_eq!(status, 200);
    let info: serde_json::Value = serde_json::from_slice(&body).unwrap();
    for target in ["exit sign", "window centre"] {
        let lost_cli = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|c| c[2] == target && c[7] == "0")
            .map(|c| c[1].parse::<f64>().unwrap());
        let t = info["targets"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["name"] == target)
            .unwrap();
        assert_eq!(t["lost_at_s"].as_f64(), lost_cli, "{target}");
    }
    assert!(
        info["targets"][1]["lost_at_s"].as_f64().is_some(),
        "the centre window is lost behind the plume"
    );
    // The geometry: the boundary of the room in materials the clear scene uses.
    let (status, geo) = get(v.port(), &format!("/api/geometry?token={tok}"));
    assert_eq!(status, 200);
    let word = |i: usize| u32::from_le_bytes([geo[4 * i], geo[4 * i + 1], geo[4 * i + 2], geo[4 * i + 3]]) as usize;
    let (tri, lines, surfaces) = (word(0), word(1), word(2));
    assert!(tri > 1000 && tri % 3 == 0 && surfaces <= tri && lines == 8);
    // Corners: position (3 f32), material, plane; line ends: position, material.
    assert_eq!(geo.len(), 12 + tri * 20 + lines * 16);
    let (_, scene) = get(v.port(), &format!("/api/scene?token={tok}"));
    let scene: serde_json::Value = serde_json::from_slice(&scene).unwrap();
    let labels: Vec<String> = scene["materials"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["label"].as_str().unwrap().to_string())
        .collect();
    for want in ["(floor)", "(ceiling)", "(wall)", "(opening)", "exit sign"] {
        assert!(labels.iter().any(|l| l.contains(want)), "{want} in {labels:?}");
    }
    v.stop();
}

#[test]
fn issue_12_concurrent_renders_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let v = viewer(dir.path(), "times_s = [60.0, 240.0]");
    let (port, tok) = (v.port(), v.token().to_string());
    let threads: Vec<_> = (0..24)
        .map(|i| {
            let tok = tok.clone();
            std::thread::spawn(move || {
                let eye = [1.0 + 0.5 * i as f64, 15.0, 2.0];
                get(
                    port,
                    &format!(
                        "/api/optical_depth?token={tok}&t=240&eye={}&look_at=30,15,2&width=120&height=80",
                        xyz(eye)
                    ),
                )
                .0
            })
        })
        .collect();
    let statuses: Vec<u16> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    // Each is rendered or told the server is busy (the pool's own test counts the bound).
    assert!(statuses.iter().all(|&s| s == 200 || s == 503), "{statuses:?}");
    assert!(statuses.contains(&200));
    // Still answering afterwards.
    assert_eq!(get(port, &format!("/api/optical_depth?token={tok}&t=60")).0, 200);
    v.stop();
}

#[test]
fn issue_12_a_bare_case_gets_an_observer_who_can_stand() {
    let plan = sightline::view::plan_for(&room_fire_data()).unwrap();
    let eye = plan.cameras[0].camera.eye();
    assert!((eye[2] - 1.8).abs() < 1e-9, "{eye:?}");
    let v = Viewer::start(plan, 0).unwrap();
    let (status, body) = get(v.port(), &format!("/api/optical_depth?token={}&t=300", v.token()));
    assert_eq!(status, 200);
    assert_eq!(npy(&body).0, vec![160, 240]);
    v.stop();
    let missing = sightline::view::plan_for(Path::new("no/such/case")).unwrap_err();
    assert!(missing.to_string().contains("no such scene file or case"));
}

#[test]
fn issue_12_view_command_prints_its_address_and_stops_on_sigint() {
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    let path = scene(dir.path(), EYE, LOOK, [60, 40], "times_s = [60.0]", "");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_sightline"))
        .args(["view", path.to_str().unwrap(), "--no-browser", "--port", "0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line
        .trim_end()
        .strip_prefix("sightline view: http://127.0.0.1:")
        .unwrap_or_else(|| panic!("first line: {line:?}"));
    let (port, token) = url.split_once("/?token=").unwrap();
    let port: u16 = port.parse().unwrap();
    assert!(
        token.len() == 32 && token.bytes().all(|b| b.is_ascii_hexdigit()),
        "{token}"
    );
    assert_eq!(get(port, &format!("/api/optical_depth?token={token}&t=60")).0, 200);
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "still running 10 s after SIGINT"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(status.success() || status.code() == Some(130), "{status:?}");
    assert!(TcpStream::connect(("127.0.0.1", port)).is_err(), "the port is closed");
    // A busy port is an error naming it.
    let holder = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let busy = holder.local_addr().unwrap().port();
    let o = sightline(&[
        "view",
        path.to_str().unwrap(),
        "--no-browser",
        "--port",
        &busy.to_string(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains(&format!("127.0.0.1:{busy}")));
}

/// The page's frame at `q` (after the token): its JSON header and its f32 arrays.
fn bundle(port: u16, tok: &str, q: &str) -> (serde_json::Value, Vec<f32>) {
    let (status, body) = get(port, &format!("/api/frame?token={tok}&{q}"));
    assert_eq!(status, 200, "{q}: {}", String::from_utf8_lossy(&body));
    let n = u32::from_le_bytes([body[0], body[1], body[2], body[3]]) as usize;
    let header: serde_json::Value = serde_json::from_slice(&body[4..4 + n]).unwrap();
    let start = (4 + n).div_ceil(4) * 4;
    let floats = body[start..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    (header, floats)
}

/// A moving frame (`quality=moving`: traced in one pass for a new camera, then the product of
/// the camera's table once the same camera asks again) carries the same τ as the still frame
/// of the job, to 1e-6, on every path (and only τ: the page derives the opacity); a bad
/// `quality` is a 400.
#[test]
fn issue_12_moving_frames_equal_the_still_frames() {
    let dir = tempfile::tempdir().unwrap();
    let v = viewer(dir.path(), "times_s = [60.0, 120.0, 240.0]");
    let (port, tok) = (v.port(), v.token().to_string());
    let cam = "eye=4,12,2.5&look_at=28,17,3&width=60&height=40";
    let mut paths = Vec::new();
    for t in [240.0, 60.0, 120.0, 240.0] {
        let (moving, m) = bundle(port, &tok, &format!("t={t}&{cam}&quality=moving"));
        let (still, s) = bundle(port, &tok, &format!("t={t}&{cam}"));
        assert_eq!(moving["quality"], "moving");
        assert_eq!(still["quality"], "still");
        assert_eq!(moving["arrays"], serde_json::json!(["optical_depth"]));
        assert_eq!(m.len(), 60 * 40);
        assert_eq!(moving["time_s"], still["time_s"]);
        let worst = m
            .iter()
            .zip(&s[..60 * 40])
            .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
            .fold(0.0f32, f32::max);
        let path = moving["path"].as_str().unwrap().to_string();
        assert!(worst <= 1e-6, "t = {t} ({path}): worst difference {worst}");
        assert!(m[..60 * 40].iter().any(|&x| x > 0.1), "t = {t}: smoke in view");
        let mean = still["stats"]["mean_opacity"].as_f64().unwrap();
        assert!((moving["stats"]["mean_opacity"].as_f64().unwrap() - mean).abs() < 1e-6);
        paths.push(path);
    }
    // New camera: one pass; asked again: its table is built, then kept.
    assert_eq!(paths, ["direct", "new table", "table", "table"]);
    let (status, body) = get(port, &format!("/api/frame?token={tok}&t=60&quality=fast"));
    assert_eq!(status, 400);
    assert!(error_of(&body).contains("`quality`"));
    // A moving camera whose eye is outside the domain is refused like a still one.
    let (status, body) = get(
        port,
        &format!("/api/frame?token={tok}&t=60&eye=-5,15,2&look_at=30,15,2&quality=moving"),
    );
    assert_eq!(status, 400);
    assert!(error_of(&body).contains("camera.eye"));
    v.stop();
}

/// The speed targets, on the paper's 0.5 m case: a moving camera's 240×160 frame (a new camera
/// each time, over HTTP, as the page asks while moving), and scrubbing time with a still camera
/// (its table kept). Prints the figures; timings are not asserted.
#[test]
fn issue_12_paper_case_timings() {
    let Some(data) = sightline_testkit::shared_data("room_fire/openfoam_0.5m") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/room_fire/scene.toml"))
        .unwrap()
        .replace("path = \"data\"", &format!("path = {:?}", data.display().to_string()))
        .replace("gallery_dir = \"../../docs/gallery\"", "");
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, text).unwrap();
    let plan = sightline::scene::plan_from_file(&path).unwrap();
    let v = Viewer::start(plan, 0).unwrap();
    let tok = v.token().to_string();
    let frame = |eye: [f64; 3], t: f64, quality: &str| {
        let clock = Instant::now();
        let (status, body) = get(
            v.port(),
            &format!(
                "/api/frame?token={tok}&t={t}&eye={}&look_at=30,15,2&width=240&height=160&quality={quality}",
                xyz(eye)
            ),
        );
        let total = clock.elapsed().as_secs_f64() * 1e3;
        assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
        let n = u32::from_le_bytes([body[0], body[1], body[2], body[3]]) as usize;
        let header: serde_json::Value = serde_json::from_slice(&body[4..4 + n]).unwrap();
        eprintln!(
            "  {quality} t = {t:5.1} s: {total:6.1} ms over HTTP, {} , server {}",
            header["path"], header["server_ms"]
        );
        total
    };
    // The frames' α are read into memory in the background at start; let that finish.
    frame([0.5, 15.0, 2.0], 0.0, "still");
    std::thread::sleep(Duration::from_secs(3));
    let cpu0 = cpu_ms();
    let mut moving: Vec<f64> = (0..12)
        .map(|i| frame([1.0 + 0.4 * i as f64, 15.0 - 0.2 * i as f64, 2.0], 240.0, "moving"))
        .collect();
    let cpu_moving = (cpu_ms() - cpu0) / moving.len() as f64;
    let mut scrubbing: Vec<f64> = (0..=60)
        .map(|k| frame([4.2, 13.4, 2.0], 5.0 * k as f64, "moving"))
        .collect();
    let first_scrub = scrubbing[..2].to_vec();
    scrubbing.drain(..2);
    moving.sort_by(f64::total_cmp);
    scrubbing.sort_by(f64::total_cmp);
    let median = |v: &[f64]| v[v.len() / 2];
    eprintln!(
        "issue 12 timings (0.5 m paper case, 240×160, {} threads, over HTTP): moving camera median {:.1} ms (max {:.1}); scrubbing median {:.1} ms (max {:.1}; the first two, which build the camera's table: {:.1}, {:.1} ms)",
        rayon::current_num_threads(),
        median(&moving),
        moving[moving.len() - 1],
        median(&scrubbing),
        scrubbing[scrubbing.len() - 1],
        first_scrub[0],
        first_scrub[1],
    );
    // The machine is shared: CPU time per frame (all threads of this process, server and
    // client) says what an idle machine would take, about half of it on 2 cores.
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    eprintln!(
        "issue 12 timings: CPU time per moving frame {cpu_moving:.1} ms (load average {})",
        load.split_whitespace().next().unwrap_or("?")
    );
    v.stop();
}

/// CPU time this process has used (ms, user + system, all threads), from `/proc/self/stat`
/// (clock ticks of 10 ms); 0 where there is no `/proc`.
fn cpu_ms() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<f64> = after.split_whitespace().filter_map(|x| x.parse().ok()).collect();
    // utime and stime, fields 14 and 15 of the file: after the name and the state letter
    // (not a number), the 11th and 12th numbers.
    match (f.get(10), f.get(11)) {
        (Some(u), Some(s)) => (u + s) * 10.0,
        _ => 0.0,
    }
}
