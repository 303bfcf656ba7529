//! The report of a run as one camera saw it (`summary.json` in a folder of files, or in the
//! camera's folder): settings, source, ray table, where the lines of sight end, λ's marks A and
//! B, the signs seen. Serialised as declared, and read back without loss (a shard keeps its
//! reports this way); [`RunReport::set_frames`] recomputes what spans the frames, so a merged
//! run's marks are computed over all of its frames.
use crate::plan::Plan;
use serde::{Deserialize, Serialize};
use sightline_analysis::{peak_and_dip, ImageStats, Mark};
use sightline_input::{Case, SourceInfo};
use sightline_render::compose::ClearScene;
use sightline_render::table::RayTable;
use sightline_render::Hit;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// What a run did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// The version of sightline.
    pub sightline_version: Cow<'static, str>,
    /// The scene file's name, when the plan came from one.
    pub scene: Option<String>,
    /// The data read.
    pub data: DataReport,
    /// The optics used.
    pub optics: OpticsReport,
    /// The observer.
    pub camera: CameraReport,
    /// Ray casting.
    pub trace: TraceReport,
    /// Pixels per kind of surface their line of sight ends at (`wall`, `obstruction`, `opening`).
    pub hits: BTreeMap<Cow<'static, str>, usize>,
    /// Opacity at which a pixel counts as obscured.
    pub obscured_threshold: f64,
    /// Frames rendered.
    pub frames: usize,
    /// Time of the first (s).
    pub first_time_s: Option<f64>,
    /// Time of the last (s).
    pub last_time_s: Option<f64>,
    /// The paper's A: the global maximum of λ.
    #[serde(rename = "lambda_max_A")]
    pub lambda_max_a: Option<MarkReport>,
    /// The paper's B: the lowest λ after A.
    #[serde(rename = "lambda_min_after_A_B")]
    pub lambda_min_after_a_b: Option<MarkReport>,
    /// The signs drawn and how many pixels see each.
    pub signs: Vec<SignReport>,
}

/// `data` of [`RunReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DataReport {
    /// Format and version.
    pub format: String,
    /// Source label.
    pub source: String,
    /// Source kind.
    pub source_kind: Cow<'static, str>,
    /// Units as the input states them.
    pub units: String,
    /// Quantity.
    pub quantity: Cow<'static, str>,
    /// `cell` or `node`.
    pub location: Cow<'static, str>,
    /// Frames the source has.
    pub frames_available: usize,
    /// Cells of the domain.
    pub cells: usize,
}

/// `optics` of [`RunReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OpticsReport {
    /// α_m (m²/g).
    pub mass_extinction_m2_per_g: f64,
    /// Y_s, if known.
    pub soot_yield: Option<f64>,
    /// δ_m (m²/g), if known (Eq. 6).
    pub mass_optical_density_m2_per_g: Option<f64>,
}

/// `camera` of [`RunReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraReport {
    /// Eye (m).
    pub eye: [f64; 3],
    /// Unit view direction.
    pub forward: [f64; 3],
    /// Width, height (pixels).
    pub resolution: [usize; 2],
    /// Horizontal and vertical field of view (degrees).
    pub field_of_view_deg: [f64; 2],
}

/// `trace` of [`RunReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceReport {
    /// Method, e.g. `Exact`.
    pub method: String,
    /// Entries of the camera table.
    pub table_entries: usize,
    /// Its size in memory (bytes).
    pub table_bytes: usize,
    /// Whether it came from the cache.
    pub table_reused: bool,
}

/// A marked frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MarkReport {
    /// Output number.
    pub frame: usize,
    /// Time (s).
    pub time_s: f64,
    /// λ there.
    pub lambda: f64,
}

/// A sign and the pixels that see it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SignReport {
    /// Name.
    pub name: String,
    /// Pixels that see it in the clear scene.
    pub pixels_seen: usize,
}

impl From<&Mark> for MarkReport {
    fn from(m: &Mark) -> MarkReport {
        MarkReport {
            frame: m.index,
            time_s: m.time_s,
            lambda: m.value,
        }
    }
}

impl RunReport {
    /// The report of a run of `plan` on `case` from `source`, whose camera `c` (first geometry
    /// state) has `table`, `hits` and `clear`, after frames whose (time s, statistics) are
    /// `rows`, in order.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        plan: &Plan,
        c: usize,
        case: &Case,
        source: &SourceInfo,
        table: Option<&RayTable>,
        hits: &[Hit],
        clear: &ClearScene,
        table_reused: bool,
        rows: &[(f64, ImageStats)],
    ) -> RunReport {
        let info = source;
        let mut classes = BTreeMap::new();
        for h in hits {
            *classes.entry(Cow::Borrowed(h.class.name())).or_insert(0usize) += 1;
        }
        let camera = &plan.cameras[c].camera;
        let (hfov, vfov) = camera.field_of_view_deg();
        let mut report = RunReport {
            sightline_version: Cow::Borrowed(env!("CARGO_PKG_VERSION")),
            scene: plan
                .origin
                .as_ref()
                .and_then(|p| p.file_name())
                .map(|n| n.to_string_lossy().to_string()),
            data: DataReport {
                format: case.format.clone(),
                source: info.label.clone(),
                source_kind: info.kind.describe().into(),
                units: info.units.clone(),
                quantity: info.quantity.name().into(),
                location: info.location.name().into(),
                frames_available: info.times.len(),
                cells: case.domain.cell_count(),
            },
            optics: OpticsReport {
                mass_extinction_m2_per_g: plan.optics.mass_extinction_m2_per_kg / 1000.0,
                soot_yield: plan.optics.soot_yield,
                mass_optical_density_m2_per_g: plan.optics.mass_optical_density().map(|d| d / 1000.0),
            },
            camera: CameraReport {
                eye: camera.eye(),
                forward: camera.forward(),
                resolution: [camera.width(), camera.height()],
                field_of_view_deg: [hfov, vfov],
            },
            trace: TraceReport {
                method: format!("{:?}", plan.method),
                table_entries: table.map_or(0, RayTable::entry_count),
                table_bytes: table.map_or(0, RayTable::size_bytes),
                table_reused,
            },
            hits: classes,
            obscured_threshold: plan.output.obscured_threshold,
            frames: 0,
            first_time_s: None,
            last_time_s: None,
            lambda_max_a: None,
            lambda_min_after_a_b: None,
            signs: plan
                .targets
                .iter()
                .filter(|t| t.drawn)
                .zip(&clear.sign_pixels)
                .map(|(t, px)| SignReport {
                    name: t.rect.name.clone(),
                    pixels_seen: px.len(),
                })
                .collect(),
        };
        report.set_frames(rows);
        report
    }

    /// Sets what spans the frames from the (time s, statistics) of every frame, in order: the
    /// count, the first and last times, and λ's marks A and B.
    pub fn set_frames(&mut self, rows: &[(f64, ImageStats)]) {
        let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
        let lambda: Vec<f64> = rows.iter().map(|r| r.1.std_dev).collect();
        let marks = peak_and_dip(&times, &lambda);
        self.frames = rows.len();
        self.first_time_s = rows.first().map(|r| r.0);
        self.last_time_s = rows.last().map(|r| r.0);
        self.lambda_max_a = marks.as_ref().map(|(a, _)| a.into());
        self.lambda_min_after_a_b = marks.as_ref().and_then(|(_, b)| b.as_ref().map(Into::into));
    }
}
