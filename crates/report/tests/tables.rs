//! CSV and JSON outputs compared as exact text.

mod common;

use sightline_report::{write_csv_columns, write_frames_csv, write_json, FrameRow, FRAMES_CSV_HEADER};

#[test]
fn frames_csv_exact_text() {
    let dir = common::scratch();
    let path = dir.path().join("frames.csv");
    let rows = [
        FrameRow {
            frame: 0,
            time_s: 0.0,
            mean_opacity: 0.0,
            std_opacity: 0.0,
            obscured_fraction: 0.0,
        },
        FrameRow {
            frame: 1,
            time_s: 135.0,
            mean_opacity: 0.4567891,
            std_opacity: 0.1234567,
            obscured_fraction: 0.5,
        },
        FrameRow {
            frame: 2,
            time_s: 1e-7,
            mean_opacity: 1.0,
            std_opacity: f64::NAN,
            obscured_fraction: 1.0 / 3.0,
        },
    ];
    write_frames_csv(&path, &rows).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text,
        "frame,time_s,mean_opacity,std_opacity,obscured_fraction\n\
         0,0.000000,0.000000,0.000000,0.000000\n\
         1,135.000000,0.456789,0.123457,0.500000\n\
         2,0.000000,1.000000,NaN,0.333333\n"
    );
    assert_eq!(FRAMES_CSV_HEADER, text.lines().next().unwrap());
}

#[test]
fn empty_frames_csv_has_only_the_header() {
    let dir = common::scratch();
    let path = dir.path().join("frames.csv");
    write_frames_csv(&path, &[]).unwrap();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        format!("{FRAMES_CSV_HEADER}\n")
    );
}

#[test]
fn csv_columns_exact_text_and_checks() {
    let dir = common::scratch();
    let path = dir.path().join("t.csv");
    write_csv_columns(&path, &[("time_s", &[0.0, 2.5]), ("tau", &[1.0 / 3.0, -2.0])], 3).unwrap();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "time_s,tau\n0.000,0.333\n2.500,-2.000\n"
    );
    let bad = dir.path().join("bad.csv");
    let e = write_csv_columns(&bad, &[("a", &[1.0]), ("b", &[])], 3).unwrap_err();
    assert!(e.to_string().contains("has 0 values, expected 1"), "{e}");
    let e = write_csv_columns(&bad, &[("a,b", &[1.0])], 3).unwrap_err();
    assert!(e.to_string().contains("contains"), "{e}");
    assert!(!bad.exists());
}

#[test]
fn json_pretty_stable_text() {
    let dir = common::scratch();
    let path = dir.path().join("summary.json");
    let v = serde_json::json!({ "frames": 3, "lambda_max": { "t_s": 135.0, "value": 0.42 }, "name": "room" });
    write_json(&path, &v).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text,
        "{\n  \"frames\": 3,\n  \"lambda_max\": {\n    \"t_s\": 135.0,\n    \"value\": 0.42\n  },\n  \"name\": \"room\"\n}\n"
    );
    let back: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(back, v);
}
