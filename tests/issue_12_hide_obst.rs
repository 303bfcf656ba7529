//! Issue 12: `sightline view` on an FDS case whose obstruction disappears during the run
//! (`HIDE_OBST`). The committed two-mesh room (`testdata/fds/room_fire_2mesh`, 3 frames at about
//! 120, 150 and 180 s) gets a `HIDE_OBST` line, written here, removing obstruction 3 of mesh 1 —
//! the partition x = 4.9–5.0 m, y = 0–3 m, z = 0–3 m (its `OBST` line in the `.smv`) — at
//! 165 s. Truth: the partition's box from the `.smv` (the clear scene of state 0 has its face at
//! x = 4.9 m, that of state 1 none), the job's frame states, and the command's `optical_depth`
//! arrays of the same scene (which the job traces in each frame's geometry), to 1e-6 on the
//! viewer's one-pass and table paths.
mod common;
use sightline::view::Viewer;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The fixture copied into `dir`, with the `HIDE_OBST` event appended; returns the `.smv`.
fn case_with_event(dir: &Path) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("testdata/fds/room_fire_2mesh");
    let case = dir.join("case");
    std::fs::create_dir_all(&case).unwrap();
    for e in std::fs::read_dir(&src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), case.join(e.file_name())).unwrap();
    }
    let smv = case.join("model.smv");
    let mut text = std::fs::read_to_string(&smv).unwrap();
    // Mesh 1, obstruction 3, hidden from 165 s on.
    text.push_str("\nHIDE_OBST     1\n     3     165.00\n");
    std::fs::write(&smv, text).unwrap();
    smv
}

fn scene(dir: &Path, smv: &Path) -> PathBuf {
    let text = format!(
        r#"[data]
path = "{smv}"
[camera]
eye = [2.0, 1.5, 1.5]
look_at = [9.0, 1.5, 1.5]
viewport_distance_m = 1.0
viewport_width_m = 2.4
viewport_height_m = 1.6
resolution = [48, 32]
[frames]
start_s = 0.0
end_s = 300.0
stride = 1
[output]
dir = "{out}"
animation = "none"
"#,
        smv = smv.display(),
        out = dir.join("out").display(),
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn get(port: u16, path: &str) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    write!(s, "GET {path} HTTP/1.0\r\nHost: 127.0.0.1:{port}\r\n\r\n").unwrap();
    let mut buf = Vec::new();
    s.read_to_end(&mut buf).unwrap();
    let end = buf.windows(4).position(|w| w == b"\r\n\r\n").unwrap() + 4;
    let head = String::from_utf8_lossy(&buf[..end]).to_string();
    (
        head.split_whitespace().nth(1).unwrap().parse().unwrap(),
        buf[end..].to_vec(),
    )
}

fn floats(b: &[u8]) -> Vec<f32> {
    b.chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

fn words(b: &[u8]) -> Vec<u32> {
    b.chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// Area (m²) of the triangles of a `/api/geometry` body that lie in the plane x = `x` within
/// y ∈ [y0, y1].
fn area_in_plane_x(geo: &[u8], x: f32, y0: f32, y1: f32) -> f64 {
    let w = words(&geo[..12]);
    let corners = w[0] as usize;
    let pos = floats(&geo[12..12 + 12 * corners]);
    let mut area = 0.0;
    for t in 0..corners / 3 {
        let p: Vec<[f64; 3]> = (0..3)
            .map(|k| {
                let i = 9 * t + 3 * k;
                [f64::from(pos[i]), f64::from(pos[i + 1]), f64::from(pos[i + 2])]
            })
            .collect();
        let on = p.iter().all(|q| {
            (q[0] - f64::from(x)).abs() < 1e-4 && q[1] >= f64::from(y0) - 1e-4 && q[1] <= f64::from(y1) + 1e-4
        });
        if on {
            let (a, b) = (
                [p[1][1] - p[0][1], p[1][2] - p[0][2]],
                [p[2][1] - p[0][1], p[2][2] - p[0][2]],
            );
            area += 0.5 * (a[0] * b[1] - a[1] * b[0]).abs();
        }
    }
    area
}

#[test]
fn issue_12_view_shows_the_geometry_of_the_state_at_each_time() {
    let dir = tempfile::tempdir().unwrap();
    let smv = case_with_event(dir.path());
    let path = scene(dir.path(), &smv);
    let plan = sightline::scene::plan_from_file(&path).unwrap();
    sightline::render(&plan, true).unwrap();
    let out = dir.path().join("out");
    let v = Viewer::start(plan, 0).unwrap();
    let (port, tok) = (v.port(), v.token().to_string());

    let (status, body) = get(port, &format!("/api/scene?token={tok}"));
    assert_eq!(status, 200);
    let scene: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let times: Vec<f64> = serde_json::from_value(scene["times"].clone()).unwrap();
    assert_eq!(times.len(), 3, "{times:?}");
    // Frames before 165 s in state 0, the one after in state 1, which lacks one obstruction.
    let states: Vec<usize> = serde_json::from_value(scene["frame_states"].clone()).unwrap();
    let want: Vec<usize> = times.iter().map(|&t| usize::from(t >= 165.0)).collect();
    assert_eq!(states, want);
    assert_eq!(scene["geometry_states"].as_array().unwrap().len(), 2);
    assert_eq!(scene["geometry_states"][0]["removed"], serde_json::json!([]));
    assert_eq!(scene["geometry_states"][1]["removed"].as_array().unwrap().len(), 1);

    // The partition's face towards the eye (x = 4.9 m, y 0–3 m, z 0–3 m: 9 m²) is there in
    // state 0 and gone in state 1; the rest of the room stays.
    let (s0, g0) = get(port, &format!("/api/geometry?token={tok}"));
    let (s0b, g0b) = get(port, &format!("/api/geometry?token={tok}&state=0"));
    let (s1, g1) = get(port, &format!("/api/geometry?token={tok}&state=1"));
    assert_eq!((s0, s0b, s1), (200, 200, 200));
    assert_eq!(g0, g0b);
    let before = area_in_plane_x(&g0, 4.9, 0.0, 3.0);
    let after = area_in_plane_x(&g1, 4.9, 0.0, 3.0);
    assert!((before - 9.0).abs() < 1e-3, "partition face in state 0: {before} m²");
    assert!(after < 1e-9, "partition face in state 1: {after} m²");
    let corners = |g: &[u8]| words(&g[..4])[0];
    assert!(
        corners(&g1) > corners(&g0) / 2 && corners(&g1) > 100,
        "state 1 still has the room: {} corners, state 0 {}",
        corners(&g1),
        corners(&g0)
    );
    let (status, body) = get(port, &format!("/api/geometry?token={tok}&state=2"));
    assert_eq!(status, 400, "{}", String::from_utf8_lossy(&body));
    assert!(String::from_utf8_lossy(&body).contains("`state`"));

    // τ for the scene's camera at every frame, asked twice (one pass, then the table), equals
    // the command's array of that frame, traced by the job in that frame's geometry.
    for _ in 0..2 {
        for (k, t) in times.iter().enumerate() {
            let cli = common::frame_f32(&out, "optical_depth", k);
            let q = format!("/api/optical_depth?token={tok}&t={t}&eye=2,1.5,1.5&look_at=9,1.5,1.5&width=48&height=32");
            let (status, body) = get(port, &q);
            assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
            let len = u16::from_le_bytes([body[8], body[9]]) as usize;
            let api = floats(&body[10 + len..]);
            assert_eq!(api.len(), cli.len());
            let worst = api
                .iter()
                .zip(&cli)
                .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
                .fold(0.0f32, f32::max);
            assert!(worst <= 1e-6, "t = {t}: worst difference {worst}");
        }
    }
    // The centre ray: stopped by the partition (2.9 m of smoke) before, through to the far end
    // after, so it collects more smoke once the partition is gone, even at the frame that has
    // less smoke near the eye.
    let centre = |k: usize| common::frame_f32(&out, "optical_depth", k)[16 * 48 + 24];
    assert!(
        centre(2) > centre(1),
        "centre τ {} at {} s, {} at {} s",
        centre(1),
        times[1],
        centre(2),
        times[2]
    );
    // A moving frame names the geometry state of its time.
    for (k, t) in times.iter().enumerate() {
        let (status, body) = get(port, &format!("/api/frame?token={tok}&t={t}&quality=moving"));
        assert_eq!(status, 200);
        let n = u32::from_le_bytes([body[0], body[1], body[2], body[3]]) as usize;
        let header: serde_json::Value = serde_json::from_slice(&body[4..4 + n]).unwrap();
        assert_eq!(header["geometry_state"], states[k]);
    }
    v.stop();
}
