//! Where the panels go, so that the picture leads.
//!
//! The window is shared by the controls (left), the computation at S
//! (right, or under the picture when the window is narrow) and the
//! viewport. [`plan`] decides the panels' sizes once per UI pass from the
//! window's size alone, never from what the panels happen to contain: a
//! click that fills the computation panel, or feedback that appears under a
//! task, must not move the picture under the pointer. It chooses, between
//! "numbers beside the picture" and "numbers under it", the placement in
//! which the picture is largest, and gives the picture a landscape shape
//! ([`image_aspect`]).
//!
//! Each side panel can be collapsed and restored (a key and a button, see
//! [`PanelPrefs`]); the choice is remembered between runs, separately for
//! Explore and Presenter mode.

use egui::Vec2;

/// Which panels are open, remembered between runs. Every field defaults
/// to the usual layout (serde fills in what older saved state lacks).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct PanelPrefs {
    /// Explore, lesson and quiz mode: the controls on the left.
    pub controls: bool,
    /// Explore, lesson and quiz mode: the computation at S.
    pub computation: bool,
    /// Presenter mode: the controls (hidden at first).
    pub presenter_controls: bool,
    /// Presenter mode: the large numbers at S beside the picture.
    pub presenter_numbers: bool,
    /// Presenter mode in a lesson or a quiz: the lesson (or quiz) panel on
    /// the left (shown at first: the step's text is the lesson).
    pub presenter_lesson: bool,
}

impl Default for PanelPrefs {
    fn default() -> Self {
        Self {
            controls: true,
            computation: true,
            presenter_controls: false,
            presenter_numbers: true,
            presenter_lesson: true,
        }
    }
}

impl PanelPrefs {
    /// The two switches that apply in a mode: the left panel's and the
    /// numbers' (`explore`: Explore mode; a lesson or a quiz otherwise).
    pub fn switches(&mut self, presenter: bool, explore: bool) -> (&mut bool, &mut bool) {
        match (presenter, explore) {
            (true, true) => (&mut self.presenter_controls, &mut self.presenter_numbers),
            (true, false) => (&mut self.presenter_lesson, &mut self.presenter_numbers),
            (false, _) => (&mut self.controls, &mut self.computation),
        }
    }

    /// Whether the left panel and the numbers are open in that mode.
    #[must_use]
    pub fn open(mut self, presenter: bool, explore: bool) -> (bool, bool) {
        let (l, r) = self.switches(presenter, explore);
        (*l, *r)
    }
}

/// Where the numbers at S are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Numbers {
    /// Not drawn (collapsed).
    Hidden,
    /// A panel of this width on the right.
    Right(f32),
    /// A panel of this height under the picture.
    Bottom(f32),
}

/// The panels' sizes for one UI pass, in points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// The controls' width, or `None` when collapsed.
    pub controls: Option<f32>,
    /// The computation (Explore) or large numbers (Presenter).
    pub numbers: Numbers,
}

/// The height the top bar, the status bar and the viewport's own tool row
/// take together (points), as [`plan`] reckons with it.
pub const CHROME_HEIGHT: f32 = 96.0;

/// The same in presenter mode (one short top bar, no tool row).
pub const PRESENTER_CHROME_HEIGHT: f32 = 60.0;

/// The image's aspect ratio in a space of `space`: the space's own shape
/// when it is landscape, between 4:3 and 16:9; a space taller than 4:3
/// gets 4:3 (a landscape picture with bars, never a portrait one).
#[must_use]
pub fn image_aspect(space: Vec2) -> f32 {
    let a = space.x / space.y.max(1.0);
    if a.is_finite() {
        a.clamp(4.0 / 3.0, 16.0 / 9.0)
    } else {
        4.0 / 3.0
    }
}

/// The area of the largest image of [`image_aspect`] that fits in `space`.
#[must_use]
pub fn image_area(space: Vec2) -> f32 {
    if space.x <= 0.0 || space.y <= 0.0 {
        return 0.0;
    }
    let a = image_aspect(space);
    let (w, h) = if space.x / space.y > a {
        (space.y * a, space.y)
    } else {
        (space.x, space.x / a)
    };
    w * h
}

/// The panels' sizes for a window of `window` points.
///
/// Explore (`explore`; a lesson or a quiz otherwise): controls about a
/// fifth of the width (230 to 310 points), the computation beside the
/// picture (270 to 380 points) or, when that gives the picture more room,
/// under it (28 % of the height, 160 to 280 points, in two columns). Presenter: the
/// controls collapsed unless asked for (a lesson's panel shown unless
/// collapsed), the large numbers in a column of 240 to 340 points.
#[must_use]
pub fn plan(window: Vec2, prefs: PanelPrefs, presenter: bool, explore: bool) -> Plan {
    let (show_controls, show_numbers) = prefs.open(presenter, explore);
    let controls = show_controls.then(|| (window.x * 0.19).clamp(230.0, 310.0));
    let left = controls.unwrap_or(0.0);
    let chrome = if presenter {
        PRESENTER_CHROME_HEIGHT
    } else {
        CHROME_HEIGHT
    };
    let body = Vec2::new((window.x - left).max(1.0), (window.y - chrome).max(1.0));
    let numbers = if !show_numbers {
        Numbers::Hidden
    } else if presenter {
        Numbers::Right((window.x * 0.26).clamp(240.0, 340.0))
    } else {
        let right = (window.x * 0.24).clamp(270.0, 380.0);
        let bottom = (window.y * 0.28).clamp(160.0, 280.0);
        let beside = image_area(Vec2::new(body.x - right, body.y));
        let under = image_area(Vec2::new(body.x, body.y - bottom));
        if under > beside * 1.05 {
            Numbers::Bottom(bottom)
        } else {
            Numbers::Right(right)
        }
    };
    Plan { controls, numbers }
}
