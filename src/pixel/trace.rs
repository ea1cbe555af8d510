//! Mirror reflection and refraction: Whitted-style recursive rays.
//!
//! At a surface point S of a material with `kr > 0` (a mirror) or `kt > 0`
//! (transparent), and only when `[effects] max_depth > 0`, the colour seen
//! along the primary ray gets two more terms:
//!
//! ```text
//! I = I_phong + kr * I(reflected ray) + kt * I(refracted ray)
//! ```
//!
//! * The reflected direction is the incoming direction D mirrored about N:
//!   `D - 2(D.N)N` (the same mirror as the lecture's `R = 2(N.L)N - L`,
//!   applied to `L = -D`).
//! * The refracted direction follows Snell's law `n1 sin(theta1) = n2
//!   sin(theta2)`. Entering a material (the viewer is on the side its
//!   normal points to), `n1 = 1`, `n2 = ior`; leaving it, the other way
//!   round. When `sin(theta2)` would exceed 1 there is no refracted ray:
//!   *total internal reflection*, and the transmitted share `kt` is
//!   reflected instead.
//! * With `[effects] fresnel = true`, Schlick's approximation `F = F0 + (1 -
//!   F0)(1 - cos theta)^5` splits `kt` into a reflected part `kt F` and a
//!   transmitted part `kt (1 - F)`, so glass mirrors more at grazing angles.
//!
//! Recursion stops after `max_depth` bounces, and earlier when a ray could
//! no longer change the picture: a ray is only cast while the product of
//! the weights along its path (its *throughput*) is at least 1/256, a
//! little less than one display code. Shadow rays treat every object as
//! opaque (hard shadows; glass casts a full shadow).
//!
//! **The ray budget.** Every hit of a material with both `kr` and `kt`
//! casts two rays, so the rays behind one pixel form a binary tree: with
//! `kr = kt = 1` the throughput never falls and `max_depth = 20` would mean
//! about a million rays per pixel. A tree is therefore also cut by a
//! budget: the rays behind one primary ray (secondary rays, and the shadow
//! rays cast from their hit points) number at most [`PIXEL_RAY_BUDGET`].
//! The tree is walked depth first, reflection before refraction, and a ray
//! is cast only while the budget still holds it and all the shadow rays its
//! hit may need (so every point seen in a mirror is lit completely or not
//! at all); the budget then loses the ray and the shadow rays actually
//! cast. The cut is the same for every thread and in the probe, which
//! says where it happened. The lecture's scenes never reach it (the
//! glass preset's largest tree is far smaller than a full tree of depth 5,
//! 62 rays).

use super::plan::Plan;
use super::surface::{self, SurfacePoint};
use crate::geometry::{self, Ray};
use crate::pixel::shading;
use crate::scene::Scene;
use glam::Vec3;
use serde::Serialize;

/// Rays cast, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RayCounts {
    /// One per pixel when the primary pass ran.
    pub primary: u64,
    /// Shadow rays (only with `[effects] shadows`).
    pub shadow: u64,
    /// Mirror-reflection rays.
    pub reflection: u64,
    /// Refraction rays.
    pub refraction: u64,
    /// Primary rays whose tree of secondary rays the per-pixel ray budget
    /// cut short (`trace::PIXEL_RAY_BUDGET`).
    pub budget_cut: u64,
}

impl RayCounts {
    /// The sum of two counts.
    #[must_use]
    pub fn merged(self, o: Self) -> Self {
        Self {
            primary: self.primary + o.primary,
            shadow: self.shadow + o.shadow,
            reflection: self.reflection + o.reflection,
            refraction: self.refraction + o.refraction,
            budget_cut: self.budget_cut + o.budget_cut,
        }
    }
}

/// Rays whose throughput falls below this are not cast.
pub const MIN_THROUGHPUT: f32 = 1.0 / 256.0;

pub use crate::scene::limits::PIXEL_RAY_BUDGET;

/// What is left of one primary ray's [`PIXEL_RAY_BUDGET`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RayBudget {
    left: u32,
    per_ray: u32,
    cut: bool,
}

impl RayBudget {
    /// A full budget for one primary ray of a frame with this plan. Each
    /// secondary ray costs itself plus the shadow rays its hit may cast
    /// (one per light with shadows; three per light at a Gouraud mesh's
    /// corners).
    #[must_use]
    pub fn for_primary(plan: &Plan) -> Self {
        let shadowed = plan.lights.iter().filter(|l| l.shadows).count() as u32;
        let per_hit = if plan.gouraud { 3 } else { 1 };
        Self {
            left: PIXEL_RAY_BUDGET,
            per_ray: 1 + shadowed.saturating_mul(per_hit),
            cut: false,
        }
    }

    /// Takes one secondary ray from the budget, if the budget still holds
    /// it and every shadow ray its hit may cast; `false`, and the budget is
    /// marked as cut, when it does not.
    fn take(&mut self) -> bool {
        if self.left >= self.per_ray {
            self.left -= 1;
            true
        } else {
            self.cut = true;
            false
        }
    }

    /// Spends the shadow rays a secondary hit did cast (at most what
    /// [`RayBudget::take`] made sure of).
    fn spend(&mut self, shadow_rays: u64) {
        self.left = self
            .left
            .saturating_sub(u32::try_from(shadow_rays).unwrap_or(u32::MAX));
    }

    /// True when some ray was not cast because the budget was spent.
    #[must_use]
    pub fn was_cut(&self) -> bool {
        self.cut
    }
}

/// One secondary ray from S and what it brought back.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Bounce {
    /// The weight applied to the ray's colour (kr, kt, or their Fresnel split).
    pub weight: f32,
    /// The ray's unit direction.
    pub dir: [f32; 3],
    /// The colour the ray saw (before weighting).
    pub color: [f32; 3],
}

/// The reflection and refraction at S.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Secondary {
    /// `kr I_reflected + kt I_refracted`: what is added to the Phong colour.
    pub color: [f32; 3],
    /// The mirror ray, if cast.
    pub reflection: Option<Bounce>,
    /// The refracted ray, if cast.
    pub refraction: Option<Bounce>,
    /// Schlick's F, when Fresnel is on and the material transmits.
    pub fresnel: Option<f32>,
    /// True when Snell's law has no solution (total internal reflection).
    pub total_internal_reflection: bool,
    /// True when the ray at S travels inside the material (leaving it).
    pub leaving: bool,
    /// True (at S, the primary hit) when [`PIXEL_RAY_BUDGET`] ended the
    /// tree of rays behind it before `max_depth` and the throughput did.
    pub cut_by_budget: bool,
}

/// The reflection and refraction at a primary hit `sp` seen along
/// `incoming`: [`secondary`] with a full [`RayBudget`]; a cut tree is
/// counted in `counts.budget_cut`. What the renderer, the supersampler and
/// the probe all call, so their trees are the same.
#[must_use]
pub fn secondary_of_primary(
    scene: &Scene,
    plan: &Plan,
    sp: &SurfacePoint,
    incoming: Vec3,
    counts: &mut RayCounts,
) -> Secondary {
    let mut budget = RayBudget::for_primary(plan);
    let s = secondary(scene, plan, sp, incoming, 0, 1.0, &mut budget, counts);
    counts.budget_cut += u64::from(s.cut_by_budget);
    s
}

/// `D - 2(D.N)N`: the mirror direction of an incoming `d`.
#[must_use]
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - 2.0 * d.dot(n) * n
}

/// Snell's law for the incoming unit direction `d`, the unit normal `n` on
/// the incoming side (`d.n <= 0`) and `eta = n1/n2`. `None` on total
/// internal reflection.
#[must_use]
pub fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t > 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    (d * eta + n * (eta * cos_i - cos_t)).try_normalize()
}

/// Schlick's approximation of the Fresnel reflectance between media of
/// indices `n1` (incoming side) and `n2`, for `cos_i = -d.n`.
#[must_use]
pub fn schlick(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let f0 = ((n1 - n2) / (n1 + n2)).powi(2);
    // Going into a less dense medium the angle that matters is the
    // transmitted one; with total internal reflection F = 1.
    let cos = if n1 > n2 {
        let sin2_t = (n1 / n2).powi(2) * (1.0 - cos_i * cos_i);
        if sin2_t > 1.0 {
            return 1.0;
        }
        (1.0 - sin2_t).sqrt()
    } else {
        cos_i
    };
    let c = (1.0 - cos.clamp(0.0, 1.0)).powi(5);
    (f0 + (1.0 - f0) * c).clamp(0.0, 1.0)
}

/// The Phong colour at a surface point: ambient plus every planned light,
/// with shadow rays when the plan has them. The primary pixels get the same
/// value through the cached passes; this is for points seen in mirrors.
#[must_use]
pub fn local_color(scene: &Scene, plan: &Plan, sp: &SurfacePoint, counts: &mut RayCounts) -> Vec3 {
    // A Gouraud-shaded mesh blends its corners' colours, lit from where
    // this ray came from.
    if plan.gouraud {
        let eye = sp.point + sp.view * sp.t;
        if let Some(g) = super::gouraud::shade_point(scene, plan, sp, eye) {
            counts.shadow += g.shadow_rays;
            return g.color;
        }
    }
    let m = scene.material_of(sp.object);
    let ia = shading::ambient_strength(&scene.lights);
    let mut value = shading::ambient(m, ia, plan.terms);
    for planned in &plan.lights {
        if let Some(e) = surface::evaluate_light(
            scene, planned, plan.model, sp.point, sp.normal, sp.view, sp.offset,
        ) {
            counts.shadow += u64::from(e.shadow_ray);
            let c = shading::contribution(m, e.incidence.strength, e.geometry.factors, plan.terms);
            value = shading::accumulate(value, c);
        }
    }
    value
}

/// The colour seen along a secondary `ray` that has already bounced `depth`
/// times with the given throughput.
#[must_use]
#[allow(clippy::too_many_arguments)]
pub fn trace(
    scene: &Scene,
    plan: &Plan,
    ray: &Ray,
    depth: u32,
    throughput: f32,
    budget: &mut RayBudget,
    counts: &mut RayCounts,
) -> Vec3 {
    let Some(sp) = surface::surface_at(scene, ray.origin, ray) else {
        return scene.render.background;
    };
    let before = counts.shadow;
    let local = local_color(scene, plan, &sp, counts);
    budget.spend(counts.shadow - before);
    let sec = secondary(scene, plan, &sp, ray.dir, depth, throughput, budget, counts);
    shading::add_sat(local, Vec3::from(sec.color))
}

/// Traces one secondary ray leaving `sp` in direction `dir` with `weight`
/// (the mirror or the refracted ray): what it sees, before weighting.
#[allow(clippy::too_many_arguments)]
fn bounce(
    scene: &Scene,
    plan: &Plan,
    sp: &SurfacePoint,
    dir: Vec3,
    weight: f32,
    depth: u32,
    throughput: f32,
    budget: &mut RayBudget,
    counts: &mut RayCounts,
) -> Bounce {
    let ray = Ray {
        origin: geometry::leave(sp.point, sp.normal, sp.offset, dir),
        dir,
    };
    let c = trace(
        scene,
        plan,
        &ray,
        depth + 1,
        throughput * weight,
        budget,
        counts,
    );
    Bounce {
        weight,
        dir: dir.to_array(),
        color: c.to_array(),
    }
}

/// The reflection and refraction at `sp`, reached by a ray with direction
/// `incoming` after `depth` bounces. Zero for materials without `kr` or
/// `kt`, beyond `max_depth`, below [`MIN_THROUGHPUT`], or once `budget` is
/// spent. A primary hit starts with [`RayBudget::for_primary`].
#[must_use]
#[allow(clippy::too_many_arguments)]
pub fn secondary(
    scene: &Scene,
    plan: &Plan,
    sp: &SurfacePoint,
    incoming: Vec3,
    depth: u32,
    throughput: f32,
    budget: &mut RayBudget,
    counts: &mut RayCounts,
) -> Secondary {
    let mut out = Secondary::default();
    if !plan.secondary || depth >= scene.effects.max_depth {
        return out;
    }
    let m = scene.material_of(sp.object);
    if m.kr <= 0.0 && m.kt <= 0.0 {
        return out;
    }
    let n = sp.normal;
    let d = incoming;
    // The normal faces the incoming ray; if that is the geometric normal's
    // negative, the ray travels inside the material and is leaving it.
    let leaving = sp.flipped;
    out.leaving = leaving;
    let ior = m.ior.max(1e-3);
    let (n1, n2) = if leaving { (ior, 1.0) } else { (1.0, ior) };
    let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
    let mut kr = m.kr;
    let mut kt = m.kt;
    if kt > 0.0 && scene.effects.fresnel {
        let f = schlick(cos_i, n1, n2);
        out.fresnel = Some(f);
        kr += kt * f;
        kt *= 1.0 - f;
    }
    let t_dir = if kt > 0.0 {
        refract(d, n, n1 / n2)
    } else {
        None
    };
    if kt > 0.0 && t_dir.is_none() {
        out.total_internal_reflection = true;
        kr += kt;
        kt = 0.0;
    }
    let mut color = Vec3::ZERO;
    if kr > 0.0 && throughput * kr >= MIN_THROUGHPUT && budget.take() {
        let r = reflect(d, n).try_normalize().unwrap_or(n);
        counts.reflection += 1;
        let b = bounce(scene, plan, sp, r, kr, depth, throughput, budget, counts);
        color = shading::add_sat(color, Vec3::from(b.color) * kr);
        out.reflection = Some(b);
    }
    if let Some(t) = t_dir
        && throughput * kt >= MIN_THROUGHPUT
        && budget.take()
    {
        counts.refraction += 1;
        let b = bounce(scene, plan, sp, t, kt, depth, throughput, budget, counts);
        color = shading::add_sat(color, Vec3::from(b.color) * kt);
        out.refraction = Some(b);
    }
    out.color = color.to_array();
    if depth == 0 {
        out.cut_by_budget = budget.was_cut();
    }
    out
}
