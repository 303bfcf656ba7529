//! Awkward but legal inputs never panic: they give a file or a ReportError.

mod common;

use sightline_report::*;

#[test]
fn line_plots_with_awkward_data() {
    let dir = common::scratch();
    let cases: Vec<(Vec<f64>, Vec<f64>)> = vec![
        (vec![], vec![]),
        (vec![1.0], vec![2.0]),
        (vec![f64::NAN, f64::NAN], vec![f64::NAN, 1.0]),
        (vec![0.0, 1.0], vec![5.0, 5.0]),
        (vec![0.0, 1e-300], vec![0.0, 1e-300]),
        (vec![-1e300, 1e300], vec![-1e300, 1e300]),
        (vec![0.0, 1.0, 2.0], vec![f64::INFINITY, f64::NEG_INFINITY, 0.5]),
        (vec![1e9, 1e9 + 1e-3], vec![-3.0, -2.0]),
    ];
    for (k, (t, l)) in cases.iter().enumerate() {
        let png = dir.path().join(format!("l{k}.png"));
        let svg = dir.path().join(format!("l{k}.svg"));
        let r = plot_lambda(&png, &svg, t, l, sightline_analysis::peak_and_dip(t, l));
        match r {
            Ok(()) => assert!(png.exists() && svg.exists(), "case {k}"),
            Err(e) => {
                assert!(!png.exists() || !svg.exists(), "case {k}");
                eprintln!("case {k}: {e}");
            }
        }
        let r = plot_opacity_series(
            dir.path().join(format!("o{k}.png")),
            dir.path().join(format!("o{k}.svg")),
            t,
            l,
            l,
        );
        if let Err(e) = r {
            eprintln!("opacity case {k}: {e}");
        }
    }
    let names = common::names(dir.path());
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn contour_with_awkward_data() {
    let dir = common::scratch();
    let all_nan = vec![f32::NAN; 6];
    let constant = vec![3.0f32; 6];
    let huge = vec![-3e38f32, 3e38, 0.0, 1.0, f32::INFINITY, 2.0];
    for (k, v) in [all_nan, constant, huge].iter().enumerate() {
        let c = ContourPlot::new(3, 2, v, (0.0, 1e-6), (0.0, 1e6));
        let p = dir.path().join(format!("c{k}.png"));
        if let Err(e) = write_contour_png(&p, &c) {
            eprintln!("contour case {k}: {e}");
            assert!(!p.exists());
        }
        let mut c = ContourPlot::new(3, 2, v, (-5.0, 5.0), (0.0, 1.0));
        c.levels = Some(1);
        c.size = Some((200, 120));
        c.value_range = Some((0.0, 1.0));
        write_contour_png(dir.path().join(format!("d{k}.png")), &c).unwrap();
    }
    let one = [0.5f32];
    let mut c = ContourPlot::new(1, 1, &one, (0.0, 1.0), (0.0, 1.0));
    c.levels = Some(0);
    assert!(write_contour_png(dir.path().join("z.png"), &c).is_err());
    c.levels = None;
    c.value_range = Some((1.0, 1.0));
    assert!(write_contour_png(dir.path().join("z.png"), &c).is_err());
    c.value_range = None;
    c.size = Some((100_000, 100));
    assert!(write_contour_png(dir.path().join("z.png"), &c).is_err());
    assert!(!dir.path().join("z.png").exists());
}

#[test]
fn huge_sizes_are_refused_before_allocating() {
    let dir = common::scratch();
    let p = dir.path().join("x.png");
    assert!(write_png_raw(&p, u32::MAX, u32::MAX, PixelFormat::Rgba8, &[]).is_err());
    assert!(write_apng(&p, u32::MAX, 2, PixelFormat::Rgba8, Vec::<Vec<u8>>::new(), 1.0).is_err());
    let f = vec![0u8; 3];
    let t = [Tile {
        label: "",
        width: 1,
        height: 1,
        rgb: &f,
    }; 1];
    assert!(write_image_grid_png(&p, &t, usize::MAX).is_ok());
    assert!(!dir.path().join("y.png").exists());
}
