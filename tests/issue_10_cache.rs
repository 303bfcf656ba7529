//! Issue 10: a saved ray table is verified before use. Each of a catalogue of damaged tables
//! (a weight scaled, a bit flipped, cut short, another camera's body under this key, and damage
//! with the checksum recomputed, which the validation of the contents must catch) is reported
//! as damaged, rebuilt and rewritten; the results equal those of a clean run.
mod common;
use common::*;

use common::cache::{reseal_at, run_outputs as run};

#[test]
fn issue_10_a_damaged_ray_table_is_rebuilt_rewritten_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", "times_s = [120.0, 240.0]", "animation = \"none\"");
    let (_, clean) = run(&scene);
    let table = dir.path().join("out/ray_table.bin");
    let original = std::fs::read(&table).unwrap();
    let (err, again) = run(&scene);
    assert!(err.contains("ray table reused") && !err.contains("damaged"), "{err}");
    assert_eq!(again, clean);

    // Another camera's table, to graft its body under this key.
    let other_dir = tempfile::tempdir().unwrap();
    let other = room_fire_scene(other_dir.path(), "out", "times_s = [120.0]", "animation = \"none\"");
    let text = std::fs::read_to_string(&other)
        .unwrap()
        .replace("eye = [0.5, 15.0, 2.0]", "eye = [0.5, 14.0, 2.0]");
    std::fs::write(&other, text).unwrap();
    run(&other);
    let foreign = std::fs::read(other_dir.path().join("out/ray_table.bin")).unwrap();
    assert!(foreign != original, "another camera, another table");
    let mut grafted = original[..72].to_vec();
    grafted.extend_from_slice(&foreign[72..]);

    let cases = catalogue(&original, &grafted);
    assert!(cases.len() >= 15, "{} corruptions", cases.len());
    for (what, bytes) in &cases {
        std::fs::write(&table, bytes).unwrap();
        let (err, outputs) = run(&scene);
        assert!(
            err.contains("saved ray table is damaged") && err.contains("rebuilt"),
            "{what}: {err}"
        );
        assert_eq!(outputs, clean, "{what}: results as from a clean run");
        assert!(
            std::fs::read(&table).unwrap() == original,
            "{what}: the table is rewritten"
        );
    }
    eprintln!("{} cache corruptions detected and rebuilt", cases.len());
}

/// The checksum recomputed over changed contents, as someone editing the file would: the damage
/// must then be caught by the validation of the contents.
fn reseal(b: Vec<u8>) -> Vec<u8> {
    let n = b.len() - 32;
    reseal_at(b, 0, n)
}

fn u64_at(b: &[u8], o: usize) -> usize {
    u64::from_le_bytes(b[o..o + 8].try_into().unwrap()) as usize
}

/// Damaged copies of a saved table (layout: crates/job/src/cache.rs and RayTable::write_to).
fn catalogue(original: &[u8], grafted: &[u8]) -> Vec<(&'static str, Vec<u8>)> {
    let o = original.to_vec();
    // Magic 8, key 32, then the table: location 1, samples, rays, entries (u64 each), offsets
    // (rays + 1) × u64, ids × u32, weights × f32; then the hits (37 bytes each); checksum 32.
    let t = 40;
    let rays = u64_at(&o, t + 9);
    let entries = u64_at(&o, t + 17);
    let offsets = t + 25;
    let ids = offsets + (rays + 1) * 8;
    let weights = ids + entries * 4;
    let hits = weights + entries * 4;
    assert_eq!(hits + rays * 37 + 32, o.len(), "layout as documented");
    let with = |f: &dyn Fn(&mut Vec<u8>)| {
        let mut b = o.clone();
        f(&mut b);
        b
    };
    let set_f32 = |b: &mut Vec<u8>, at: usize, v: f32| b[at..at + 4].copy_from_slice(&v.to_le_bytes());
    let set_f64 = |b: &mut Vec<u8>, at: usize, v: f64| b[at..at + 8].copy_from_slice(&v.to_le_bytes());
    let set_u64 = |b: &mut Vec<u8>, at: usize, v: u64| b[at..at + 8].copy_from_slice(&v.to_le_bytes());
    let mid = o.len() / 2;
    let end = o.len();
    vec![
        ("a flipped bit", with(&|b| b[mid] ^= 0x10)),
        (
            "the last weight × 10",
            with(&|b| {
                let w = f32::from_le_bytes(b[hits - 4..hits].try_into().unwrap());
                set_f32(b, hits - 4, w * 10.0)
            }),
        ),
        ("cut short", o[..end - 100].to_vec()),
        ("the checksum cut off", o[..end - 32].to_vec()),
        ("another camera's body under this key", grafted.to_vec()),
        ("empty", Vec::new()),
        ("only the magic", o[..8].to_vec()),
        ("another magic", with(&|b| b[0] = b'X')),
        ("a zeroed checksum", with(&|b| b[end - 32..].fill(0))),
        ("junk appended", [o.clone(), vec![7u8; 64]].concat()),
        ("the last hit removed", [&o[..end - 32 - 37], &o[end - 32..]].concat()),
        (
            "resealed: a NaN hit distance",
            reseal(with(&|b| set_f64(b, hits, f64::NAN))),
        ),
        (
            "resealed: a negative hit distance",
            reseal(with(&|b| set_f64(b, hits + 37, -1.0))),
        ),
        (
            "resealed: a negative weight",
            reseal(with(&|b| set_f32(b, weights, -0.5))),
        ),
        (
            "resealed: an infinite weight",
            reseal(with(&|b| set_f32(b, weights + 4, f32::INFINITY))),
        ),
        (
            "resealed: a NaN weight",
            reseal(with(&|b| set_f32(b, weights + 8, f32::NAN))),
        ),
        (
            "resealed: a sample id out of range",
            reseal(with(&|b| b[ids..ids + 4].copy_from_slice(&u32::MAX.to_le_bytes()))),
        ),
        (
            "resealed: row offsets not monotone",
            reseal(with(&|b| set_u64(b, offsets + 8, u64::MAX))),
        ),
        (
            "resealed: a first row offset not 0",
            reseal(with(&|b| set_u64(b, offsets, 1))),
        ),
        (
            "resealed: a hit class that does not exist",
            reseal(with(&|b| b[hits + 12] = 9)),
        ),
        (
            "resealed: a hit on a surface that does not exist",
            reseal(with(&|b| {
                b[hits + 8..hits + 12].copy_from_slice(&u32::MAX.to_le_bytes())
            })),
        ),
        (
            "resealed: a NaN hit normal",
            reseal(with(&|b| set_f64(b, hits + 13, f64::NAN))),
        ),
        (
            "resealed: one entry more than stored",
            reseal(with(&|b| set_u64(b, t + 17, entries as u64 + 1))),
        ),
        (
            "resealed: a huge entry count",
            reseal(with(&|b| set_u64(b, t + 17, u64::MAX / 16))),
        ),
        (
            "resealed: one ray more",
            reseal(with(&|b| set_u64(b, t + 9, rays as u64 + 1))),
        ),
        (
            "resealed: another sample count",
            reseal(with(&|b| set_u64(b, t + 1, u64_at(b, t + 1) as u64 + 1))),
        ),
        ("resealed: another location", reseal(with(&|b| b[t] = 1))),
        ("resealed: a location that does not exist", reseal(with(&|b| b[t] = 5))),
    ]
}
