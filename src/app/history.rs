//! The undo history of the edited scene: one part of the app with one job.
//!
//! Every change of the scene, whatever made it, reaches
//! [`History::settle`] once per UI pass with the scene as it was before
//! the pass. A *discrete* change (a key, a button) is an undo step of its
//! own at once; a *continuous* one (a slider or a camera drag) becomes one
//! step when the pointer is released, however many frames the drag took.
//! A scene that is not an edit of the last one (a new lesson step, a
//! worksheet's scene) starts the history again ([`History::reset`]).

use crate::scene::Scene;

/// The most undo steps kept.
pub const MAX_STEPS: usize = 500;

/// Undo and redo stacks, and the drag under way.
#[derive(Default)]
pub struct History {
    undo: Vec<Scene>,
    redo: Vec<Scene>,
    /// The scene before the continuous edit under way.
    pending: Option<Scene>,
    /// The next settle starts the history again.
    reset: bool,
}

impl History {
    /// Starts the history again at the next [`History::settle`]: the scene
    /// that replaced the last one is not an edit of it.
    pub fn reset(&mut self) {
        self.reset = true;
    }

    /// Records `before` as an undo step (loading a file is undoable).
    pub fn record(&mut self, before: Scene) {
        self.undo.push(before);
        self.redo.clear();
        if self.undo.len() > MAX_STEPS {
            self.undo.remove(0);
        }
    }

    /// Takes this pass's change into the history: `before` is the scene at
    /// the start of the pass, `now` the scene at its end. Returns true when
    /// the scene changed (or the history was reset), so that the probe and
    /// the panels are brought up to date.
    pub fn settle(
        &mut self,
        before: Scene,
        now: &Scene,
        discrete: bool,
        pointer_down: bool,
    ) -> bool {
        if std::mem::take(&mut self.reset) {
            self.undo.clear();
            self.redo.clear();
            self.pending = None;
            return true;
        }
        let changed = *now != before;
        if changed {
            if discrete {
                self.commit_pending(now);
                self.record(before);
            } else if self.pending.is_none() {
                self.pending = Some(before);
            }
        }
        if self.pending.is_some() && !pointer_down {
            self.commit_pending(now);
        }
        changed
    }

    /// Ends the continuous edit under way, as one undo step.
    fn commit_pending(&mut self, now: &Scene) {
        if let Some(s) = self.pending.take()
            && s != *now
        {
            self.record(s);
        }
    }

    /// Steps back: `scene` becomes the last recorded scene. False when
    /// there is nothing to undo.
    pub fn undo(&mut self, scene: &mut Scene) -> bool {
        self.commit_pending(scene);
        match self.undo.pop() {
            Some(s) => {
                self.redo.push(std::mem::replace(scene, s));
                true
            }
            None => false,
        }
    }

    /// Steps forward again after an undo. False when there is nothing to redo.
    pub fn redo(&mut self, scene: &mut Scene) -> bool {
        match self.redo.pop() {
            Some(s) => {
                self.undo.push(std::mem::replace(scene, s));
                true
            }
            None => false,
        }
    }

    /// True when Undo has something to do.
    #[must_use]
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty() || self.pending.is_some()
    }

    /// True when Redo has something to do.
    #[must_use]
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// True while a continuous edit is under way.
    #[must_use]
    pub fn dragging(&self) -> bool {
        self.pending.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        match crate::io::parse_scene(crate::io::presets::SCENES[0].2, "default.toml") {
            Ok(l) => l.scene,
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn a_drag_is_one_step_a_key_is_one_step_and_a_reset_forgets() {
        let mut h = History::default();
        let mut s = scene();
        let start = s.clone();
        // A slider drag over three frames, released on the fourth.
        for ks in [0.4, 0.5, 0.6] {
            let before = s.clone();
            s.materials[0].ks = ks;
            assert!(h.settle(before, &s, false, true));
            assert!(h.dragging());
        }
        assert!(
            !h.settle(s.clone(), &s, false, false),
            "released, unchanged"
        );
        assert!(!h.dragging());
        // A key press.
        let before = s.clone();
        s.render.terms.specular = false;
        assert!(h.settle(before, &s, true, false));
        // Two undos go back to the start: the drag was one step.
        assert!(h.undo(&mut s));
        assert!(s.render.terms.specular);
        assert!(h.undo(&mut s));
        assert_eq!(s, start);
        assert!(!h.undo(&mut s), "nothing more to undo");
        assert!(h.redo(&mut s));
        assert_eq!(s.materials[0].ks, 0.6);
        // A new lesson step's scene: the history starts again.
        h.reset();
        assert!(h.settle(start.clone(), &s, true, false));
        assert!(!h.can_undo() && !h.can_redo());
    }
}
