//! Parametric surfaces `P(u, v) = (x(u, v), y(u, v), z(u, v))`.
//!
//! **Normal.** The partial derivatives `dP/du` and `dP/dv` are two tangent
//! vectors of the surface at `P(u, v)`, so `N = dP/du x dP/dv`, normalized.
//! Both are computed exactly with dual numbers (one evaluation of each
//! coordinate on `(u + e1, v + e2)`).
//!
//! **Poles and seams.** Where the parametrisation degenerates (the poles of
//! a latitude-longitude sphere, where a whole row of `u` maps to one point),
//! `dP/du = 0` and the cross product vanishes, but the surface has a normal
//! there all the same: the limit of the normals of nearby points. It is
//! taken by stepping towards the middle of the domain by shrinking amounts
//! until the cross product is non-zero, which also keeps the orientation of
//! the neighbouring normals. A seam (`u = 0` and `u = 2 pi` meeting) needs
//! nothing special: both sides get the same exact normal.
//!
//! **Rendering** is by tessellation: a grid of `resolution = [nu, nv]`
//! quads, two triangles each, wound so that the face normal `(V1 - V0) x
//! (V2 - V0)` agrees with `dP/du x dP/dv`. Every vertex carries the exact
//! normal and its `(u, v)`; at a hit, `(u, v)` is interpolated with the
//! barycentric weights, so the computation panel can show `dP/du`, `dP/dv`
//! and their cross product at S. (Ray-patch intersection would avoid the
//! facets but needs Newton iteration per pixel; the tessellation also lets
//! the flat, Gouraud and Phong shadings be compared on the same surface.)

use super::formula::{Dual, Formula};
use super::mesh::{Mesh, MeshSource};
use glam::DVec3;

/// A parametric surface and its tessellation.
#[derive(Clone, Debug, PartialEq)]
pub struct Parametric {
    /// `x(u, v)`.
    pub x: Formula,
    /// `y(u, v)`.
    pub y: Formula,
    /// `z(u, v)`.
    pub z: Formula,
    /// `[u_min, u_max]`.
    pub u: [f64; 2],
    /// `[v_min, v_max]`.
    pub v: [f64; 2],
    /// Quads along u and v.
    pub resolution: [u32; 2],
    /// The triangles that render it.
    pub mesh: Mesh,
}

/// `P`, its partial derivatives and the normal at one `(u, v)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tangents {
    /// `P(u, v)`.
    pub point: DVec3,
    /// `dP/du`.
    pub du: DVec3,
    /// `dP/dv`.
    pub dv: DVec3,
    /// `dP/du x dP/dv` at `(u, v)` (zero at a pole).
    pub cross: DVec3,
    /// The unit normal: the cross product normalized, or its limit where it
    /// vanishes.
    pub normal: DVec3,
    /// True when the cross product vanished and `normal` is the limit.
    pub degenerate: bool,
}

impl Parametric {
    /// Builds the surface and tessellates it (`resolution` is clamped to at
    /// least 1 x 1 and at most 1024 x 1024).
    #[must_use]
    pub fn new(
        x: Formula,
        y: Formula,
        z: Formula,
        u: [f64; 2],
        v: [f64; 2],
        resolution: [u32; 2],
    ) -> Self {
        let resolution = resolution.map(|r| r.clamp(1, 1024));
        let mut s = Self {
            x,
            y,
            z,
            u,
            v,
            resolution,
            mesh: Mesh::new(MeshSource::Parametric, Vec::new(), &[], false),
        };
        s.mesh = s.tessellate();
        s
    }

    /// The same surface tessellated with `resolution` quads.
    #[must_use]
    pub fn with_resolution(&self, resolution: [u32; 2]) -> Self {
        Self::new(
            self.x.clone(),
            self.y.clone(),
            self.z.clone(),
            self.u,
            self.v,
            resolution,
        )
    }

    /// `P(u, v)`.
    #[must_use]
    pub fn point(&self, u: f64, v: f64) -> DVec3 {
        DVec3::new(
            self.x.eval(&[u, v]),
            self.y.eval(&[u, v]),
            self.z.eval(&[u, v]),
        )
    }

    /// `P`, `dP/du`, `dP/dv` and their cross product, exactly.
    #[must_use]
    pub fn raw_tangents(&self, u: f64, v: f64) -> (DVec3, DVec3, DVec3) {
        let args = [Dual::<2>::var(u, 0), Dual::var(v, 1)];
        let (x, y, z) = (self.x.eval(&args), self.y.eval(&args), self.z.eval(&args));
        (
            DVec3::new(x.v, y.v, z.v),
            DVec3::new(x.d[0], y.d[0], z.d[0]),
            DVec3::new(x.d[1], y.d[1], z.d[1]),
        )
    }

    /// The tangents and the normal at `(u, v)`, with the limit taken at a
    /// degenerate point (see the module docs). Never NaN: a surface with
    /// no normal anywhere near gets +y.
    #[must_use]
    pub fn tangents(&self, u: f64, v: f64) -> Tangents {
        let (point, du, dv) = self.raw_tangents(u, v);
        let cross = du.cross(dv);
        let size = (du.length() + dv.length()).max(self.extent() * 1e-300);
        let ok = |c: DVec3| c.is_finite() && c.length() > 1e-12 * size * size;
        if ok(cross) {
            return Tangents {
                point,
                du,
                dv,
                cross,
                normal: cross.normalize(),
                degenerate: false,
            };
        }
        // The limit from inside the domain.
        let cu = 0.5 * (self.u[0] + self.u[1]);
        let cv = 0.5 * (self.v[0] + self.v[1]);
        let mut normal = DVec3::Y;
        for s in [1e-7, 1e-5, 1e-3, 1e-2] {
            let (uu, vv) = (u + (cu - u) * s, v + (cv - v) * s);
            let (_, a, b) = self.raw_tangents(uu, vv);
            let c = a.cross(b);
            if c.is_finite() && c.length() > 0.0 {
                normal = c.normalize();
                break;
            }
        }
        Tangents {
            point,
            du,
            dv,
            cross,
            normal,
            degenerate: true,
        }
    }

    /// The central-difference tangents at `(u, v)` with step `relative`
    /// times each parameter range (for comparison with the exact ones).
    #[must_use]
    pub fn central_tangents(&self, u: f64, v: f64, relative: f64) -> (DVec3, DVec3) {
        let hu = relative * (self.u[1] - self.u[0]).abs().max(f64::MIN_POSITIVE);
        let hv = relative * (self.v[1] - self.v[0]).abs().max(f64::MIN_POSITIVE);
        (
            (self.point(u + hu, v) - self.point(u - hu, v)) / (2.0 * hu),
            (self.point(u, v + hv) - self.point(u, v - hv)) / (2.0 * hv),
        )
    }

    /// A rough size of the surface (for relative thresholds).
    fn extent(&self) -> f64 {
        let a = self.point(self.u[0], self.v[0]);
        let b = self.point(self.u[1], self.v[1]);
        let c = self.point(0.5 * (self.u[0] + self.u[1]), 0.5 * (self.v[0] + self.v[1]));
        ((a - c).length() + (b - c).length()).max(1e-300)
    }

    /// The grid of `(nu + 1) x (nv + 1)` vertices with exact normals.
    fn tessellate(&self) -> Mesh {
        let [nu, nv] = self.resolution;
        let mut vertices = Vec::new();
        let mut normals = Vec::new();
        let mut uv = Vec::new();
        for j in 0..=nv {
            let v = self.v[0] + (self.v[1] - self.v[0]) * f64::from(j) / f64::from(nv);
            for i in 0..=nu {
                let u = self.u[0] + (self.u[1] - self.u[0]) * f64::from(i) / f64::from(nu);
                let t = self.tangents(u, v);
                // A point where P is not finite stays non-finite: the
                // triangles that touch it are then degenerate and left out
                // (never stretched to some stand-in point).
                vertices.push(t.point.as_vec3());
                normals.push(t.normal.as_vec3());
                uv.push([u, v]);
            }
        }
        let idx = |i: u32, j: u32| j * (nu + 1) + i;
        let mut tris = Vec::new();
        for j in 0..nv {
            for i in 0..nu {
                let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
                // (b - a) ~ dP/du, (c - a) ~ dP/du + dP/dv: the cross
                // product has the orientation of dP/du x dP/dv.
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            }
        }
        let mut mesh = Mesh::new(MeshSource::Parametric, vertices, &tris, false);
        mesh.vertex_normals = Some(normals);
        mesh.vertex_uv = Some(uv);
        mesh
    }

    /// The grid points where `P(u, v)` is not finite (their triangles are
    /// left out), as `(u, v)`.
    #[must_use]
    pub fn non_finite_points(&self) -> Vec<[f64; 2]> {
        let uv = self.mesh.vertex_uv.as_deref().unwrap_or(&[]);
        self.mesh
            .vertices
            .iter()
            .zip(uv)
            .filter(|(p, _)| !p.is_finite())
            .map(|(_, uv)| *uv)
            .collect()
    }

    /// The `(u, v)` whose `P(u, v)` is closest to the point `s` near the
    /// parameters `start` (a few Gauss-Newton steps with the exact
    /// tangents, kept inside the domain). Interpolating `(u, v)` across a
    /// triangle is only approximate, and poorly so next to a pole, where one
    /// corner stands for a whole row of `u`.
    #[must_use]
    pub fn project(&self, s: DVec3, start: [f64; 2]) -> [f64; 2] {
        let [mut u, mut v] = start;
        let clamp = |x: f64, r: [f64; 2]| x.clamp(r[0].min(r[1]), r[0].max(r[1]));
        for _ in 0..8 {
            let (p, du, dv) = self.raw_tangents(u, v);
            let e = s - p;
            // Normal equations of the 3 x 2 system [du dv] (x, y) = e, with a
            // small damping so a vanishing du (a pole) cannot divide by 0.
            let (a, b, c) = (du.dot(du), du.dot(dv), dv.dot(dv));
            let damp = 1e-12 * (a + c).max(f64::MIN_POSITIVE);
            let (a, c) = (a + damp, c + damp);
            let det = a * c - b * b;
            if !(det.is_finite() && det > 0.0) {
                break;
            }
            let (r1, r2) = (du.dot(e), dv.dot(e));
            let x = (c * r1 - b * r2) / det;
            let y = (a * r2 - b * r1) / det;
            if !(x.is_finite() && y.is_finite()) {
                break;
            }
            let (nu, nv) = (clamp(u + x, self.u), clamp(v + y, self.v));
            if (nu - u).abs() + (nv - v).abs() < 1e-15 {
                break;
            }
            u = nu;
            v = nv;
        }
        [u, v]
    }

    /// `(u, v)` at a point of triangle `tri` with barycentric weights `b`.
    #[must_use]
    pub fn uv_at(&self, tri: usize, b: [f32; 2]) -> Option<[f64; 2]> {
        let uv = self.mesh.vertex_uv.as_ref()?;
        let t = self.mesh.triangles.get(tri)?;
        let w = [
            1.0 - f64::from(b[0]) - f64::from(b[1]),
            f64::from(b[0]),
            f64::from(b[1]),
        ];
        let mut out = [0.0; 2];
        for (k, &vi) in t.iter().enumerate() {
            let p = uv.get(vi as usize)?;
            out[0] += w[k] * p[0];
            out[1] += w[k] * p[1];
        }
        Some(out)
    }
}
