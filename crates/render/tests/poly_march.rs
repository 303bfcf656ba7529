//! The paper's fixed-step nearest-centre method on polyhedral meshes, against analytic truth and
//! against the exact walker.
//!
//! Truth and tolerances: a uniform field gives α × chord to 1e-9 relative at any step (the ray is
//! cut at the exact boundary); on a uniform hex mesh (where the nearest-centre regions are the
//! cells) the mean error against the walker shrinks at least by a factor 0.7 per halving of the
//! step; on tetrahedra a linear field stays within gradient × cell diagonal × chord of the walker.
use sightline_field::{Domain, PolyMesh, SurfaceClass};
use sightline_render::traverse::cell_walk::CellWalker;
use sightline_render::traverse::poly_march::PolyMarcher;
use sightline_render::traverse::{Method, TraceError, Tracer};
use sightline_render::{Ray, Segment};
use sightline_testkit::testmesh::{box_exit, BoxSpec, CellShape};

const LO: [f64; 3] = [0.0, 0.0, 0.0];
const HI: [f64; 3] = [3.0, 2.5, 2.0];

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-12
}

/// Deterministic pseudo-random numbers in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn rays(n: usize, seed: u64) -> Vec<Ray> {
    let mut r = Lcg(seed);
    (0..n)
        .map(|_| {
            let o = [
                LO[0] + (HI[0] - LO[0]) * r.next(),
                LO[1] + (HI[1] - LO[1]) * r.next(),
                LO[2] + (HI[2] - LO[2]) * r.next(),
            ];
            let d = [r.next() - 0.5, r.next() - 0.5, r.next() - 0.5];
            Ray::new(o, d).unwrap()
        })
        .collect()
}

fn tau(segs: &[Segment], alpha: &[f64]) -> f64 {
    segs.iter().map(|s| alpha[s.cell as usize] * s.length()).sum()
}

fn mesh(shape: CellShape, n: [usize; 3]) -> PolyMesh {
    BoxSpec::uniform(LO, HI, n, shape).build().unwrap()
}

#[test]
fn uniform_field_is_exact_at_any_step_and_hits_match_the_walker() {
    for shape in [CellShape::Hex, CellShape::Prism, CellShape::Tet5, CellShape::Tet6] {
        let m = mesh(shape, [6, 5, 4]);
        let walker = CellWalker::new(&m);
        let alpha = vec![0.8; m.cell_count()];
        for h in [0.37, 0.1, 0.013] {
            let marcher = PolyMarcher::new(&m).with_step(h);
            for ray in rays(40, 3) {
                let (chord, _) = box_exit(LO, HI, ray.origin, ray.dir).unwrap();
                let mut segs = Vec::new();
                let hit = marcher.trace(&m, &ray, &mut segs).unwrap();
                assert!(close(tau(&segs, &alpha), 0.8 * chord, 1e-9), "{shape:?} h={h}");
                let mut wsegs = Vec::new();
                let whit = walker.trace(&m, &ray, &mut wsegs).unwrap();
                assert_eq!(hit, whit, "{shape:?}: the marcher stops where the walker does");
                // Contiguous from 0, merged, ends at the hit.
                assert_eq!(segs[0].t0, 0.0);
                for w in segs.windows(2) {
                    assert_eq!(w[0].t1, w[1].t0);
                    assert_ne!(w[0].cell, w[1].cell, "consecutive steps in one cell are merged");
                }
                assert!(segs.iter().all(|s| s.t1 > s.t0));
                assert_eq!(segs.last().unwrap().t1, hit.t);
            }
        }
    }
}

#[test]
fn steps_take_the_cell_nearest_their_midpoint() {
    // Independent check: brute-force nearest centre for each merged segment's steps.
    let m = mesh(CellShape::Tet6, [3, 3, 2]);
    let h = 0.05;
    let marcher = PolyMarcher::new(&m).with_step(h);
    for ray in rays(20, 11) {
        let mut segs = Vec::new();
        marcher.trace(&m, &ray, &mut segs).unwrap();
        for s in &segs {
            // Steps are [i·h, (i+1)·h] from the origin; replay those inside the segment.
            let mut i = (s.t0 / h).round() as u64;
            while (i as f64) * h < s.t1 {
                let (t, t1) = (i as f64 * h, ((i + 1) as f64 * h).min(s.t1));
                let p = ray.at(0.5 * (t + t1));
                let d2 = |c: &[f64; 3]| (0..3).map(|a| (c[a] - p[a]).powi(2)).sum::<f64>();
                let best = m.cell_centres().iter().map(d2).fold(f64::INFINITY, f64::min);
                let mine = d2(&m.cell_centres()[s.cell as usize]);
                assert!(mine <= best + 1e-12, "{s:?} step {i}: {mine} vs nearest {best}");
                i += 1;
            }
        }
    }
}

#[test]
fn fixed_step_converges_to_the_walker_as_the_step_shrinks() {
    // Uniform hexes: the nearest-centre regions are the cells, so the marcher's limit is the walk.
    let m = mesh(CellShape::Hex, [12, 10, 8]);
    let walker = CellWalker::new(&m);
    let mut r = Lcg(5);
    let alpha: Vec<f64> = (0..m.cell_count()).map(|_| 2.0 * r.next()).collect();
    let rs = rays(200, 17);
    let exact: Vec<f64> = rs
        .iter()
        .map(|ray| {
            let mut segs = Vec::new();
            walker.trace(&m, ray, &mut segs).unwrap();
            tau(&segs, &alpha)
        })
        .collect();
    let mut errs = Vec::new();
    for h in [0.1, 0.05, 0.025, 0.0125] {
        let marcher = PolyMarcher::new(&m).with_step(h);
        let mut sum = 0.0;
        for (ray, e) in rs.iter().zip(&exact) {
            let mut segs = Vec::new();
            marcher.trace(&m, ray, &mut segs).unwrap();
            sum += (tau(&segs, &alpha) - e).abs();
        }
        errs.push(sum / rs.len() as f64);
    }
    println!("mean |τ_step − τ_walk| at h = 0.1, 0.05, 0.025, 0.0125 m: {errs:?}");
    for w in errs.windows(2) {
        assert!(w[1] <= 0.7 * w[0], "error must shrink with the step: {errs:?}");
    }
}

#[test]
fn linear_field_on_tets_stays_close_to_the_walker() {
    let m = mesh(CellShape::Tet5, [6, 5, 4]);
    let walker = CellWalker::new(&m);
    let (a, b) = (0.2, 1.5);
    let alpha: Vec<f64> = m.cell_centres().iter().map(|c| a + b * c[2]).collect();
    let diag = (0.5f64.powi(2) * 3.0).sqrt();
    let marcher = PolyMarcher::new(&m);
    assert!(
        close(marcher.min_cell_size(), (0.125f64 / 6.0).cbrt(), 1e-9),
        "{}",
        marcher.min_cell_size()
    );
    let marcher = marcher.with_step(0.01);
    for ray in rays(50, 23) {
        let (mut s1, mut s2) = (Vec::new(), Vec::new());
        let hit = walker.trace(&m, &ray, &mut s1).unwrap();
        marcher.trace(&m, &ray, &mut s2).unwrap();
        let (tw, tm) = (tau(&s1, &alpha), tau(&s2, &alpha));
        assert!(
            (tw - tm).abs() <= b * diag * hit.t,
            "{ray:?}: walker {tw}, marcher {tm}"
        );
    }
}

#[test]
fn bad_steps_are_refused_and_the_tracer_dispatches() {
    let m = mesh(CellShape::Prism, [3, 3, 2]);
    let ray = Ray::new([1.0, 1.0, 1.0], [1.0, 0.0, 0.0]).unwrap();
    let mut segs = Vec::new();
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = PolyMarcher::new(&m)
            .with_step(h)
            .trace(&m, &ray, &mut segs)
            .unwrap_err();
        assert!(matches!(e, TraceError::BadStep(_)), "{e}");
    }
    let e = PolyMarcher::new(&m)
        .with_step(1e-12)
        .trace(&m, &ray, &mut segs)
        .unwrap_err();
    assert!(matches!(e, TraceError::Stalled { .. }), "{e}");
    let outside = Ray::new([5.0, 1.0, 1.0], [1.0, 0.0, 0.0]).unwrap();
    assert!(matches!(
        PolyMarcher::new(&m).trace(&m, &outside, &mut segs),
        Err(TraceError::OutsideDomain(_))
    ));

    let domain = Domain::Polyhedral(m);
    let t = Tracer::new(&domain, Method::FixedStep { step_m: None }).unwrap();
    // Default: half the smallest cell size (cube root of the smallest volume).
    let half = 0.5 * (1.0f64 * (2.5 / 3.0) * 1.0 / 2.0).cbrt();
    assert!(close(t.step().unwrap(), half, 1e-12), "{:?}", t.step());
    let hit = t.trace(&ray, &mut segs).unwrap();
    assert!(close(hit.t, 2.0, 1e-12));
    assert_eq!(hit.class, SurfaceClass::Wall);
    assert!(matches!(
        Tracer::new(&domain, Method::FixedStep { step_m: Some(-1.0) }),
        Err(TraceError::BadStep(_))
    ));
}
