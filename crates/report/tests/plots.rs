//! Plots, contour maps and image grids: valid PNG/SVG of the expected size, text actually drawn,
//! marks placed, deterministic bytes. Set SIGHTLINE_REPORT_KEEP=<dir> to keep the pictures.

mod common;

use std::path::{Path, PathBuf};

use common::{decode_png, png_chunks, scratch};
use sightline_report::{
    plot_lambda, plot_opacity_series, write_contour_png, write_image_grid_png, write_line_plot_png, Colormap,
    ContourPlot, LinePlot, ReportError, Series, Tile, DEFAULT_PLOT_SIZE,
};

/// A λ(t) curve shaped like the paper's Fig. 6a: rise to a peak at 135 s, a dip to 200 s, slow
/// climb after; sampled every 5 s from 0 to 300 s.
fn paper_like_lambda() -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..=60).map(|k| k as f64 * 5.0).collect();
    let l = t
        .iter()
        .map(|&t| {
            if t <= 135.0 {
                0.45 * (t / 135.0).powi(2)
            } else if t <= 200.0 {
                0.45 - 0.15 * (t - 135.0) / 65.0
            } else {
                0.30 + 0.05 * (t - 200.0) / 100.0
            }
        })
        .collect();
    (t, l)
}

fn keep(path: &Path) {
    if let Some(dir) = std::env::var_os("SIGHTLINE_REPORT_KEEP") {
        let dst = PathBuf::from(dir).join(path.file_name().unwrap());
        std::fs::copy(path, dst).unwrap();
    }
}

/// Number of pixels darker than mid grey (axes, text, curves).
fn dark_pixels(rgb: &[u8]) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| (p[0] as u32 + p[1] as u32 + p[2] as u32) < 3 * 100)
        .count()
}

#[test]
fn lambda_marks_of_the_paper_like_curve() {
    let (t, l) = paper_like_lambda();
    let (a, b) = sightline_analysis::peak_and_dip(&t, &l).unwrap();
    assert_eq!((a.time_s, a.value), (135.0, 0.45));
    let b = b.unwrap();
    assert_eq!(b.time_s, 200.0);
    assert!((b.value - 0.30).abs() < 1e-12);
}

#[test]
fn lambda_plot_png_and_svg() {
    let dir = scratch();
    let (t, l) = paper_like_lambda();
    let (png_path, svg_path) = (dir.path().join("lambda.png"), dir.path().join("lambda.svg"));
    plot_lambda(&png_path, &svg_path, &t, &l, sightline_analysis::peak_and_dip(&t, &l)).unwrap();
    keep(&png_path);
    keep(&svg_path);
    let (w, h, color, px) = decode_png(&png_path);
    assert_eq!((w, h), DEFAULT_PLOT_SIZE);
    assert_eq!(color, png::ColorType::Rgb);
    assert!(
        dark_pixels(&px) > 2000,
        "axes, labels and marks drawn ({} dark pixels)",
        dark_pixels(&px)
    );
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..60.min(svg.len())]);
    assert!(svg.contains(r#"width="800""#) && svg.contains(r#"height="500""#));
    assert!(svg.trim_end().ends_with("</svg>"));
    assert_eq!(
        svg.matches("<text").count(),
        svg.matches("</text>").count(),
        "text elements closed"
    );
    assert_eq!(svg.matches("<svg").count(), 1);
    assert!(
        svg.contains("A (t = 135 s)") && svg.contains("B (t = 200 s)"),
        "mark labels in SVG"
    );
    assert!(svg.contains("time (s)") && svg.contains("standard deviation λ"));

    // Without marks the picture differs (the labelled dots are gone).
    let p2 = dir.path().join("nomarks.png");
    plot_lambda(&p2, dir.path().join("nomarks.svg"), &t, &l, None).unwrap();
    let (_, _, _, px2) = decode_png(&p2);
    assert_ne!(px, px2);
}

#[test]
fn the_mark_dot_is_where_the_data_says() {
    // A single series on a fixed y range, one mark at the centre of the data range: the dot's
    // black pixels must be near the centre of the plotting area, not at a corner.
    let dir = scratch();
    let path = dir.path().join("mark.png");
    let x = [0.0, 10.0];
    let y = [0.0, 1.0];
    let plot = LinePlot {
        title: "",
        x_label: "",
        y_label: "",
        series: vec![Series {
            label: "s",
            x: &x,
            y: &y,
            color: [200, 200, 255],
        }],
        marks: vec![sightline_report::Mark {
            label: String::new(),
            x: 5.0,
            y: 0.5,
        }],
        y_range: Some((0.0, 1.0)),
        size: (400, 400),
    };
    write_line_plot_png(&path, &plot).unwrap();
    let (w, _, _, px) = decode_png(&path);
    // Plot area: margin 16, y label area 72 on the left, x label area 48 at the bottom.
    let (left, right, top, bottom) = (16 + 72, 400 - 16, 16, 400 - 16 - 48);
    let (cx, cy) = ((left + right) / 2, (top + bottom) / 2);
    let black = |x: usize, y: usize| px[(y * w as usize + x) * 3] < 40;
    let mut hits = 0;
    for y in cy - 6..=cy + 6 {
        for x in cx - 6..=cx + 6 {
            hits += black(x, y) as usize;
        }
    }
    assert!(hits >= 30, "dot of radius 5 near ({cx}, {cy}): {hits} black pixels");
}

#[test]
fn opacity_series_plot() {
    let dir = scratch();
    let t: Vec<f64> = (0..50).map(|k| k as f64 * 6.0).collect();
    let mean: Vec<f64> = t.iter().map(|t| (t / 300.0).min(1.0)).collect();
    let mut frac: Vec<f64> = t.iter().map(|t| (t / 200.0).min(1.0)).collect();
    frac[10] = f64::NAN; // a gap, not an error
    let (p, s) = (dir.path().join("opacity.png"), dir.path().join("opacity.svg"));
    plot_opacity_series(&p, &s, &t, &mean, &frac).unwrap();
    keep(&p);
    let (w, h, _, _) = decode_png(&p);
    assert_eq!((w, h), DEFAULT_PLOT_SIZE);
    let svg = std::fs::read_to_string(&s).unwrap();
    assert!(
        svg.contains("mean opacity") && svg.contains("obscured fraction"),
        "legend"
    );
    let e = plot_opacity_series(&p, &s, &t, &mean[1..], &frac).unwrap_err();
    assert!(matches!(e, ReportError::Input { .. }), "{e}");
}

#[test]
fn plots_are_deterministic() {
    let dir = scratch();
    let (t, l) = paper_like_lambda();
    let m = sightline_analysis::peak_and_dip(&t, &l);
    let out = |n: &str| dir.path().join(n);
    plot_lambda(out("a.png"), out("a.svg"), &t, &l, m).unwrap();
    plot_lambda(out("b.png"), out("b.svg"), &t, &l, m).unwrap();
    for (x, y) in [("a.png", "b.png"), ("a.svg", "b.svg")] {
        assert_eq!(
            std::fs::read(out(x)).unwrap(),
            std::fs::read(out(y)).unwrap(),
            "{x} vs {y}"
        );
    }
}

/// Smoke layer field on a 30 m × 10 m mid-plane: fraction rises towards the ceiling.
fn layer_field(nx: usize, ny: usize) -> Vec<f32> {
    let mut v = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let z = (j as f32 + 0.5) / ny as f32 * 10.0;
            let x = (i as f32 + 0.5) / nx as f32 * 30.0;
            v.push(1e-4 * (1.0 / (1.0 + (-(z - 6.0 - 0.05 * (x - 15.0).abs())).exp())));
        }
    }
    v[0] = f32::NAN; // a solid cell, drawn as no-data
    v
}

#[test]
fn contour_map_with_colour_bar() {
    let dir = scratch();
    let path = dir.path().join("contour.png");
    let (nx, ny) = (60, 20);
    let values = layer_field(nx, ny);
    let mut plot = ContourPlot::new(nx, ny, &values, (0.0, 30.0), (0.0, 10.0));
    plot.colorbar_label = "soot mass fraction (-)";
    plot.title = "t = 180 s";
    plot.value_range = Some((0.0, 1e-4));
    write_contour_png(&path, &plot).unwrap();
    keep(&path);
    let (w, h, color, px) = decode_png(&path);
    assert_eq!(color, png::ColorType::Rgb);
    assert_eq!(w, 900);
    assert!((260..=600).contains(&h), "height from the 3:1 aspect: {h}");
    // Rainbow ends: bottom of the map (low values) is blue, top (high values) red. Look along
    // the vertical centre line of the map area for pure-ish blue and red pixels.
    let at = |x: usize, y: usize| &px[(y * w as usize + x) * 3..(y * w as usize + x) * 3 + 3];
    let x = 300;
    let col: Vec<&[u8]> = (0..h as usize).map(|y| at(x, y)).collect();
    let first_red = col
        .iter()
        .position(|p| p[0] > 200 && p[1] < 80 && p[2] < 80)
        .expect("red (high) somewhere");
    let last_blue = col
        .iter()
        .rposition(|p| p[2] > 200 && p[0] < 60 && p[1] < 80)
        .expect("blue (low) somewhere");
    assert!(
        first_red < last_blue,
        "high values above low ones: red at row {first_red}, blue at row {last_blue}"
    );

    // Continuous Viridis, automatic range: also valid; deterministic.
    plot.colormap = Colormap::Viridis;
    plot.levels = None;
    plot.value_range = None;
    let (a, b) = (dir.path().join("v1.png"), dir.path().join("v2.png"));
    write_contour_png(&a, &plot).unwrap();
    write_contour_png(&b, &plot).unwrap();
    keep(&a);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    png_chunks(&std::fs::read(&a).unwrap());

    let bad = ContourPlot::new(nx, ny, &values[1..], (0.0, 30.0), (0.0, 10.0));
    assert!(matches!(
        write_contour_png(dir.path().join("x.png"), &bad),
        Err(ReportError::Input { .. })
    ));
    let bad = ContourPlot::new(nx, ny, &values, (0.0, 30.0), (10.0, 10.0));
    assert!(write_contour_png(dir.path().join("x.png"), &bad)
        .unwrap_err()
        .to_string()
        .contains("extents"));
    assert!(!dir.path().join("x.png").exists());
}

#[test]
fn colormap_ends_and_middle() {
    assert_eq!(Colormap::Rainbow.rgb(0.0), [0, 0, 255]);
    assert_eq!(Colormap::Rainbow.rgb(0.5), [0, 255, 0]);
    assert_eq!(Colormap::Rainbow.rgb(1.0), [255, 0, 0]);
    assert_eq!(Colormap::Rainbow.rgb(0.125), [0, 128, 255]); // halfway blue → cyan
    assert_eq!(Colormap::Greys.rgb(0.0), [255, 255, 255]);
    assert_eq!(Colormap::Viridis.rgb(1.0), [253, 231, 37]);
    assert_eq!(Colormap::Viridis.rgb(7.0), [253, 231, 37]);
    assert_eq!(Colormap::Viridis.rgb(f32::NAN), sightline_report::NO_DATA_COLOR);
}

#[test]
fn image_grid_places_tiles_and_labels() {
    let dir = scratch();
    let path = dir.path().join("grid.png");
    let (tw, th) = (160u32, 40u32);
    // Six tiles with distinct flat colours, like Fig. 4 (a)–(f).
    let colours: [[u8; 3]; 6] = [
        [200, 0, 0],
        [0, 200, 0],
        [0, 0, 200],
        [200, 200, 0],
        [0, 200, 200],
        [200, 0, 200],
    ];
    let datas: Vec<Vec<u8>> = colours.iter().map(|c| c.repeat((tw * th) as usize)).collect();
    let labels = [
        "(a) t = 30 s",
        "(b) t = 60 s",
        "(c) t = 120 s",
        "(d) t = 160 s",
        "(e) t = 180 s",
        "(f) t = 240 s",
    ];
    let tiles: Vec<Tile> = datas
        .iter()
        .zip(labels)
        .map(|(d, label)| Tile {
            label,
            width: tw,
            height: th,
            rgb: d,
        })
        .collect();
    write_image_grid_png(&path, &tiles, 3).unwrap();
    keep(&path);
    let (w, h, _, px) = decode_png(&path);
    // 3 columns × (160 + 10) + 10; 2 rows × (40 + 26 + 10) + 10.
    assert_eq!((w, h), (3 * 170 + 10, 2 * 76 + 10));
    let at = |x: u32, y: u32| px[((y * w + x) * 3) as usize..((y * w + x) * 3 + 3) as usize].to_vec();
    for (k, c) in colours.iter().enumerate() {
        let (col, row) = (k as u32 % 3, k as u32 / 3);
        let (cx, cy) = (10 + col * 170 + tw / 2, 10 + row * 76 + th / 2);
        assert_eq!(at(cx, cy), c.to_vec(), "tile {k} centre");
    }
    // Label strip under tile 0 has dark text pixels; the gap between tiles is white.
    let strip: Vec<u8> = (10 + th..10 + th + 26)
        .flat_map(|y| (10..10 + tw).flat_map(move |x| [x, y]))
        .collect::<Vec<u32>>()
        .chunks(2)
        .flat_map(|p| at(p[0], p[1]))
        .collect();
    assert!(dark_pixels(&strip) > 20, "label text drawn");
    assert_eq!(at(5, 5), vec![255, 255, 255]);

    let e = write_image_grid_png(
        &path,
        &[Tile {
            label: "x",
            width: 2,
            height: 2,
            rgb: &[0; 11],
        }],
        1,
    )
    .unwrap_err();
    assert!(e.to_string().contains("tile 0"), "{e}");
    assert!(write_image_grid_png(&path, &[], 2).is_err());

    // Tiles narrower than their labels: cells widen to the label, so labels cannot overlap.
    let narrow = [0u8; 8 * 8 * 3];
    let t = [Tile {
        label: "(a) t = 30 s",
        width: 8,
        height: 8,
        rgb: &narrow,
    }; 2];
    let p2 = dir.path().join("narrow.png");
    write_image_grid_png(&p2, &t, 2).unwrap();
    let (w2, _, _, _) = decode_png(&p2);
    assert!(w2 > 2 * 60 + 10, "cells widened to the label: width {w2}");
}
