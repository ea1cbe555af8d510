//! The pinhole camera of docs/scene-format.md section 3: pixels to rays, and points back to
//! pixels.
//!
//! The camera looks from `eye` towards `target`. Its orthonormal basis is
//! `forward = normalize(target - eye)`, `right = normalize(forward x up)`
//! and `true_up = right x forward`. An image plane at distance 1 in front of
//! the eye has height `2 tan(fov_y / 2)` and width `aspect` times that. The
//! ray of pixel (x, y) goes through the pixel's centre `(x + 0.5, y + 0.5)`,
//! with x from the left and y from the top.

use crate::geometry::{Ray, unit_vector};
use crate::scene::Camera;
use glam::{Vec2, Vec3};

/// A camera prepared for one image size: everything the per-pixel ray
/// computation needs, computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The eye, Q.
    pub eye: Vec3,
    /// Unit vector towards the target.
    pub forward: Vec3,
    /// Unit vector to the right on screen.
    pub right: Vec3,
    /// Unit vector up on screen.
    pub up: Vec3,
    /// Half the image-plane height, `tan(fov_y / 2)`.
    pub half_h: f32,
    /// Half the image-plane width, `aspect * tan(fov_y / 2)`.
    pub half_w: f32,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl View {
    /// Prepares `camera` for a `width` x `height` image. A degenerate camera
    /// (eye = target, or up parallel to the view, which validation rejects)
    /// falls back to looking down -z with +y up rather than producing NaN.
    #[must_use]
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let width = width.max(1);
        let height = height.max(1);
        let forward = unit_vector(
            camera.target - camera.eye,
            camera.target.as_dvec3() - camera.eye.as_dvec3(),
        )
        .unwrap_or(Vec3::NEG_Z);
        let right = unit_vector(
            forward.cross(camera.up),
            forward.as_dvec3().cross(camera.up.as_dvec3()),
        )
        .or_else(|| forward.cross(Vec3::Y).try_normalize())
        .or_else(|| forward.cross(Vec3::Z).try_normalize())
        .unwrap_or(Vec3::X);
        let up = right.cross(forward);
        let fov = camera.fov_y.clamp(1e-3, 179.9).to_radians();
        let half_h = (fov * 0.5).tan();
        let aspect = width as f32 / height as f32;
        Self {
            eye: camera.eye,
            forward,
            right,
            up,
            half_h,
            half_w: half_h * aspect,
            width,
            height,
        }
    }

    /// The un-normalized direction through image position `(sx, sy)` in
    /// pixel units (`(x + 0.5, y + 0.5)` is pixel (x, y)'s centre).
    #[must_use]
    pub fn direction_at(&self, sx: f32, sy: f32) -> Vec3 {
        let px = (2.0 * sx / self.width as f32 - 1.0) * self.half_w;
        let py = (1.0 - 2.0 * sy / self.height as f32) * self.half_h;
        self.forward + self.right * px + self.up * py
    }

    /// The primary ray through the centre of pixel (x, y).
    #[must_use]
    pub fn ray(&self, x: u32, y: u32) -> Ray {
        self.ray_at(x as f32 + 0.5, y as f32 + 0.5)
    }

    /// The primary ray through image position `(sx, sy)` in pixel units.
    #[must_use]
    pub fn ray_at(&self, sx: f32, sy: f32) -> Ray {
        let d = self.direction_at(sx, sy);
        Ray {
            origin: self.eye,
            dir: d.try_normalize().unwrap_or(self.forward),
        }
    }

    /// Where `point` appears on the image, in pixel units (the inverse of
    /// [`View::ray_at`]); `None` if it is behind (or in the plane of) the eye.
    #[must_use]
    pub fn project(&self, point: Vec3) -> Option<Vec2> {
        let rel = point - self.eye;
        let z = rel.dot(self.forward);
        if !(z > 1e-6 * rel.length()) {
            return None;
        }
        let px = rel.dot(self.right) / z;
        let py = rel.dot(self.up) / z;
        let sx = (px / self.half_w + 1.0) * 0.5 * self.width as f32;
        let sy = (1.0 - py / self.half_h) * 0.5 * self.height as f32;
        let s = Vec2::new(sx, sy);
        s.is_finite().then_some(s)
    }
}
