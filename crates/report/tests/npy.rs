//! NPY output read back by an independent parser, by ndarray-npy, and by NumPy when available.

mod common;

use std::path::Path;

use sightline_report::{write_npy_f32, write_npy_f32_nd, write_npy_f64_nd, ReportError};

/// Minimal NPY v1.0 reader written from the format description (not sharing code with the crate).
fn parse_npy(bytes: &[u8]) -> (String, bool, Vec<usize>, &[u8]) {
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    assert_eq!((bytes[6], bytes[7]), (1, 0), "version 1.0");
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + hlen) % 64, 0, "data starts 64-byte aligned");
    let dict = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
    assert!(dict.ends_with('\n'));
    let field = |key: &str| -> String {
        let start = dict.find(&format!("'{key}': ")).unwrap() + key.len() + 4;
        let rest = &dict[start..];
        let end = if rest.starts_with('(') {
            rest.find(')').unwrap() + 1
        } else {
            rest.find(',').unwrap()
        };
        rest[..end].to_string()
    };
    let descr = field("descr").trim_matches('\'').to_string();
    let fortran = field("fortran_order") == "True";
    let shape: Vec<usize> = field("shape")
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    (descr, fortran, shape, &bytes[10 + hlen..])
}

#[test]
fn image_header_shape_and_values() {
    let dir = common::scratch();
    let path = dir.path().join("img.npy");
    // 3 rows × 4 columns; value = row + col / 10, so the row-major order is visible.
    let data: Vec<f32> = (0..12).map(|k| (k / 4) as f32 + (k % 4) as f32 / 10.0).collect();
    write_npy_f32(&path, 3, 4, &data).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let (descr, fortran, shape, payload) = parse_npy(&bytes);
    assert_eq!(descr, "<f4");
    assert!(!fortran);
    assert_eq!(shape, vec![3, 4]);
    assert_eq!(payload.len(), 12 * 4);
    let back: Vec<f32> = payload
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(back, data, "exact float32 round trip");
    // Header length equals NumPy's for this shape: 10 + 118 = 128 bytes.
    assert_eq!(bytes.len(), 128 + 48);
}

#[test]
fn ndarray_npy_reads_it_back() {
    let dir = common::scratch();
    let path = dir.path().join("img.npy");
    let data: Vec<f32> = (0..6).map(|k| k as f32 * 0.5 - 1.0).collect();
    write_npy_f32(&path, 2, 3, &data).unwrap();
    let arr: ndarray::Array2<f32> = ndarray_npy::read_npy(&path).unwrap();
    assert_eq!(arr.shape(), &[2, 3]);
    assert_eq!(arr[[0, 0]], -1.0);
    assert_eq!(arr[[0, 2]], 0.0); // row 0, last column = data[2]
    assert_eq!(arr[[1, 0]], 0.5); // row 1 starts at data[3]

    let p3 = dir.path().join("stack.npy");
    let stack: Vec<f32> = (0..24).map(|k| k as f32).collect();
    write_npy_f32_nd(&p3, &[2, 3, 4], &stack).unwrap();
    let a3: ndarray::Array3<f32> = ndarray_npy::read_npy(&p3).unwrap();
    assert_eq!(a3[[1, 2, 3]], 23.0);
    assert_eq!(a3[[1, 0, 0]], 12.0);

    let p1 = dir.path().join("t.npy");
    write_npy_f64_nd(&p1, &[3], &[0.0, 1.5, 1e300]).unwrap();
    let a1: ndarray::Array1<f64> = ndarray_npy::read_npy(&p1).unwrap();
    assert_eq!(a1.to_vec(), vec![0.0, 1.5, 1e300]);
}

#[test]
fn wrong_length_is_an_input_error_and_writes_nothing() {
    let dir = common::scratch();
    let path = dir.path().join("bad.npy");
    let err = write_npy_f32(&path, 2, 3, &[0.0; 5]).unwrap_err();
    assert!(matches!(err, ReportError::Input { .. }), "{err}");
    assert!(
        err.to_string().contains("6 values") && err.to_string().contains("5 were given"),
        "{err}"
    );
    assert!(common::names(dir.path()).is_empty());
    let err = write_npy_f32_nd(&path, &[usize::MAX, 2], &[]).unwrap_err();
    assert!(err.to_string().contains("overflows"), "{err}");
}

fn python_with_numpy() -> bool {
    std::process::Command::new("python3")
        .args(["-c", "import numpy"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

#[test]
fn numpy_loads_it_and_writes_the_same_bytes() {
    if !python_with_numpy() {
        eprintln!("SKIP numpy_loads_it_and_writes_the_same_bytes: python3 with numpy is not available");
        return;
    }
    let dir = common::scratch();
    let ours = dir.path().join("ours.npy");
    let theirs = dir.path().join("theirs.npy");
    let data: Vec<f32> = (0..15).map(|k| (k as f32).sqrt()).collect();
    write_npy_f32(&ours, 3, 5, &data).unwrap();
    let script = format!(
        "import numpy as np, sys\n\
         a = np.load(r'{o}')\n\
         assert a.dtype == np.float32, a.dtype\n\
         assert a.shape == (3, 5), a.shape\n\
         assert a.flags['C_CONTIGUOUS']\n\
         assert np.array_equal(a, np.sqrt(np.arange(15, dtype=np.float32)).reshape(3, 5))\n\
         np.save(r'{t}', a)\n",
        o = ours.display(),
        t = theirs.display()
    );
    let out = std::process::Command::new("python3")
        .args(["-c", &script])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "numpy check failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(&ours).unwrap(),
        std::fs::read(&theirs).unwrap(),
        "bytes equal numpy.save's"
    );
    let _: &Path = dir.path();
}
