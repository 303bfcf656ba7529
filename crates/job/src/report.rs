//! The report of a run as one camera saw it (`summary.json` in a folder of files, or in the
//! camera's folder): settings, source, ray table, where the lines of sight end, λ's marks A and
//! B, the signs seen. Serialised as declared, and read back without loss (a shard keeps its
//! reports this way); [`RunReport::set_frames`] recomputes what spans the frames, so a merged
//! run's marks are computed over all of its frames.
use crate::plan::Plan;
use crate::sink::Losses;
use serde::{Deserialize, Serialize};
use sightline_analysis::maps::{slug, LOSS_BLOCKED, LOSS_NO_DATA};
use sightline_analysis::{peak_and_dip, ImageStats, MapView, Mark, RouteView};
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
    /// Every target (signs and others) and its time of loss in the camera's view.
    pub targets: Vec<TargetReport>,
    /// The floor maps: where their points are, so the arrays can be placed on a floor plan.
    pub maps: Vec<MapReport>,
    /// The routes and their times of loss.
    pub routes: Vec<RouteReport>,
    /// The beams.
    pub beams: Vec<BeamReport>,
}

/// A target in [`RunReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetReport {
    /// Name.
    pub name: String,
    /// C of S = C/K.
    pub visibility_factor: f64,
    /// The direction its face looks, if it faces one way.
    pub normal: Option<[f64; 3]>,
    /// The largest reading distance (m), if set.
    pub max_distance_m: Option<f64>,
    /// First time from which the camera does not see it again (s); `null`: still seen at the
    /// last frame, or never seen by any pixel.
    pub time_of_loss_s: Option<f64>,
}

/// A floor map in [`RunReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapReport {
    /// Name.
    pub name: String,
    /// File stem of its arrays (`map_<slug>.npy`, `map_<slug>_time_of_loss.npy`).
    pub slug: String,
    /// Its targets.
    pub targets: Vec<String>,
    /// Eye height (m).
    pub z_m: f64,
    /// Point spacing (m).
    pub spacing_m: f64,
    /// Lower corner `[x, y]` of the area (m).
    pub min_xy: [f64; 2],
    /// Upper corner `[x, y]` (m).
    pub max_xy: [f64; 2],
    /// Columns (x) and rows (y); row 0 is the largest y, column 0 the smallest x, point (r, c)
    /// at `(min_x + (c + ½)·spacing, max_y − (r + ½)·spacing)`.
    pub shape: [usize; 2],
    /// Points where someone can stand.
    pub points_with_data: usize,
    /// Of those, how many lose every target during the run.
    pub points_lost: usize,
    /// The earliest time of loss over the map (s); `null` when no point loses its targets.
    pub earliest_time_of_loss_s: Option<f64>,
}

/// A route in [`RunReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RouteReport {
    /// Name.
    pub name: String,
    /// Its targets.
    pub targets: Vec<String>,
    /// Length along its waypoints (m).
    pub length_m: f64,
    /// Points sampled along it.
    pub points: usize,
    /// Eye height (m).
    pub z_m: f64,
    /// First time from which some part of it sees none of its targets for the rest of the run
    /// (s); `null` when none is lost.
    pub time_of_loss_s: Option<f64>,
}

/// A beam in [`RunReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeamReport {
    /// Name.
    pub name: String,
    /// Ends (m).
    pub from: [f64; 3],
    /// Ends (m).
    pub to: [f64; 3],
    /// Length (m).
    pub length_m: f64,
    /// Whether a surface strictly between the ends stops it.
    pub blocked: bool,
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
    /// Whether α_m was used: not when the source holds the extinction coefficient itself.
    pub mass_extinction_used: bool,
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
                mass_extinction_used: !matches!(
                    info.quantity,
                    sightline_field::SmokeQuantity::Extinction | sightline_field::SmokeQuantity::FuelConcentration
                ),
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
            targets: Vec::new(),
            maps: Vec::new(),
            routes: Vec::new(),
            beams: Vec::new(),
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

    /// Sets the times of loss of the targets, maps and routes from `losses` (over every frame:
    /// a merged run sets them from all of its shards' frames).
    pub fn set_losses(&mut self, losses: &Losses) {
        let time = |t: f64| t.is_finite().then_some(t);
        for (i, t) in self.targets.iter_mut().enumerate() {
            t.time_of_loss_s = losses.targets.get(i).copied().and_then(time);
        }
        for (i, m) in self.maps.iter_mut().enumerate() {
            let loss = losses.maps.get(i).map(Vec::as_slice).unwrap_or(&[]);
            let lost: Vec<f64> = loss
                .iter()
                .filter(|t| t.is_finite() && **t != LOSS_NO_DATA && **t != LOSS_BLOCKED)
                .map(|&t| f64::from(t))
                .collect();
            m.points_with_data = loss.iter().filter(|&&t| t != LOSS_NO_DATA).count();
            m.points_lost = lost.len();
            m.earliest_time_of_loss_s = lost.iter().copied().reduce(f64::min);
        }
        for (i, r) in self.routes.iter_mut().enumerate() {
            r.time_of_loss_s = losses.routes.get(i).copied().and_then(time);
        }
    }

    /// Adds the targets, maps, routes and beams of the plan (first geometry state) with their
    /// times of loss ([`RunReport::set_losses`]).
    pub fn add_observers(
        &mut self,
        plan: &Plan,
        maps: &[MapView],
        routes: &[RouteView],
        beams: &[sightline_analysis::beams::BeamLine],
        losses: &Losses,
    ) {
        self.targets = plan
            .targets
            .iter()
            .map(|t| TargetReport {
                name: t.rect.name.clone(),
                visibility_factor: t.visibility_factor,
                normal: t.facing.normal,
                max_distance_m: t.facing.max_distance_m,
                time_of_loss_s: None,
            })
            .collect();
        self.maps = plan
            .maps
            .iter()
            .zip(maps)
            .map(|(spec, view)| MapReport {
                name: spec.name.clone(),
                slug: slug(&spec.name),
                targets: spec.targets.clone(),
                z_m: spec.z_m,
                spacing_m: view.grid.spacing_m,
                min_xy: view.grid.min_xy,
                max_xy: view.grid.max_xy,
                shape: [view.grid.nx, view.grid.ny],
                points_with_data: 0,
                points_lost: 0,
                earliest_time_of_loss_s: None,
            })
            .collect();
        self.routes = plan
            .routes
            .iter()
            .zip(routes)
            .map(|(spec, view)| RouteReport {
                name: spec.name.clone(),
                targets: spec.targets.clone(),
                length_m: view.length_m,
                points: view.observers.points,
                z_m: spec.z_m,
                time_of_loss_s: None,
            })
            .collect();
        self.beams = plan
            .beams
            .iter()
            .zip(beams)
            .map(|(b, line)| BeamReport {
                name: b.name.clone(),
                from: b.from,
                to: b.to,
                length_m: line.length_m,
                blocked: line.blocked,
            })
            .collect();
        self.set_losses(losses);
    }
}
