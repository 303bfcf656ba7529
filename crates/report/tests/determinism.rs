//! Every writer run twice on the same input gives byte-identical files (and no stray files).

mod common;

use std::path::Path;

use sightline_report::*;

fn write_all(dir: &Path) {
    let (w, h) = (24u32, 16u32);
    let opacity: Vec<f32> = (0..w * h)
        .map(|k| ((k % w) as f32 / w as f32) * ((k / w) as f32 / h as f32))
        .collect();
    write_npy_f32(dir.join("opacity.npy"), h as usize, w as usize, &opacity).unwrap();
    write_opacity_png(dir.join("opacity.png"), w, h, &opacity).unwrap();
    write_png_gray8(dir.join("gray.png"), w, h, &opacity).unwrap();
    let rgb: Vec<[f32; 3]> = opacity.iter().map(|&o| [o, 1.0 - o, 0.5]).collect();
    write_png_rgb8(dir.join("rgb.png"), w, h, &rgb).unwrap();
    let rgba: Vec<[f32; 4]> = opacity.iter().map(|&o| [0.2, 0.2, 0.2, o]).collect();
    write_png_rgba8(dir.join("rgba.png"), w, h, &rgba).unwrap();
    let times: Vec<f64> = (0..20).map(|k| k as f64 * 15.0).collect();
    let lambda: Vec<f64> = times.iter().map(|t| (t / 100.0).sin().abs() * 0.4).collect();
    let mean: Vec<f64> = times.iter().map(|t| t / 300.0).collect();
    let rows: Vec<FrameRow> = times
        .iter()
        .enumerate()
        .map(|(k, &t)| FrameRow {
            frame: k,
            time_s: t,
            mean_opacity: mean[k],
            std_opacity: lambda[k],
            obscured_fraction: mean[k] * 0.5,
        })
        .collect();
    write_frames_csv(dir.join("frames.csv"), &rows).unwrap();
    write_json(
        dir.join("summary.json"),
        &serde_json::json!({"b": [1, 2.5], "a": {"z": null, "y": "s"}}),
    )
    .unwrap();
    plot_lambda(
        dir.join("lambda.png"),
        dir.join("lambda.svg"),
        &times,
        &lambda,
        sightline_analysis::peak_and_dip(&times, &lambda),
    )
    .unwrap();
    plot_opacity_series(dir.join("op.png"), dir.join("op.svg"), &times, &mean, &mean).unwrap();
    let mut c = ContourPlot::new(w as usize, h as usize, &opacity, (0.0, 3.0), (0.0, 2.0));
    c.colorbar_label = "opacity";
    write_contour_png(dir.join("contour.png"), &c).unwrap();
    let tile: Vec<u8> = opacity.iter().flat_map(|&o| [quantize8(o); 3]).collect();
    let tiles = [Tile {
        label: "t = 0 s",
        width: w,
        height: h,
        rgb: &tile,
    }; 3];
    write_image_grid_png(dir.join("grid.png"), &tiles, 2).unwrap();
    let frames: Vec<Vec<u8>> = (0..3).map(|k| vec![k * 50; (w * h) as usize]).collect();
    write_apng(dir.join("anim.png"), w, h, PixelFormat::Gray8, &frames, 5.0).unwrap();
}

#[test]
fn two_runs_are_byte_identical() {
    let (a, b) = (common::scratch(), common::scratch());
    write_all(a.path());
    write_all(b.path());
    let names = common::names(a.path());
    assert_eq!(names, common::names(b.path()));
    assert_eq!(names.len(), 14, "{names:?}");
    for n in &names {
        assert!(!n.ends_with(".tmp"), "stray temporary file {n}");
        let (x, y) = (
            std::fs::read(a.path().join(n)).unwrap(),
            std::fs::read(b.path().join(n)).unwrap(),
        );
        assert!(!x.is_empty(), "{n} is empty");
        assert!(x == y, "{n} differs between two runs");
    }
}
