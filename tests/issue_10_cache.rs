//! Issue 10: a saved ray table is verified before use. A table whose bytes were changed in any
//! way (a weight scaled, a bit flipped, cut short, another camera's body under this key) is
//! reported as damaged, rebuilt and rewritten; the results equal those of a clean run.
mod common;
use common::*;

/// Runs a scene; stderr and the outputs (name, size, FNV-1a hash), without the table itself
/// `summary.json` and `run.json` (which say whether the table was reused).
fn run(scene: &std::path::Path) -> (String, Vec<(String, usize, u64)>) {
    let o = sightline(&["render", scene.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{err}");
    let out = scene.parent().unwrap().join("out");
    let fnv = |b: &[u8]| {
        b.iter().fold(0xcbf29ce484222325u64, |h, &x| {
            (h ^ u64::from(x)).wrapping_mul(0x100000001b3)
        })
    };
    let outputs = files(&out)
        .into_iter()
        .filter(|(n, _)| !["ray_table.bin", "summary.json", "run.json"].contains(&n.as_str()))
        .map(|(n, b)| (n, b.len(), fnv(&b)))
        .collect();
    (err, outputs)
}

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

    let mid = original.len() / 2;
    let mut flipped = original.clone();
    flipped[mid] ^= 0x10;
    let mut scaled = original.clone();
    // The last weight of the table (just before the 60 × 40 hit records of 37 bytes) times ten.
    let w_end = original.len() - 60 * 40 * 37;
    let w = f32::from_le_bytes(original[w_end - 4..w_end].try_into().unwrap());
    scaled[w_end - 4..w_end].copy_from_slice(&(w * 10.0).to_le_bytes());
    let cut = original[..original.len() - 100].to_vec();
    for (what, bytes) in [
        ("flipped bit", flipped),
        ("weight × 10", scaled),
        ("cut short", cut),
        ("grafted body", grafted),
    ] {
        std::fs::write(&table, &bytes).unwrap();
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
}
