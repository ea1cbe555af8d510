//! The A/B compare view: a second copy of the scene with its own
//! parameters and the same camera, shown beside the first, with a
//! difference image |A − B| (amplified 4x) so that "n = 10 versus n = 100"
//! or "Phong versus Blinn" is seen at one glance.

use super::worker::Worker;
use crate::render::Frame;
use crate::scene::Scene;

/// The B side.
pub struct Compare {
    /// B's scene (its camera follows A's).
    pub scene: Scene,
    worker: Worker,
    requested: Option<(Scene, u32, u32)>,
    /// B's latest frame.
    pub frame: Option<Frame>,
    /// Textures of B and of the difference image.
    pub textures: Option<(egui::TextureHandle, egui::TextureHandle)>,
    dirty: bool,
    /// The largest channel difference between A and B, in display codes.
    pub max_difference: u8,
    /// The share of the pixels where A and B differ at all.
    pub changed_share: f32,
    a_id: u64,
}

impl Compare {
    /// B as a copy of `scene`.
    #[must_use]
    pub fn new(scene: Scene, worker: Worker) -> Self {
        Self {
            scene,
            worker,
            requested: None,
            frame: None,
            textures: None,
            dirty: true,
            max_difference: 0,
            changed_share: 0.0,
            a_id: 0,
        }
    }

    /// What B changes of A, as the lines of B's scene file that differ
    /// from A's (at most `max` of them).
    #[must_use]
    pub fn differences(&self, a: &Scene, max: usize) -> Vec<String> {
        let ta = crate::io::scene_to_toml(a);
        let tb = crate::io::scene_to_toml(&self.scene);
        let la: std::collections::HashSet<&str> = ta.lines().collect();
        tb.lines()
            .filter(|l| !l.trim().is_empty() && !la.contains(l))
            .take(max)
            .map(str::to_string)
            .collect()
    }

    /// Requests B's frame at `size`, with A's camera; receives a finished
    /// one and updates the textures (using A's frame for the difference).
    pub fn update(
        &mut self,
        ctx: &egui::Context,
        a_scene: &Scene,
        a_frame: Option<&Frame>,
        a_id: u64,
        size: (u32, u32),
    ) {
        if a_id != self.a_id {
            self.a_id = a_id;
            self.dirty = true;
        }
        self.scene.camera = a_scene.camera;
        let wanted = (self.scene.clone(), size.0, size.1);
        if self.requested.as_ref() != Some(&wanted) {
            self.worker.submit(&self.scene, size.0, size.1, None);
            self.requested = Some(wanted);
        }
        if let Some(d) = self.worker.poll() {
            self.frame = Some(d.frame);
            self.dirty = true;
        }
        let (Some(b), Some(a)) = (&self.frame, a_frame) else {
            return;
        };
        if !self.dirty || (a.width, a.height) != (b.width, b.height) {
            return;
        }
        let size = [b.width as usize, b.height as usize];
        let mut diff = vec![255u8; b.rgba.len()];
        let mut max = 0u8;
        let mut changed = 0usize;
        for ((d, pa), pb) in diff
            .chunks_mut(4)
            .zip(a.rgba.chunks(4))
            .zip(b.rgba.chunks(4))
        {
            let mut any = false;
            for c in 0..3 {
                let v = pa[c].abs_diff(pb[c]);
                max = max.max(v);
                any |= v > 0;
                d[c] = v.saturating_mul(4);
            }
            changed += usize::from(any);
        }
        self.max_difference = max;
        self.changed_share = changed as f32 / (b.width as f32 * b.height as f32).max(1.0);
        let img_b = egui::ColorImage::from_rgba_unmultiplied(size, &b.rgba);
        let img_d = egui::ColorImage::from_rgba_unmultiplied(size, &diff);
        match &mut self.textures {
            Some((tb, td)) => {
                tb.set(img_b, egui::TextureOptions::LINEAR);
                td.set(img_d, egui::TextureOptions::LINEAR);
            }
            None => {
                self.textures = Some((
                    ctx.load_texture("compare-b", img_b, egui::TextureOptions::LINEAR),
                    ctx.load_texture("compare-diff", img_d, egui::TextureOptions::LINEAR),
                ));
            }
        }
        self.dirty = false;
    }
}
