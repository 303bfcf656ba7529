//! HIDE_OBST / SHOW_OBST lines appended by a running FDS become solid events on the case, with
//! obstruction numbers mapped to the domain's surfaces mesh by mesh.
use sightline_input::fds::{open, FdsOptions};
use sightline_input::SolidEvent;
use std::path::Path;

#[test]
fn hide_and_show_obst_become_solid_events() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/fds/room_fire_2mesh");
    let dir = std::env::temp_dir().join(format!("sightline-fds-events-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for e in std::fs::read_dir(&src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join(e.file_name())).unwrap();
    }
    let smv = dir.join("model.smv");
    let mut text = std::fs::read_to_string(&smv).unwrap();
    let case = open(&smv, &FdsOptions::default()).unwrap();
    let obstructions: Vec<String> = case
        .domain
        .surfaces()
        .iter()
        .filter(|s| s.class == sightline_field::SurfaceClass::Obstruction)
        .map(|s| s.name.clone())
        .collect();
    assert!(obstructions.len() >= 3, "{obstructions:?}");
    text.push_str("\nHIDE_OBST     1\n     2      30.00\nSHOW_OBST     1\n     2      60.00\nHIDE_OBST     2\n     1      45.00\nHIDE_OBST     1\n   999      10.00\n");
    std::fs::write(&smv, text).unwrap();
    let case = open(&smv, &FdsOptions::default()).unwrap();
    // Surfaces are numbered mesh by mesh: mesh 1 of this fixture has 6 obstructions, so mesh 2's
    // first one is surface 6.
    assert_eq!(
        case.solid_events[0],
        SolidEvent {
            time_s: 30.0,
            surface: 1,
            present: false
        }
    );
    assert_eq!(case.solid_events[1].time_s, 45.0);
    assert_eq!(
        case.solid_events[1],
        SolidEvent {
            time_s: 45.0,
            surface: 6,
            present: false
        }
    );
    assert_eq!(
        case.solid_events[2],
        SolidEvent {
            time_s: 60.0,
            surface: 1,
            present: true
        }
    );
    assert_eq!(
        case.solid_events.len(),
        3,
        "the event naming obstruction 999 is skipped"
    );
    assert!(case.warnings.iter().any(|w| w.contains("999")));
    assert_eq!(case.removed_solids_at(50.0).len(), 2);
    assert_eq!(case.removed_solids_at(70.0).len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}
