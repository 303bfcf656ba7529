//! Golden images of the shipped room fire: the clear scene and the smoke view at 240 s,
//! compared with a metric and a tolerance. On a failure the actual and the difference images
//! are written under `target/golden/` and their paths printed. Goldens are rewritten only when
//! `SIGHTLINE_UPDATE_GOLDEN=1` is set.
mod common;
use common::*;
use std::path::{Path, PathBuf};

fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let mut d = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    d.set_transformations(png::Transformations::EXPAND);
    let mut r = d.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn write_rgb(path: &Path, w: u32, h: u32, data: &[u8]) {
    let file = std::fs::File::create(path).unwrap();
    let mut e = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    e.set_color(png::ColorType::Rgb);
    e.set_depth(png::BitDepth::Eight);
    e.write_header().unwrap().write_image_data(data).unwrap();
}

/// Mean absolute difference (levels of 255) and the fraction of pixels off by more than 8 levels.
fn compare(actual: &[u8], golden: &[u8]) -> (f64, f64) {
    let mean = actual
        .iter()
        .zip(golden)
        .map(|(&a, &b)| (a as f64 - b as f64).abs())
        .sum::<f64>()
        / actual.len() as f64;
    let off = actual
        .chunks(3)
        .zip(golden.chunks(3))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(&x, &y)| (x as i32 - y as i32).abs() > 8))
        .count();
    (mean, off as f64 / (actual.len() / 3) as f64)
}

fn check_golden(actual: &Path, name: &str) {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(name);
    if std::env::var("SIGHTLINE_UPDATE_GOLDEN").as_deref() == Ok("1") {
        std::fs::create_dir_all(golden.parent().unwrap()).unwrap();
        std::fs::copy(actual, &golden).unwrap();
        eprintln!("updated golden {}", golden.display());
        return;
    }
    let (w, h, a) = decode(actual);
    let (gw, gh, g) = decode(&golden);
    assert_eq!((w, h), (gw, gh), "{name}: size differs from the golden");
    let (mean, off) = compare(&a, &g);
    // Tolerances: the mean may move by a quarter level and 0.5 % of pixels by more than 8
    // levels (edge pixels whose ray grazes a face can flip between two surfaces).
    if mean > 0.25 || off > 0.005 {
        let dir: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/golden");
        std::fs::create_dir_all(&dir).unwrap();
        let act = dir.join(format!("actual_{name}"));
        let diff = dir.join(format!("diff_{name}"));
        std::fs::copy(actual, &act).unwrap();
        let d: Vec<u8> = a
            .iter()
            .zip(&g)
            .map(|(&x, &y)| ((x as i32 - y as i32).unsigned_abs() * 8).min(255) as u8)
            .collect();
        write_rgb(&diff, w, h, &d);
        panic!(
            "{name}: mean difference {mean:.3} levels, {:.3} % of pixels off by > 8 levels\n  actual: {}\n  diff:   {}\n  (accept with SIGHTLINE_UPDATE_GOLDEN=1)",
            100.0 * off,
            act.display(),
            diff.display()
        );
    }
}

#[test]
fn room_fire_clear_scene_and_smoke_view_match_their_goldens() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", "times_s = [240.0]", "animation = \"none\"");
    let text = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("resolution = [60, 40]", "resolution = [240, 160]");
    std::fs::write(&scene, text).unwrap();
    let o = sightline(&["render", "-q", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_golden(&dir.path().join("out/clear.png"), "room_fire_clear.png");
    check_golden(&dir.path().join("out/view_0000.png"), "room_fire_view_240s.png");
}

#[test]
fn the_metric_catches_a_changed_image() {
    let g = vec![100u8; 300];
    let mut a = g.clone();
    assert_eq!(compare(&a, &g), (0.0, 0.0));
    a[0] = 200;
    let (mean, off) = compare(&a, &g);
    assert!(mean > 0.3 && off == 0.01);
}
