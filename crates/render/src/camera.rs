//! The observer: eye, orientation, viewport and resolution, and one ray per pixel centre (the
//! paper's "Visualization Set-up").
//!
//! Frames: world coordinates in m. The camera basis is right-handed: `forward` looks from the eye
//! to the viewport centre, `up` is the image's up, `right = forward × up` is the viewer's right.
//! Pixels: row 0 is the top of the image, column 0 is the left as the viewer sees it; pixel
//! (col, row) is sampled at its centre. Pixel index `row * width + col`.
use crate::ray::Ray;
use sightline_field::vec3::{cross, norm, scale};
use thiserror::Error;

/// Largest number of rays one camera may cast (64 Mi, an 8K image is 33 Mi).
pub const MAX_RAYS: u64 = 1 << 26;

/// Where the camera looks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Aim {
    /// At a point (m).
    LookAt([f64; 3]),
    /// Along a direction (any length).
    Direction([f64; 3]),
}

/// The image plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Viewport {
    /// A rectangle `width_m × height_m` at `distance_m` from the eye (the paper: 1 m, 2.4 × 1.6 m).
    Plane {
        /// Eye-to-viewport distance (m).
        distance_m: f64,
        /// Viewport width (m).
        width_m: f64,
        /// Viewport height (m).
        height_m: f64,
    },
    /// A vertical field of view in degrees; the width follows the resolution's aspect ratio.
    VerticalFov {
        /// Full vertical angle (degrees), in (0, 180).
        degrees: f64,
    },
}

/// Why a camera cannot be built.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum CameraError {
    /// A coordinate or size that is not finite.
    #[error("camera {0} is not finite")]
    NotFinite(&'static str),
    /// The view direction is zero (look_at equals eye).
    #[error("camera looks nowhere: look_at equals eye or direction is zero")]
    NoDirection,
    /// The up vector is zero or parallel to the view direction.
    #[error("camera up vector is zero or parallel to the view direction")]
    BadUp,
    /// A viewport size that is not positive.
    #[error("viewport {0} must be positive")]
    BadViewport(&'static str),
    /// A resolution that is zero or too large.
    #[error("resolution {width}×{height} must be at least 1×1 and at most {max} rays")]
    BadResolution {
        /// Columns.
        width: u64,
        /// Rows.
        height: u64,
        /// Ray limit.
        max: u64,
    },
}

/// A validated pinhole camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    eye: [f64; 3],
    forward: [f64; 3],
    right: [f64; 3],
    up: [f64; 3],
    half_width: f64,
    half_height: f64,
    width: usize,
    height: usize,
}

impl Camera {
    /// Builds a camera. `resolution` is `[width, height]` in pixels.
    pub fn new(
        eye: [f64; 3],
        aim: Aim,
        up: [f64; 3],
        viewport: Viewport,
        resolution: [usize; 2],
    ) -> Result<Self, CameraError> {
        if eye.iter().any(|c| !c.is_finite()) {
            return Err(CameraError::NotFinite("eye"));
        }
        let dir = match aim {
            Aim::LookAt(p) => {
                if p.iter().any(|c| !c.is_finite()) {
                    return Err(CameraError::NotFinite("look_at"));
                }
                [p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]]
            }
            Aim::Direction(d) => {
                if d.iter().any(|c| !c.is_finite()) {
                    return Err(CameraError::NotFinite("direction"));
                }
                d
            }
        };
        let n = norm(dir);
        if n == 0.0 {
            return Err(CameraError::NoDirection);
        }
        let forward = scale(dir, 1.0 / n);
        if up.iter().any(|c| !c.is_finite()) {
            return Err(CameraError::NotFinite("up"));
        }
        let right = cross(forward, up);
        let rn = norm(right);
        if rn < 1e-9 * norm(up).max(f64::MIN_POSITIVE) || rn == 0.0 {
            return Err(CameraError::BadUp);
        }
        let right = scale(right, 1.0 / rn);
        let up = cross(right, forward);
        let [width, height] = resolution;
        if width == 0 || height == 0 || (width as u64).saturating_mul(height as u64) > MAX_RAYS {
            return Err(CameraError::BadResolution {
                width: width as u64,
                height: height as u64,
                max: MAX_RAYS,
            });
        }
        let (half_width, half_height) = match viewport {
            Viewport::Plane {
                distance_m,
                width_m,
                height_m,
            } => {
                for (name, v) in [("distance", distance_m), ("width", width_m), ("height", height_m)] {
                    if !v.is_finite() {
                        return Err(CameraError::NotFinite(name));
                    }
                    if v <= 0.0 {
                        return Err(CameraError::BadViewport(name));
                    }
                }
                (0.5 * width_m / distance_m, 0.5 * height_m / distance_m)
            }
            Viewport::VerticalFov { degrees } => {
                if !(degrees.is_finite() && degrees > 0.0 && degrees < 180.0) {
                    return Err(CameraError::BadViewport("vertical field of view (0 < deg < 180)"));
                }
                let hh = (0.5 * degrees.to_radians()).tan();
                (hh * width as f64 / height as f64, hh)
            }
        };
        Ok(Camera {
            eye,
            forward,
            right,
            up,
            half_width,
            half_height,
            width,
            height,
        })
    }

    /// Image width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Image height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }
    /// Number of pixels (rays).
    pub fn pixel_count(&self) -> usize {
        self.width * self.height
    }
    /// The eye (m).
    pub fn eye(&self) -> [f64; 3] {
        self.eye
    }
    /// Unit view direction.
    pub fn forward(&self) -> [f64; 3] {
        self.forward
    }
    /// Horizontal and vertical full field of view (degrees).
    pub fn field_of_view_deg(&self) -> (f64, f64) {
        (
            2.0 * self.half_width.atan().to_degrees(),
            2.0 * self.half_height.atan().to_degrees(),
        )
    }

    /// The ray through the centre of pixel (`col`, `row`).
    pub fn ray(&self, col: usize, row: usize) -> Ray {
        let u = ((col as f64 + 0.5) / self.width as f64 * 2.0 - 1.0) * self.half_width;
        let v = (1.0 - (row as f64 + 0.5) / self.height as f64 * 2.0) * self.half_height;
        let d = [
            self.forward[0] + u * self.right[0] + v * self.up[0],
            self.forward[1] + u * self.right[1] + v * self.up[1],
            self.forward[2] + u * self.right[2] + v * self.up[2],
        ];
        let n = norm(d);
        Ray {
            origin: self.eye,
            dir: scale(d, 1.0 / n),
        }
    }

    /// The ray of pixel index `p = row * width + col`.
    pub fn ray_of_pixel(&self, p: usize) -> Ray {
        self.ray(p % self.width, p / self.width)
    }

    /// A stable text of every parameter, for hashing the ray table's inputs.
    pub fn fingerprint(&self) -> String {
        format!("{:?}", self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Camera {
        let vp = Viewport::Plane {
            distance_m: 1.0,
            width_m: 2.4,
            height_m: 1.6,
        };
        Camera::new(
            [0.5, 15.0, 2.0],
            Aim::LookAt([30.0, 15.0, 2.0]),
            [0.0, 0.0, 1.0],
            vp,
            [240, 160],
        )
        .unwrap()
    }

    #[test]
    fn paper_viewport_gives_about_sixty_degrees() {
        let (h, v) = paper().field_of_view_deg();
        // 2·atan(1.2) = 100.4° horizontally, 2·atan(0.8) = 77.3° vertically; the paper's "about
        // 60°" is not either, so only the exact geometry is asserted here.
        assert!((h - 2.0 * 1.2f64.atan().to_degrees()).abs() < 1e-12);
        assert!((v - 2.0 * 0.8f64.atan().to_degrees()).abs() < 1e-12);
    }

    #[test]
    fn row_zero_is_top_and_column_zero_is_left() {
        let cam = paper();
        let top = cam.ray(120, 0).dir;
        let bottom = cam.ray(120, 159).dir;
        assert!(top[2] > 0.0 && bottom[2] < 0.0);
        // Looking +x with z up, the viewer's left is +y.
        assert!(cam.ray(0, 80).dir[1] > 0.0 && cam.ray(239, 80).dir[1] < 0.0);
        // Pixel centres: the corner ray passes through (1, 1.2 − 0.005, 0.8 − 0.005) on the viewport.
        let d = cam.ray(0, 0).dir;
        assert!((d[1] / d[0] - (1.2 - 0.005)).abs() < 1e-12 && (d[2] / d[0] - (0.8 - 0.005)).abs() < 1e-12);
    }

    #[test]
    fn impossible_cameras_are_errors() {
        let vp = Viewport::Plane {
            distance_m: 1.0,
            width_m: 2.4,
            height_m: 1.6,
        };
        let z = [0.0, 0.0, 1.0];
        assert_eq!(
            Camera::new([0.0; 3], Aim::LookAt([0.0; 3]), z, vp, [2, 2]),
            Err(CameraError::NoDirection)
        );
        assert_eq!(
            Camera::new([0.0; 3], Aim::Direction([0.0, 0.0, 2.0]), z, vp, [2, 2]),
            Err(CameraError::BadUp)
        );
        let zero = Viewport::Plane {
            distance_m: 1.0,
            width_m: 0.0,
            height_m: 1.6,
        };
        assert!(matches!(
            Camera::new([0.0; 3], Aim::Direction([1.0, 0.0, 0.0]), z, zero, [2, 2]),
            Err(CameraError::BadViewport(_))
        ));
        assert!(matches!(
            Camera::new([0.0; 3], Aim::Direction([1.0, 0.0, 0.0]), z, vp, [100_000, 100_000]),
            Err(CameraError::BadResolution { .. })
        ));
        assert!(Camera::new([f64::NAN, 0.0, 0.0], Aim::Direction([1.0, 0.0, 0.0]), z, vp, [2, 2]).is_err());
    }
}
