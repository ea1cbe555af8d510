//! The robustness suite (issue 4): hard cases stay numerically stable, and
//! bad input never hurts.
//!
//! Every hard case of the issue is a named test here, with assertions that
//! can fail. Run the whole suite with
//!
//! ```text
//! cargo test --test main robust
//! ```
//!
//! and the heavier, opt-in runs with
//!
//! ```text
//! PROPTEST_CASES=5000 cargo test --release --test main robust
//! LIGHTLAB_FUZZ_ITER=100000 cargo test --release --test main robust -- --ignored
//! ```
//!
//! * [`sphere`]: ray-sphere at extreme ratios, tangent rays, a camera inside.
//! * [`plane`]: parallel rays (and a `-0.0` denominator), grazing hits far
//!   away, a camera on the plane.
//! * [`lights`]: lights at, on, inside and behind surfaces, huge exponents,
//!   Blinn's undefined H, hand values of the power, degenerate vectors.
//! * [`secondary`]: rays leaving a surface never re-hit it, at any scale; the
//!   whole scene scaled from 1e-6 to 1e6 renders the same image.
//! * [`output`]: sums far above 1, limits of the validation, the display
//!   encoders, the non-finite counter.
//! * [`reference`]: an independent `f64` implementation of docs/scene-format.md sections 2
//!   and 3, compared with the probe over random scenes and random vectors.
//! * [`bad_input`]: arbitrary and mutated scene text never panics; every
//!   number of every preset replaced by a hostile value gives a located
//!   error or a finite image.
//! * [`warnings`]: scenes that render but that a teacher should look at.
//! * [`files`]: every file a student can be sent is read safely (issue 28):
//!   devices, pipes, directories, oversized files, damaged and hostile PNGs,
//!   OBJ oddities, symbolic link cycles, outputs that cannot be written.
//! * [`limits`]: small inputs that ask for large work (issue 28): the ray
//!   budget, the light cache, the BVH over many objects, the implicit root
//!   finder's bound, the command line's counts.
//! * [`loader`]: the loader's values (issue 28): lists of exactly their
//!   length, numbers too small for `f32`, formulas with escapes, constant
//!   or too long, lesson conditions of the wrong kind, and the work limits
//!   of `src/scene/limits.rs` (triangles, objects, lights).
//!
//! Property tests write their failing cases next to their source file
//! (`tests/robust/<module>.proptest-regressions`), where they are replayed
//! first on every run; those files are committed.

mod bad_input;
#[cfg(unix)]
mod files;
mod lights;
mod limits;
mod loader;
mod output;
mod plane;
mod reference;
mod secondary;
mod sphere;
mod strategies;
mod warnings;
