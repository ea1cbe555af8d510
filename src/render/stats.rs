//! What a frame computed: passes with their time, rays by kind, term
//! evaluations, and the count of non-finite values caught (which must be 0).
//! Printed by `lightlab render --stats` and shown in the app's status bar.

use crate::pixel::plan::{Decision, Plan};
use crate::pixel::shading::LightFactors;
pub use crate::pixel::trace::RayCounts;
use crate::scene::{Material, Terms};
use serde::Serialize;
use std::time::Instant;

/// One pass of the frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PassStats {
    /// "primary", "lighting" or "shade".
    pub name: String,
    /// Whether it ran this frame (false: cached, or not needed).
    pub ran: bool,
    /// Wall time in milliseconds (0 when it did not run).
    pub ms: f64,
    /// Why it ran or did not.
    pub why: String,
}

/// How many times each term was evaluated in the shade pass, and how many
/// non-finite results were caught.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct TermCounts {
    /// Ambient terms (one per hit pixel when ambient is planned).
    pub ambient: u64,
    /// Diffuse terms with a non-zero factor.
    pub diffuse: u64,
    /// Specular powers computed (`cos^n(phi)` with a base > 0).
    pub specular: u64,
    /// Pixels whose linear value was not finite (must be 0).
    #[serde(skip)]
    pub non_finite: u64,
    /// Shadow rays cast by the shade pass (from the corners of
    /// Gouraud-shaded triangles); added to the frame's shadow rays.
    #[serde(skip)]
    pub shadow_rays: u64,
    /// Lights evaluated in the shade pass itself, when there were too many
    /// for the light cache (`render::LIGHT_CACHE_BYTES`); not serialized
    /// (the frame's `light_evaluations` holds the total).
    #[serde(skip)]
    pub light_evaluations: u64,
}

impl TermCounts {
    /// Counts what [`crate::pixel::shading::contribution`] will evaluate for `f`.
    #[inline]
    pub fn count(&mut self, m: &Material, f: LightFactors, terms: Terms) {
        let lit = f.weight > 0.0;
        self.diffuse += u64::from(terms.diffuse && lit && f.diffuse > 0.0);
        self.specular += u64::from(terms.specular && lit && f.spec_base > 0.0 && m.ks > 0.0);
    }

    /// The sum of two counts.
    #[must_use]
    pub fn merged(self, o: Self) -> Self {
        Self {
            ambient: self.ambient + o.ambient,
            diffuse: self.diffuse + o.diffuse,
            specular: self.specular + o.specular,
            non_finite: self.non_finite + o.non_finite,
            shadow_rays: self.shadow_rays + o.shadow_rays,
            light_evaluations: self.light_evaluations + o.light_evaluations,
        }
    }
}

/// Everything `render --stats` prints.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Stats {
    /// `[width, height]`.
    pub size: [u32; 2],
    /// Threads used.
    pub threads: usize,
    /// The passes in order.
    pub passes: Vec<PassStats>,
    /// Rays by kind.
    pub rays: RayCounts,
    /// Term evaluations.
    pub terms: TermCounts,
    /// Light evaluations in the lighting pass (hit pixels x planned lights).
    pub light_evaluations: u64,
    /// Pixels whose ray hit a surface.
    pub hit_pixels: u64,
    /// Non-finite values caught before they reached a pixel (must be 0).
    pub non_finite: u64,
    /// The plan's decisions, with reasons.
    pub plan: Vec<Decision>,
    /// Total wall time of the frame, milliseconds.
    pub total_ms: f64,
    /// Which implementation made the frame: `"scalar"`, or `"fast (avx512)"`,
    /// `"fast (avx2)"`, `"fast (baseline)"` (see [`super::RenderPath`]).
    pub path: String,
}

impl Stats {
    pub(super) fn new(width: u32, height: u32, threads: usize, plan: &Plan) -> Self {
        Self {
            size: [width, height],
            threads,
            plan: plan.decisions.clone(),
            ..Self::default()
        }
    }

    pub(super) fn pass(&mut self, name: &str, ran: bool, t0: Instant, why: &str) {
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        self.total_ms += ms;
        self.passes.push(PassStats {
            name: name.into(),
            ran,
            ms: if ran { ms } else { 0.0 },
            why: why.into(),
        });
    }

    pub(super) fn skip(&mut self, name: &str, why: &str) {
        self.passes.push(PassStats {
            name: name.into(),
            ran: false,
            ms: 0.0,
            why: why.into(),
        });
    }

    /// A one-line summary for a status bar: "lighting + shade, 3.1 ms".
    #[must_use]
    pub fn summary(&self) -> String {
        let ran: Vec<&str> = self
            .passes
            .iter()
            .filter(|p| p.ran)
            .map(|p| p.name.as_str())
            .collect();
        let what = match ran.as_slice() {
            ["shade"] => "shade only".to_string(),
            _ => ran.join(" + "),
        };
        format!("{what}, {:.1} ms", self.total_ms)
    }
}
