//! Polygon meshes: triangles, their normals, and a bounding-volume
//! hierarchy to find the triangle a ray hits.
//!
//! **Face normal** (the lecture's cross product, right-hand rule): for a
//! triangle `V0 V1 V2`, `N = (V1 - V0) x (V2 - V0)`, normalized. Listing the
//! vertices counter-clockwise as seen from a side makes N point to that
//! side; reversing the winding flips N. The cross product's length is twice
//! the triangle's area, so a triangle whose vertices are collinear (or
//! repeated) has no normal: it is *degenerate* and is skipped.
//!
//! **Vertex normals** (for Gouraud and Phong shading of a smooth surface):
//! at each vertex, the sum of the unnormalized face normals of the
//! triangles around it, normalized: an *area-weighted* average, so a sliver
//! triangle does not count as much as a big one.
//!
//! **Intersection** is Möller and Trumbore's: solve `O + tD = V0 + b1 (V1 -
//! V0) + b2 (V2 - V0)` for `t, b1, b2` with Cramer's rule, in `f64`. The
//! barycentric weights `(1 - b1 - b2, b1, b2)` say where in the triangle S
//! lies; they interpolate vertex normals (Phong) or vertex colours
//! (Gouraud). A BVH (boxes around groups of triangles, split at the median)
//! makes a ray test about `log2(triangles)` boxes instead of every triangle.

use super::{Patch, Ray, SurfaceHit, gamma};
use glam::{DVec3, Vec3};

/// Where a mesh came from (kept so that a scene can be written back).
#[derive(Clone, Debug, PartialEq)]
pub enum MeshSource {
    /// `vertices` and `triangles` written in the scene file.
    Inline,
    /// A Wavefront OBJ file, as named in the scene file.
    Obj {
        /// The path as written (relative to the scene file).
        file: String,
    },
    /// `tessellated_sphere = { center, radius, slices, stacks }`.
    TessellatedSphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
        /// Divisions around the axis.
        slices: u32,
        /// Divisions from pole to pole.
        stacks: u32,
    },
    /// `cube = { center, size }`.
    Cube {
        /// Centre.
        center: Vec3,
        /// Edge length.
        size: f32,
    },
    /// The tessellation of a parametric surface.
    Parametric,
}

/// A triangle mesh, ready to be intersected.
#[derive(Clone)]
pub struct Mesh {
    /// Where it came from.
    pub source: MeshSource,
    /// Vertex positions.
    pub vertices: Vec<Vec3>,
    /// The triangles that are kept (non-degenerate), as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// For each kept triangle, its index in the input (for messages).
    pub input_index: Vec<u32>,
    /// Unit face normals `normalize((V1 - V0) x (V2 - V0))`.
    pub face_normals: Vec<Vec3>,
    /// The cross products before normalizing (length = twice the area).
    pub face_cross: Vec<Vec3>,
    /// Unit vertex normals when the mesh is smooth (area-weighted, or given
    /// exactly by a parametric surface); `None` for a faceted mesh.
    pub vertex_normals: Option<Vec<Vec3>>,
    /// Parameters (u, v) per vertex, for a parametric tessellation.
    pub vertex_uv: Option<Vec<[f64; 2]>>,
    /// Input triangles skipped because they are degenerate.
    pub degenerate: Vec<u32>,
    /// Every input triangle, as given.
    input: Vec<[u32; 3]>,
    /// Input triangles whose indices are out of range (skipped).
    pub out_of_range: Vec<u32>,
    bvh: Vec<Node>,
    order: Vec<u32>,
    /// Per kept triangle, `V0`, `V1 - V0` and `V2 - V0` in `f64`, ready for
    /// the intersection test.
    edges: Vec<[DVec3; 3]>,
}

impl std::fmt::Debug for Mesh {
    /// A summary: a mesh's arrays are too long to read in a message.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mesh")
            .field("source", &self.source)
            .field("vertices", &self.vertices.len())
            .field("triangles", &self.triangles.len())
            .field("smooth", &self.vertex_normals.is_some())
            .field("degenerate", &self.degenerate)
            .finish_non_exhaustive()
    }
}

impl PartialEq for Mesh {
    /// Same data. The renderer compares the scene's objects with the last
    /// frame's on every frame; those share the mesh behind an `Arc`, so the
    /// address test answers at once instead of comparing every vertex.
    fn eq(&self, o: &Self) -> bool {
        std::ptr::eq(self, o)
            || self.source == o.source
                && self.vertices == o.vertices
                && self.triangles == o.triangles
                && self.vertex_normals == o.vertex_normals
    }
}

/// A node of the BVH: a box and either two children or a run of triangles.
#[derive(Clone, Copy, Debug)]
struct Node {
    min: DVec3,
    max: DVec3,
    /// Leaf: first index into `order`; inner: index of the left child
    /// (the right child is `left + 1`... stored explicitly below).
    first: u32,
    /// Leaf: number of triangles (> 0); inner: 0.
    count: u32,
    /// Inner: index of the right child.
    right: u32,
}

/// Triangles per BVH leaf.
const LEAF: usize = 4;

impl Mesh {
    /// Builds a mesh from positions and index triples. Degenerate triangles
    /// and triangles with out-of-range indices are skipped (and listed);
    /// `smooth` asks for area-weighted vertex normals.
    #[must_use]
    pub fn new(source: MeshSource, vertices: Vec<Vec3>, input: &[[u32; 3]], smooth: bool) -> Self {
        let mut m = Self {
            source,
            vertices,
            triangles: Vec::new(),
            input_index: Vec::new(),
            face_normals: Vec::new(),
            face_cross: Vec::new(),
            vertex_normals: None,
            vertex_uv: None,
            degenerate: Vec::new(),
            input: input.to_vec(),
            out_of_range: Vec::new(),
            bvh: Vec::new(),
            order: Vec::new(),
            edges: Vec::new(),
        };
        let nv = m.vertices.len();
        for (i, t) in input.iter().enumerate() {
            if t.iter().any(|&k| k as usize >= nv) {
                m.out_of_range.push(i as u32);
                continue;
            }
            let [a, b, c] = t.map(|k| m.vertices[k as usize].as_dvec3());
            let cross = (b - a).cross(c - a);
            // Degenerate: the cross product is zero, or negligible next to
            // the edges (collinear up to rounding).
            let scale = (b - a).length() * (c - a).length();
            if !(cross.length() > scale * 1e-12) {
                m.degenerate.push(i as u32);
                continue;
            }
            m.triangles.push(*t);
            m.edges.push([a, b - a, c - a]);
            m.input_index.push(i as u32);
            m.face_cross.push(cross.as_vec3());
            m.face_normals.push(cross.normalize().as_vec3());
        }
        if smooth {
            let mut acc = vec![DVec3::ZERO; nv];
            for (t, c) in m.triangles.iter().zip(&m.face_cross) {
                for &k in t {
                    acc[k as usize] += c.as_dvec3();
                }
            }
            m.vertex_normals = Some(
                acc.iter()
                    .map(|a| a.try_normalize().unwrap_or(DVec3::Y).as_vec3())
                    .collect(),
            );
        }
        m.build_bvh();
        m
    }

    /// A UV sphere: `slices` around the axis, `stacks` from pole to pole,
    /// smooth (area-weighted vertex normals). Vertices at the poles are
    /// shared, so the triangles there are real triangles, not slivers.
    #[must_use]
    pub fn tessellated_sphere(center: Vec3, radius: f32, slices: u32, stacks: u32) -> Self {
        let slices = slices.max(3);
        let stacks = stacks.max(2);
        let c = center.as_dvec3();
        let r = f64::from(radius);
        let mut v = vec![(c + DVec3::Y * r).as_vec3()];
        for j in 1..stacks {
            let theta = std::f64::consts::PI * f64::from(j) / f64::from(stacks);
            for i in 0..slices {
                let phi = std::f64::consts::TAU * f64::from(i) / f64::from(slices);
                let d = DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    -theta.sin() * phi.sin(),
                );
                v.push((c + d * r).as_vec3());
            }
        }
        v.push((c - DVec3::Y * r).as_vec3());
        let south = (v.len() - 1) as u32;
        let ring = |j: u32, i: u32| 1 + (j - 1) * slices + (i % slices);
        let mut t = Vec::new();
        for i in 0..slices {
            t.push([0, ring(1, i), ring(1, i + 1)]);
        }
        for j in 1..stacks - 1 {
            for i in 0..slices {
                let (a, b) = (ring(j, i), ring(j, i + 1));
                let (c2, d) = (ring(j + 1, i), ring(j + 1, i + 1));
                t.push([a, c2, d]);
                t.push([a, d, b]);
            }
        }
        for i in 0..slices {
            t.push([ring(stacks - 1, i), south, ring(stacks - 1, i + 1)]);
        }
        Self::new(
            MeshSource::TessellatedSphere {
                center,
                radius,
                slices,
                stacks,
            },
            v,
            &t,
            true,
        )
    }

    /// An axis-aligned cube: 8 vertices, 12 triangles wound
    /// counter-clockwise seen from outside, faceted.
    #[must_use]
    pub fn cube(center: Vec3, size: f32) -> Self {
        let h = size * 0.5;
        let v: Vec<Vec3> = (0..8)
            .map(|i| {
                center
                    + Vec3::new(
                        if i & 1 == 0 { -h } else { h },
                        if i & 2 == 0 { -h } else { h },
                        if i & 4 == 0 { -h } else { h },
                    )
            })
            .collect();
        let t = [
            [0, 2, 3],
            [0, 3, 1], // -z
            [4, 5, 7],
            [4, 7, 6], // +z
            [0, 4, 6],
            [0, 6, 2], // -x
            [1, 3, 7],
            [1, 7, 5], // +x
            [0, 1, 5],
            [0, 5, 4], // -y
            [2, 6, 7],
            [2, 7, 3], // +y
        ];
        Self::new(MeshSource::Cube { center, size }, v, &t, false)
    }

    /// Every triangle as given, degenerate ones included.
    #[must_use]
    pub fn input_triangles(&self) -> &[[u32; 3]] {
        &self.input
    }

    /// The three vertices of kept triangle `i`.
    #[must_use]
    pub fn corners(&self, i: usize) -> Option<[Vec3; 3]> {
        let t = self.triangles.get(i)?;
        Some(t.map(|k| self.vertices.get(k as usize).copied().unwrap_or(Vec3::ZERO)))
    }

    /// The normals at the three corners of triangle `i`: the vertex normals
    /// of a smooth mesh, else the face normal three times.
    #[must_use]
    pub fn corner_normals(&self, i: usize) -> [Vec3; 3] {
        let face = self.face_normals.get(i).copied().unwrap_or(Vec3::Y);
        match (&self.vertex_normals, self.triangles.get(i)) {
            (Some(vn), Some(t)) => t.map(|k| vn.get(k as usize).copied().unwrap_or(face)),
            _ => [face; 3],
        }
    }

    /// The corner normals of triangle `patch.triangle` blended with the
    /// barycentric weights of `patch` (Phong's interpolated normal), and
    /// that blend renormalized on the face normal's side (vertex normals of
    /// a consistently wound mesh lie there; a badly made OBJ may not keep
    /// them so). `None` for an unknown triangle; the unit normal is `None`
    /// where the blend vanishes.
    #[must_use]
    pub fn blended_normal(&self, patch: Patch) -> Option<(Vec3, Option<Vec3>)> {
        let i = patch.triangle as usize;
        let face = *self.face_normals.get(i)?;
        let [n0, n1, n2] = self.corner_normals(i);
        let [b1, b2] = patch.b;
        let blend = n0 * (1.0 - b1 - b2) + n1 * b1 + n2 * b2;
        let unit = blend
            .try_normalize()
            .map(|u| if u.dot(face) < 0.0 { -u } else { u });
        Some((blend, unit))
    }

    /// The smallest box around every vertex.
    #[must_use]
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.bvh.first().map_or((Vec3::ZERO, Vec3::ZERO), |n| {
            (n.min.as_vec3(), n.max.as_vec3())
        })
    }

    fn build_bvh(&mut self) {
        let n = self.triangles.len();
        self.order = (0..n as u32).collect();
        self.bvh.clear();
        if n == 0 {
            return;
        }
        let boxes: Vec<(DVec3, DVec3)> = (0..n)
            .map(|i| {
                let [a, b, c] = self
                    .corners(i)
                    .unwrap_or([Vec3::ZERO; 3])
                    .map(Vec3::as_dvec3);
                (a.min(b).min(c), a.max(b).max(c))
            })
            .collect();
        self.bvh.push(Node {
            min: DVec3::ZERO,
            max: DVec3::ZERO,
            first: 0,
            count: 0,
            right: 0,
        });
        let mut stack = vec![(0usize, 0usize, n)];
        while let Some((node, lo, hi)) = stack.pop() {
            let (mut bmin, mut bmax) =
                (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
            let (mut cmin, mut cmax) = (bmin, bmax);
            for &t in &self.order[lo..hi] {
                let (a, b) = boxes[t as usize];
                bmin = bmin.min(a);
                bmax = bmax.max(b);
                let c = (a + b) * 0.5;
                cmin = cmin.min(c);
                cmax = cmax.max(c);
            }
            self.bvh[node].min = bmin;
            self.bvh[node].max = bmax;
            let ext = cmax - cmin;
            if hi - lo <= LEAF || ext.max_element() <= 0.0 {
                self.bvh[node].first = lo as u32;
                self.bvh[node].count = (hi - lo) as u32;
                continue;
            }
            let axis = if ext.x >= ext.y && ext.x >= ext.z {
                0
            } else if ext.y >= ext.z {
                1
            } else {
                2
            };
            let mid = (lo + hi) / 2;
            self.order[lo..hi].select_nth_unstable_by(mid - lo, |&p, &q| {
                let cp = (boxes[p as usize].0 + boxes[p as usize].1)[axis];
                let cq = (boxes[q as usize].0 + boxes[q as usize].1)[axis];
                cp.total_cmp(&cq)
            });
            let left = self.bvh.len();
            let empty = self.bvh[node];
            self.bvh.push(Node { count: 0, ..empty });
            self.bvh.push(Node { count: 0, ..empty });
            self.bvh[node].first = left as u32;
            self.bvh[node].right = left as u32 + 1;
            self.bvh[node].count = 0;
            stack.push((left, lo, mid));
            stack.push((left + 1, mid, hi));
        }
    }

    /// The closest hit with `0 < t < t_max`. With `any`, the first hit
    /// found (for shadow rays).
    #[must_use]
    pub fn intersect(&self, ray: &Ray, t_max: f32, any: bool) -> Option<SurfaceHit> {
        if self.bvh.is_empty() {
            return None;
        }
        let o = ray.origin.as_dvec3();
        let d = ray.dir.as_dvec3();
        let inv = d.recip();
        let mut best: Option<(f64, usize, f64, f64)> = None;
        let mut limit = f64::from(t_max);
        // Nodes to visit with the distance at which the ray enters them.
        let mut stack = [(0u32, 0.0f64); 64];
        let t_root = self
            .bvh
            .first()
            .and_then(|n| slab(n.min, n.max, o, inv, limit))?;
        stack[0] = (0, t_root);
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let (index, entered) = stack[sp];
            // A box entered beyond the closest hit so far cannot hold a
            // closer one.
            if entered > limit {
                continue;
            }
            let Some(node) = self.bvh.get(index as usize) else {
                continue;
            };
            if node.count > 0 {
                let (a, b) = (node.first as usize, (node.first + node.count) as usize);
                for &tri in self.order.get(a..b).unwrap_or(&[]) {
                    if let Some((t, b1, b2)) = self.hit_triangle(tri as usize, o, d, limit) {
                        limit = t;
                        best = Some((t, tri as usize, b1, b2));
                        if any {
                            break;
                        }
                    }
                }
                if any && best.is_some() {
                    break;
                }
            } else if sp + 2 <= stack.len() {
                // The nearer child is visited first, so that the farther
                // one is often skipped; each box is tested once.
                let entry = |i: u32| {
                    self.bvh
                        .get(i as usize)
                        .and_then(|n| slab(n.min, n.max, o, inv, limit))
                };
                let mut push = |i: u32, t: f64| {
                    stack[sp] = (i, t);
                    sp += 1;
                };
                match (entry(node.first), entry(node.right)) {
                    (Some(l), Some(r)) if r < l => {
                        push(node.first, l);
                        push(node.right, r);
                    }
                    (Some(l), Some(r)) => {
                        push(node.right, r);
                        push(node.first, l);
                    }
                    (Some(l), None) => push(node.first, l),
                    (None, Some(r)) => push(node.right, r),
                    (None, None) => {}
                }
            }
        }
        let (t, tri, b1, b2) = best?;
        let [v0, v1, v2] = self.corners(tri)?.map(Vec3::as_dvec3);
        // S from the barycentric weights: it lies on the triangle's plane
        // up to the rounding of these few operations.
        let p = v0 * (1.0 - b1 - b2) + v1 * b1 + v2 * b2;
        let point = p.as_vec3();
        if !point.is_finite() || !((t as f32) > 0.0) {
            return None;
        }
        let m = v0.abs().max(v1.abs()).max(v2.abs());
        let error = point.abs() * gamma(3) + (m * 8.0 * f64::EPSILON).as_vec3();
        let cross = self.face_cross.get(tri).copied().unwrap_or(Vec3::Y);
        Some(SurfaceHit {
            t: t as f32,
            point,
            normal: self.face_normals.get(tri).copied().unwrap_or(Vec3::Y),
            error,
            raw_length: cross.length(),
            patch: Some(Patch {
                triangle: tri as u32,
                b: [b1 as f32, b2 as f32],
            }),
        })
    }

    /// Möller-Trumbore for kept triangle `i`: `(t, b1, b2)` when the ray
    /// meets it with `0 < t < limit`.
    fn hit_triangle(&self, i: usize, o: DVec3, d: DVec3, limit: f64) -> Option<(f64, f64, f64)> {
        let [v0, e1, e2] = *self.edges.get(i)?;
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 || !det.is_finite() {
            return None; // the ray is parallel to the triangle
        }
        let s = o - v0;
        let b1 = s.dot(p) / det;
        if !(0.0..=1.0).contains(&b1) {
            return None;
        }
        let q = s.cross(e1);
        let b2 = d.dot(q) / det;
        if !(b2 >= 0.0 && b1 + b2 <= 1.0) {
            return None;
        }
        let t = e2.dot(q) / det;
        (t > 0.0 && t < limit && t.is_finite()).then_some((t, b1, b2))
    }
}

/// Where the ray `o + t/inv` enters the box, if it meets it for some
/// `0 <= t <= limit`. The far distance is enlarged by `1 + 2 gamma(3)` so
/// rounding can never make a ray slip between a box and its triangles
/// (pbrt's fix).
fn slab(min: DVec3, max: DVec3, o: DVec3, inv: DVec3, limit: f64) -> Option<f64> {
    let mut t0 = 0.0f64;
    let mut t1 = limit;
    for a in 0..3 {
        let (n, f) = ((min[a] - o[a]) * inv[a], (max[a] - o[a]) * inv[a]);
        // NaN (0 * infinity: the ray lies in the slab's boundary plane) is
        // ignored by min/max, which keeps the box.
        let (n, f) = if n > f { (f, n) } else { (n, f) };
        t0 = t0.max(n);
        t1 = t1.min(f * (1.0 + 2.0 * f64::from(gamma(3))));
        if t0 > t1 {
            return None;
        }
    }
    Some(t0)
}
