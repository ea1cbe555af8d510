//! A bounding-volume hierarchy over a scene's objects, for scenes with many.
//!
//! [`super::intersect`] asks every object in turn, which is right for the
//! handful of spheres and planes a lecture scene has, and the clearest
//! statement of the reference's "closest hit with t > 0". A scene of 10,000 spheres
//! would ask 10,000 questions per ray; a BVH asks about twenty. It puts a
//! box around each *bounded* object (spheres, meshes, tessellations,
//! parametric and implicit surfaces), then boxes around halves of those
//! boxes, and so on: a ray that misses a box skips everything inside it.
//! Planes have no box and are asked directly, as before.
//!
//! The answer is the same closest hit as the linear search (the same
//! object, the same surface record): every object whose box the ray enters
//! is asked exactly as [`super::intersect`] asks it, with the closest `t`
//! found so far as its bound. Only the order of the questions differs,
//! which matters for exact ties alone (two surfaces at the same `f32`
//! distance), where the linear search keeps the one earlier in the file
//! and this one keeps the one it met first.
//!
//! Boxes are padded by a relative `1e-5` of their size (far more than the
//! rounding of the slab test), so a ray that grazes an object's box is
//! never turned away from an object the linear search would hit.

use super::Shape;
use super::{Hit, Ray, intersect_shape};
use glam::Vec3;

/// Objects per leaf.
const LEAF_SIZE: usize = 4;

/// A scene is given a BVH when it has more bounded objects than this;
/// below it the linear search is as fast (and the lecture's scenes keep
/// exactly the search they always had).
pub const MIN_OBJECTS: usize = 32;

/// One node: a box and either two children or a run of objects.
#[derive(Clone, Copy, Debug)]
struct Node {
    min: Vec3,
    max: Vec3,
    /// Leaf: first index into `order`; inner: index of the left child (the
    /// right one is `left + 1`).
    start: u32,
    /// Leaf: number of objects; inner: 0.
    count: u32,
}

/// The hierarchy over one object list.
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Object indices, grouped by leaf.
    order: Vec<u32>,
    /// Objects without a box (planes), asked for every ray.
    unbounded: Vec<u32>,
}

/// The box around one object, or `None` for a plane (and for any shape
/// whose box is not finite, which then goes with the planes).
fn bounds_of(shape: &Shape) -> Option<(Vec3, Vec3)> {
    let (lo, hi) = match shape {
        &Shape::Sphere { center, radius } => (center - Vec3::splat(radius), center + radius),
        Shape::Plane { .. } => return None,
        Shape::Mesh(m) => m.bounds(),
        Shape::Parametric(p) => p.mesh.bounds(),
        Shape::Implicit(f) => f.bounds,
    };
    let size = lo.abs().max(hi.abs()).max_element();
    let pad = size * 1e-5 + f32::MIN_POSITIVE;
    let (lo, hi) = (lo - Vec3::splat(pad), hi + Vec3::splat(pad));
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

impl Bvh {
    /// Builds the hierarchy of `objects` (median splits along the widest
    /// axis of the boxes' centres).
    #[must_use]
    pub fn build<O: AsRef<Shape>>(objects: &[O]) -> Self {
        let mut boxes = Vec::new();
        let mut unbounded = Vec::new();
        for (i, o) in objects.iter().enumerate() {
            match bounds_of(o.as_ref()) {
                Some(b) => boxes.push((i as u32, b)),
                None => unbounded.push(i as u32),
            }
        }
        let mut bvh = Self {
            nodes: Vec::with_capacity(2 * boxes.len() / LEAF_SIZE + 1),
            order: Vec::with_capacity(boxes.len()),
            unbounded,
        };
        if !boxes.is_empty() {
            bvh.nodes.push(Node {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
                start: 0,
                count: 0,
            });
            // (node, range of `boxes`) still to split; no recursion, so a
            // degenerate scene cannot run out of stack.
            let mut todo = vec![(0usize, 0usize, boxes.len())];
            while let Some((node, lo, hi)) = todo.pop() {
                let part = &mut boxes[lo..hi];
                let (mut bmin, mut bmax) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
                let (mut cmin, mut cmax) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
                for (_, (a, b)) in part.iter() {
                    bmin = bmin.min(*a);
                    bmax = bmax.max(*b);
                    let c = (*a + *b) * 0.5;
                    cmin = cmin.min(c);
                    cmax = cmax.max(c);
                }
                let extent = cmax - cmin;
                if part.len() <= LEAF_SIZE || extent.max_element() <= 0.0 {
                    bvh.nodes[node] = Node {
                        min: bmin,
                        max: bmax,
                        start: bvh.order.len() as u32,
                        count: part.len() as u32,
                    };
                    bvh.order.extend(part.iter().map(|(i, _)| *i));
                    continue;
                }
                let axis = if extent.x >= extent.y && extent.x >= extent.z {
                    0
                } else if extent.y >= extent.z {
                    1
                } else {
                    2
                };
                let mid = part.len() / 2;
                part.select_nth_unstable_by(mid, |p, q| {
                    let cp = p.1.0[axis] + p.1.1[axis];
                    let cq = q.1.0[axis] + q.1.1[axis];
                    cp.total_cmp(&cq).then(p.0.cmp(&q.0))
                });
                let left = bvh.nodes.len();
                bvh.nodes.push(Node {
                    min: Vec3::ZERO,
                    max: Vec3::ZERO,
                    start: 0,
                    count: 0,
                });
                bvh.nodes.push(Node {
                    min: Vec3::ZERO,
                    max: Vec3::ZERO,
                    start: 0,
                    count: 0,
                });
                bvh.nodes[node] = Node {
                    min: bmin,
                    max: bmax,
                    start: left as u32,
                    count: 0,
                };
                todo.push((left + 1, lo + mid, hi));
                todo.push((left, lo, lo + mid));
            }
        }
        bvh
    }

    /// The closest hit with `t > 0` among `objects` (which must be the list
    /// the hierarchy was built from).
    #[must_use]
    pub fn intersect<O: AsRef<Shape>>(&self, objects: &[O], ray: &Ray) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut t_max = f32::INFINITY;
        let ask = |i: u32, t_max: &mut f32, best: &mut Option<Hit>| {
            if let Some(o) = objects.get(i as usize)
                && let Some(s) = intersect_shape(o.as_ref(), ray, *t_max)
            {
                *t_max = s.t;
                *best = Some(Hit {
                    object: i as usize,
                    surface: s,
                });
            }
        };
        for &i in &self.unbounded {
            ask(i, &mut t_max, &mut best);
        }
        self.walk(ray, &mut t_max, |i, t| {
            ask(i, t, &mut best);
            false
        });
        best
    }

    /// The first object found that blocks `origin + t dir`, `0 < t < t_max`.
    #[must_use]
    pub fn occluded<O: AsRef<Shape>>(&self, objects: &[O], ray: &Ray, t_max: f32) -> Option<usize> {
        let blocks = |i: u32| {
            objects
                .get(i as usize)
                .is_some_and(|o| super::blocks(o.as_ref(), ray, t_max))
        };
        if let Some(&i) = self.unbounded.iter().find(|&&i| blocks(i)) {
            return Some(i as usize);
        }
        let mut found = None;
        let mut t = t_max;
        self.walk(ray, &mut t, |i, _| {
            if blocks(i) {
                found = Some(i as usize);
                true
            } else {
                false
            }
        });
        found
    }

    /// Visits the objects of every leaf whose box the ray enters before
    /// `*t_max` (which `visit` may lower), nearer child first; stops when
    /// `visit` returns true.
    fn walk(&self, ray: &Ray, t_max: &mut f32, mut visit: impl FnMut(u32, &mut f32) -> bool) {
        let Some(root) = self.nodes.first() else {
            return;
        };
        let inv = ray.dir.recip();
        let Some(t_root) = enter(root, ray.origin, inv, *t_max) else {
            return;
        };
        // Nodes still to visit, with where the ray enters their box. A
        // median split halves the objects at each level, so the depth is at
        // most log2(objects) + 1 (18 for 100,000 objects) and the stack
        // holds at most one node per level.
        let mut stack = [(0u32, 0.0f32); 64];
        stack[0] = (0, t_root);
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let (n, t_near) = stack[top];
            // A closer hit found since this node was pushed may rule it out.
            if t_near > *t_max {
                continue;
            }
            let Some(node) = self.nodes.get(n as usize) else {
                continue;
            };
            if node.count > 0 {
                let s = node.start as usize;
                for &i in self.order.get(s..s + node.count as usize).unwrap_or(&[]) {
                    if visit(i, t_max) {
                        return;
                    }
                }
                continue;
            }
            let (l, r) = (node.start, node.start + 1);
            let tl = self
                .nodes
                .get(l as usize)
                .and_then(|c| enter(c, ray.origin, inv, *t_max));
            let tr = self
                .nodes
                .get(r as usize)
                .and_then(|c| enter(c, ray.origin, inv, *t_max));
            // The farther child is pushed first, so the nearer is visited
            // first.
            let mut push = |node: u32, t: f32| {
                if top < stack.len() {
                    stack[top] = (node, t);
                    top += 1;
                }
            };
            match (tl, tr) {
                (Some(a), Some(b)) if a <= b => {
                    push(r, b);
                    push(l, a);
                }
                (Some(a), Some(b)) => {
                    push(l, a);
                    push(r, b);
                }
                (Some(a), None) => push(l, a),
                (None, Some(b)) => push(r, b),
                (None, None) => {}
            }
        }
    }
}

/// Where the ray enters `node`'s box (the slab test), if it does before
/// `t_max`. An axis the ray runs parallel to (a zero direction component)
/// is tested by the origin alone, so no `0 * inf` can turn into NaN.
fn enter(node: &Node, origin: Vec3, inv: Vec3, t_max: f32) -> Option<f32> {
    let (mut t_near, mut t_far) = (0.0f32, t_max);
    for a in 0..3 {
        let (lo, hi, o, d) = (node.min[a], node.max[a], origin[a], inv[a]);
        if d.is_infinite() {
            if o < lo || o > hi {
                return None;
            }
            continue;
        }
        let (t0, t1) = ((lo - o) * d, (hi - o) * d);
        let (a0, a1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        t_near = t_near.max(a0);
        t_far = t_far.min(a1 * (1.0 + 4.0 * f32::EPSILON));
    }
    (t_near <= t_far).then_some(t_near)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry;

    fn spheres(n: usize) -> Vec<Shape> {
        // A deterministic scatter of small spheres, plus a floor.
        let mut s = 12_345u32;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            (s as f32 / u32::MAX as f32) * 2.0 - 1.0
        };
        let mut v: Vec<Shape> = (0..n)
            .map(|_| Shape::Sphere {
                center: Vec3::new(next() * 4.0, next() * 2.0 + 1.0, next() * 4.0),
                radius: 0.05 + 0.1 * next().abs(),
            })
            .collect();
        v.push(Shape::Plane {
            coefficients: [0.0, 1.0, 0.0, 0.0],
        });
        v
    }

    #[test]
    fn the_hierarchy_finds_the_same_hits_as_the_linear_search() {
        let objects = spheres(500);
        let bvh = Bvh::build(&objects);
        let eye = Vec3::new(0.0, 1.5, 7.0);
        let mut hits = 0;
        for j in 0..60 {
            for i in 0..80 {
                let target = Vec3::new(i as f32 / 10.0 - 4.0, j as f32 / 20.0, 0.0);
                let ray = Ray {
                    origin: eye,
                    dir: (target - eye).normalize(),
                };
                let a = geometry::intersect(&objects, &ray);
                let b = bvh.intersect(&objects, &ray);
                assert_eq!(a, b, "ray to {target}");
                hits += usize::from(a.is_some_and(|h| h.object < 500));
                let t = a.map_or(f32::INFINITY, |h| h.surface.t);
                let lin = geometry::occluded(&objects, &ray, t * 0.999);
                let acc = bvh.occluded(&objects, &ray, t * 0.999);
                assert_eq!(lin.is_some(), acc.is_some(), "shadow ray to {target}");
            }
        }
        // The test means something only if many rays hit spheres.
        assert!(hits > 300, "{hits}");
    }

    #[test]
    fn rays_along_an_axis_and_from_inside_a_box_are_not_lost() {
        let objects = spheres(100);
        let bvh = Bvh::build(&objects);
        for o in &objects[..100] {
            let Shape::Sphere { center, .. } = *o else {
                continue;
            };
            for dir in [Vec3::X, Vec3::NEG_Y, Vec3::Z] {
                // From the centre (inside the sphere's box) and from outside
                // along an axis (two direction components are exactly 0).
                for origin in [center, center - dir * 3.0] {
                    let ray = Ray { origin, dir };
                    assert_eq!(
                        geometry::intersect(&objects, &ray).map(|h| h.surface.t),
                        bvh.intersect(&objects, &ray).map(|h| h.surface.t)
                    );
                }
            }
        }
    }
}
