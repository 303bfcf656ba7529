//! Writes one of every sightline-report output, with paper-like synthetic data, into a folder:
//! `cargo run -p sightline-report --example report_gallery -- OUT_DIR` (default `target/report-gallery`).

use std::path::PathBuf;

use sightline_report::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| "target/report-gallery".into());
    std::fs::create_dir_all(&out)?;

    // λ(t) like the paper's Fig. 6a: peak A at 135 s, dip B at 200 s, slow climb after.
    let times: Vec<f64> = (0..=60).map(|k| k as f64 * 5.0).collect();
    let lambda: Vec<f64> = times
        .iter()
        .map(|&t| match t {
            t if t <= 135.0 => 0.45 * (t / 135.0).powi(2),
            t if t <= 200.0 => 0.45 - 0.15 * (t - 135.0) / 65.0,
            t => 0.30 + 0.05 * (t - 200.0) / 100.0,
        })
        .collect();
    let mean: Vec<f64> = times.iter().map(|t| (t / 300.0).min(1.0) * 0.8).collect();
    let obscured: Vec<f64> = times.iter().map(|t| ((t - 60.0) / 150.0).clamp(0.0, 1.0)).collect();
    plot_lambda(
        out.join("lambda.png"),
        out.join("lambda.svg"),
        &times,
        &lambda,
        sightline_analysis::peak_and_dip(&times, &lambda),
    )?;
    plot_opacity_series(
        out.join("opacity.png"),
        out.join("opacity.svg"),
        &times,
        &mean,
        &obscured,
    )?;
    let rows: Vec<FrameRow> = (0..times.len())
        .map(|k| FrameRow {
            frame: k,
            time_s: times[k],
            mean_opacity: mean[k],
            std_opacity: lambda[k],
            obscured_fraction: obscured[k],
        })
        .collect();
    write_frames_csv(out.join("frames.csv"), &rows)?;

    // Opacity images of a descending smoke layer (240×160 like the paper's view port).
    let (w, h) = (240u32, 160u32);
    let frame = |t: f64| -> Vec<f32> {
        let depth = (t / 300.0) as f32; // layer interface descends with time
        (0..w * h)
            .map(|k| {
                let y = (k / w) as f32 / h as f32; // 0 at the top
                (1.0 / (1.0 + ((y - depth) * 25.0).exp())).clamp(0.0, 1.0)
            })
            .collect()
    };
    let labels = [
        "(a) t = 30 s",
        "(b) t = 60 s",
        "(c) t = 120 s",
        "(d) t = 160 s",
        "(e) t = 180 s",
        "(f) t = 240 s",
    ];
    let ts = [30.0, 60.0, 120.0, 160.0, 180.0, 240.0];
    let frames: Vec<Vec<f32>> = ts.iter().map(|&t| frame(t)).collect();
    write_opacity_png(out.join("frame_120s.png"), w, h, &frames[2])?;
    write_npy_f32(out.join("frame_120s.npy"), h as usize, w as usize, &frames[2])?;
    let rgb: Vec<Vec<u8>> = frames
        .iter()
        .map(|f| f.iter().flat_map(|&o| [quantize8(1.0 - o); 3]).collect())
        .collect();
    let tiles: Vec<Tile> = rgb
        .iter()
        .zip(labels)
        .map(|(d, label)| Tile {
            label,
            width: w,
            height: h,
            rgb: d,
        })
        .collect();
    write_image_grid_png(out.join("grid.png"), &tiles, 3)?;
    let grey: Vec<Vec<u8>> = frames
        .iter()
        .map(|f| f.iter().map(|&o| quantize8(1.0 - o)).collect())
        .collect();
    write_apng(out.join("anim.png"), w, h, PixelFormat::Gray8, &grey, 2.0)?;

    // Mid-plane soot mass fraction (30 m × 10 m) like Fig. 5.
    let (nx, ny) = (120, 40);
    let field: Vec<f32> = (0..nx * ny)
        .map(|k| {
            let (i, j) = (k % nx, k / nx);
            let (x, z) = ((i as f32 + 0.5) * 30.0 / nx as f32, (j as f32 + 0.5) * 10.0 / ny as f32);
            let plume = (-((x - 15.0) / 1.5).powi(2)).exp() * 1.2e-4;
            let layer = 1e-4 / (1.0 + (-(z - 6.5 - 0.04 * (x - 15.0).abs()) * 2.0).exp());
            plume.max(layer)
        })
        .collect();
    let mut c = ContourPlot::new(nx, ny, &field, (0.0, 30.0), (0.0, 10.0));
    c.colorbar_label = "soot mass fraction (-)";
    c.title = "Mid-plane, t = 180 s";
    c.value_range = Some((0.0, 1.2e-4));
    write_contour_png(out.join("contour.png"), &c)?;
    write_json(
        out.join("summary.json"),
        &serde_json::json!({ "frames": rows.len(), "lambda_max_t_s": 135.0 }),
    )?;
    println!("wrote the gallery to {}", out.display());
    Ok(())
}
