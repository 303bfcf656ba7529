//! Fuzzes the EnSight Gold geometry parser (ASCII or C Binary by the first line; single-file
//! series split at BEGIN TIME STEP), then the bytes as a per-element and a per-node variable
//! file of a two-hexahedron geometry in both encodings.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::Limits;
use std::path::Path;

/// Two hexahedra side by side, 12 nodes, ASCII.
const ASCII_GEO: &str = "g\ng\nnode id off\nelement id off\npart\n1\nfluid\ncoordinates\n12\n\
0\n1\n2\n0\n1\n2\n0\n1\n2\n0\n1\n2\n0\n0\n0\n1\n1\n1\n0\n0\n0\n1\n1\n1\n0\n0\n0\n0\n0\n0\n1\n1\n1\n1\n1\n1\n\
hexa8\n2\n1 2 5 4 7 8 11 10\n2 3 6 5 8 9 12 11\n";

fn binary_geo() -> Vec<u8> {
    let s = |t: &str| {
        let mut r = vec![0u8; 80];
        r[..t.len()].copy_from_slice(t.as_bytes());
        r
    };
    let mut b = [s("C Binary"), s("g"), s("g"), s("node id off"), s("element id off"), s("part")].concat();
    b.extend(1i32.to_le_bytes());
    b.extend(s("fluid"));
    b.extend(s("coordinates"));
    b.extend(12i32.to_le_bytes());
    let mut tokens = ASCII_GEO.lines().skip(9);
    for _ in 0..36 {
        let v: f32 = tokens.next().unwrap().parse().unwrap();
        b.extend(v.to_le_bytes());
    }
    b.extend(s("hexa8"));
    b.extend(2i32.to_le_bytes());
    for c in [1, 2, 5, 4, 7, 8, 11, 10, 2, 3, 6, 5, 8, 9, 12, 11i32] {
        b.extend(c.to_le_bytes());
    }
    b
}

fuzz_target!(|data: &[u8]| {
    let limits = Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    let path = Path::new("fuzz.geo");
    let _ = sightline_input::ensight::parse_geometry_bytes(path, data, &limits);
    for geo in [ASCII_GEO.as_bytes().to_vec(), binary_geo()] {
        for per_node in [false, true] {
            let _ = sightline_input::ensight::parse_variable_bytes(path, &geo, data, per_node, &limits);
        }
    }
});
