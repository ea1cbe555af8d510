//! In front of a class: the layout plan, grading at the point the student
//! sees, one edit path for keys and undo, the printed sum, and overlay
//! labels that never collide.

use crate::util::presets;
use egui::{Key, Modifiers, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use lightlab::app::{LightLab, Mode, layout};
use lightlab::overlay::{self, OverlayOptions};

fn harness_at(size: Vec2) -> Harness<'static, LightLab> {
    let app = LightLab::new_synchronous(LightLab::default_scene());
    let mut h = Harness::builder()
        .with_size(size)
        .build_ui_state(|ui, app: &mut LightLab| app.ui(ui), app);
    h.run();
    h
}

// The layout plan (src/app/layout.rs).

#[test]
fn a_portrait_space_gets_a_landscape_picture() {
    assert!((layout::image_aspect(Vec2::new(500.0, 700.0)) - 4.0 / 3.0).abs() < 1e-6);
    assert!((layout::image_aspect(Vec2::new(1600.0, 700.0)) - 16.0 / 9.0).abs() < 1e-6);
    assert!((layout::image_aspect(Vec2::new(1500.0, 1000.0)) - 1.5).abs() < 1e-6);
    // 600 x 600: the image is 600 x 450.
    assert!((layout::image_area(Vec2::new(600.0, 600.0)) - 600.0 * 450.0).abs() < 1e-2);
}

#[test]
fn a_narrow_window_puts_the_numbers_under_the_picture() {
    let prefs = layout::PanelPrefs::default();
    let p = layout::plan(Vec2::new(1024.0, 700.0), prefs, false, true);
    assert!(matches!(p.numbers, layout::Numbers::Bottom(_)), "{p:?}");
    let p = layout::plan(Vec2::new(1920.0, 1080.0), prefs, false, true);
    assert!(matches!(p.numbers, layout::Numbers::Right(_)), "{p:?}");
}

#[test]
fn collapsed_panels_take_no_room_and_presenter_mode_starts_without_controls() {
    let prefs = layout::PanelPrefs {
        controls: false,
        computation: false,
        ..layout::PanelPrefs::default()
    };
    let p = layout::plan(Vec2::new(1280.0, 800.0), prefs, false, true);
    assert_eq!(p.controls, None);
    assert_eq!(p.numbers, layout::Numbers::Hidden);
    let p = layout::plan(
        Vec2::new(1280.0, 800.0),
        layout::PanelPrefs::default(),
        true,
        true,
    );
    assert_eq!(p.controls, None);
    assert!(matches!(p.numbers, layout::Numbers::Right(_)));
    // A lesson in presenter mode keeps its text.
    let p = layout::plan(
        Vec2::new(1280.0, 800.0),
        layout::PanelPrefs::default(),
        true,
        false,
    );
    assert!(p.controls.is_some());
}

#[test]
fn the_picture_is_landscape_and_large_at_classroom_sizes() {
    // Window sizes in points at UI scale 1 (Explore) and at the presenter
    // scale (a 1280 x 800 projector is 1024 x 640 points at 1.25).
    for (w, h) in [
        (1280.0, 800.0),
        (1600.0, 1000.0),
        (1920.0, 1080.0),
        (1024.0, 700.0),
    ] {
        let mut hr = harness_at(Vec2::new(w, h));
        let r = hr.state().viewport_rect;
        assert!(
            r.width() > r.height(),
            "{w}x{h}: viewport {r:?} is not landscape"
        );
        let share = r.area() / (w * h);
        assert!(
            share >= 0.35,
            "{w}x{h}: the picture gets {share:.2} of the window"
        );
        // F6 and F7 collapse the panels: the picture grows; again: back.
        hr.key_press(Key::F6);
        hr.run();
        hr.key_press(Key::F7);
        hr.run();
        assert_eq!(hr.state().panels_open(), (false, false));
        assert!(hr.state().viewport_rect.area() > r.area() * 1.3);
        assert!(!hr.state().persisted().panels.controls, "remembered");
        hr.key_press(Key::F6);
        hr.run();
        hr.key_press(Key::F7);
        hr.run();
        assert_eq!(hr.state().viewport_rect, r);
    }
}

#[test]
fn presenter_mode_gives_the_picture_most_of_a_projector() {
    // 1280 x 800 pixels at the presenter scale.
    // (The harness's size is in pixels at scale 1; F5 sets the presenter
    // scale, so the window is then 1024 x 640 points.)
    let mut hr = harness_at(Vec2::new(1280.0, 800.0));
    hr.key_press(Key::F5);
    hr.run();
    hr.run();
    assert!(hr.state().look.presenter);
    let r = hr.state().viewport_rect;
    let share = r.area() / (hr.ctx.content_rect().area());
    assert!(r.width() > r.height());
    assert!(
        share >= 0.6,
        "presenter: the picture gets {share:.2} of the window"
    );
    // The numbers at S are beside it, large.
    let sphere = r.center() + Vec2::new(0.0, -r.height() * 0.1);
    crate::app::click_at(&mut hr, sphere);
    hr.get_by_label_contains("byte");
    assert!(hr.get_all_by_label_contains("N·L =").count() >= 1);
}

#[test]
fn a_click_does_not_move_the_picture() {
    let mut h = harness_at(Vec2::new(1280.0, 800.0));
    let before = h.state().viewport_rect;
    let c = before.center();
    crate::app::click_at(&mut h, c);
    assert!(h.state().inspect.probe.is_some());
    assert_eq!(
        h.state().viewport_rect,
        before,
        "the viewport moved on a click"
    );
    // A lesson's feedback appearing does not move it either.
    h.state_mut().mode = Mode::Lesson;
    h.state_mut().open_lesson(6);
    h.state_mut().go_to_step(1);
    h.run();
    let lesson_rect = h.state().viewport_rect;
    h.state_mut().check_step();
    h.run();
    assert!(h.state().teaching.player.verdict.is_some());
    assert_eq!(h.state().viewport_rect, lesson_rect);
}

// Grading at the point the student sees.

#[test]
fn a_task_is_graded_at_the_value_the_panel_shows_at_every_viewport_shape() {
    // Lesson 8, step 4: "make I (red) at the probe above 1".
    for (size, controls, computation) in [
        (Vec2::new(700.0, 1000.0), true, true),   // a portrait window
        (Vec2::new(1200.0, 900.0), false, true),  // 4:3
        (Vec2::new(1600.0, 900.0), false, false), // 16:9, panels collapsed
    ] {
        let mut h = harness_at(size);
        h.state_mut().look.panels.controls = controls;
        h.state_mut().look.panels.computation = computation;
        h.state_mut().mode = Mode::Lesson;
        let i = h
            .state()
            .teaching
            .player
            .lessons
            .iter()
            .position(|l| l.id == "08-phong-sum")
            .expect("lesson 8");
        h.state_mut().open_lesson(i);
        h.state_mut().go_to_step(3);
        h.run();
        h.run();
        let (fw, fh) = h.state().probe_size();
        let shown = h.state().inspect.probe.clone().expect("the step selects S");
        assert_eq!(shown.size, [fw, fh], "the panel probes the frame on screen");
        let want = lightlab::lesson::path::probe_value(&shown, "probe.color")
            .expect("probe.color")
            .as_f64()
            .expect("a number");
        // (What the "Check my answer" button calls.)
        h.state_mut().check_step();
        h.run();
        let app = h.state();
        let verdict = app.teaching.player.verdict.clone().expect("checked");
        let line = verdict.report.first().expect("one condition");
        assert!(
            line.contains(&format!("now {want:.4}")),
            "{size:?}: graded {line:?}, the panel shows {want:.4}"
        );
        // The whole probe is the same: the grader's and the panel's.
        let lesson = app.teaching.player.lesson().expect("open");
        let step = &lesson.steps[3];
        assert_eq!(
            step.probe_in(&app.doc.scene, (fw, fh)).as_ref(),
            app.inspect.probe.as_ref()
        );
    }
}

#[test]
fn an_orbit_keeps_s_on_the_same_surface_point() {
    let mut h = harness_at(Vec2::new(1280.0, 800.0));
    let r = h.state().viewport_rect;
    crate::app::click_at(&mut h, r.center() + Vec2::new(0.0, -r.height() * 0.1));
    let s0 = h
        .state()
        .inspect
        .probe
        .as_ref()
        .and_then(|p| p.point)
        .expect("on the ball");
    let anchor = h
        .state()
        .inspect
        .selection
        .and_then(|s| s.anchor)
        .expect("anchored");
    assert_eq!(anchor, s0);
    lightlab::app::viewport::orbit(&mut h.state_mut().doc.scene.camera, Vec2::new(40.0, 10.0));
    h.run();
    let s1 = h
        .state()
        .inspect
        .probe
        .as_ref()
        .and_then(|p| p.point)
        .expect("still on the ball");
    let d = glam::Vec3::from(s0).distance(glam::Vec3::from(s1));
    assert!(d < 0.02, "S moved by {d} in the world");
}

// One edit path.

#[test]
fn each_key_toggle_updates_the_panel_and_is_one_undo_step() {
    let mut h = harness_at(Vec2::new(1280.0, 800.0));
    let r = h.state().viewport_rect;
    crate::app::click_at(&mut h, r.center() + Vec2::new(0.0, -r.height() * 0.1));
    let original = h.state().doc.scene.clone();
    let terms = |h: &Harness<'static, LightLab>| {
        h.state()
            .inspect
            .probe
            .as_ref()
            .expect("probe")
            .terms
            .clone()
    };
    assert_eq!(terms(&h), ["ambient", "diffuse", "specular"]);
    let undo = |h: &mut Harness<'static, LightLab>| {
        h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
        h.run();
    };
    h.key_press(Key::Num3);
    h.run();
    assert_eq!(terms(&h), ["ambient", "diffuse"], "the panel follows key 3");
    h.key_press(Key::Num2);
    h.run();
    assert_eq!(terms(&h), ["ambient"]);
    h.key_press(Key::B);
    h.run();
    assert_eq!(
        h.state().inspect.probe.as_ref().map(|p| p.model),
        Some(lightlab::scene::Model::Blinn)
    );
    undo(&mut h);
    assert_eq!(
        h.state().inspect.probe.as_ref().map(|p| p.model),
        Some(lightlab::scene::Model::Phong)
    );
    assert_eq!(terms(&h), ["ambient"], "one Ctrl+Z undoes only B");
    undo(&mut h);
    assert_eq!(terms(&h), ["ambient", "diffuse"], "then key 2");
    undo(&mut h);
    assert_eq!(terms(&h), ["ambient", "diffuse", "specular"], "then key 3");
    assert_eq!(h.state().doc.scene, original);
    // The Undo and Redo buttons agree with the keys.
    h.key_press(Key::Num1);
    h.run();
    h.get_by_label("Undo").click();
    h.run();
    h.run();
    assert_eq!(h.state().doc.scene, original);
    h.get_by_label("Redo").click();
    h.run();
    h.run();
    assert!(!h.state().doc.scene.render.terms.ambient);
    // The picture follows too: the frame on screen is of this scene.
    assert!(
        !h.state()
            .inspect
            .probe
            .as_ref()
            .expect("probe")
            .terms
            .contains(&"ambient")
    );
}

// The printed sum.

fn printed_sum_adds_up(p: &lightlab::probe::Probe, what: &str) {
    use lightlab::app::computation::{printed, sum};
    let s = sum(p);
    for c in 0..3 {
        let parts: f64 = s
            .parts
            .iter()
            .map(|x| printed(x.value[c]).parse::<f64>().expect("a number"))
            .sum();
        let total: f64 = printed(s.total[c]).parse().expect("a number");
        let slack = 5e-5 * (s.parts.len() as f64 + 1.0);
        assert!(
            (parts - total).abs() <= slack + 1e-6 * total.abs(),
            "{what}: channel {c}: the printed terms add to {parts}, the printed sum is {total}"
        );
    }
    for part in &s.parts {
        let term = part.what.split(',').next().unwrap_or_default();
        if ["ambient", "diffuse", "specular"].contains(&term) {
            assert!(p.terms.contains(&term), "{what}: {term} is off but printed");
        }
    }
    if p.terms.is_empty() && p.secondary.is_none() {
        assert!(s.formula.contains("switched off"), "{what}: {}", s.formula);
    }
}

#[test]
fn the_printed_sum_equals_its_value_with_any_subset_of_terms() {
    for (name, path) in presets() {
        let base = crate::util::load(&path);
        for mask in 0..8u8 {
            let mut scene = base.clone();
            scene.render.terms.ambient = mask & 1 != 0;
            scene.render.terms.diffuse = mask & 2 != 0;
            scene.render.terms.specular = mask & 4 != 0;
            for (x, y) in [(160, 200), (320, 240), (400, 300), (250, 380)] {
                let p = lightlab::probe::probe(&scene, 640, 480, x, y);
                if p.hit {
                    printed_sum_adds_up(&p, &format!("{name} terms {mask:03b} at {x},{y}"));
                }
            }
        }
    }
}

// Overlay labels.

#[test]
fn no_two_overlay_labels_overlap_on_any_preset() {
    let opts = [
        OverlayOptions::default(),
        OverlayOptions {
            line_width: 0.012,
            arrow_length: 0.24,
            label_size: 0.063,
            tangents: true,
        },
    ];
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        for (w, h, scale) in [(640u32, 480u32, 1.0f32), (1280, 720, 1.25)] {
            let marks = overlay::light_marks(&scene, w, h, scale);
            let bounds = overlay::Box2::at(glam::Vec2::ZERO, glam::Vec2::new(w as f32, h as f32));
            let mut boxes: Vec<overlay::Box2> = Vec::new();
            for m in &marks {
                assert!(
                    m.caption_box.inside(&bounds),
                    "{name}: {} outside",
                    m.caption
                );
                for b in &boxes {
                    assert!(
                        !b.intersects(&m.caption_box),
                        "{name}: caption {} covers a glyph or caption",
                        m.caption
                    );
                }
                boxes.push(m.glyph_box());
                boxes.push(m.caption_box);
            }
            let obstacles: Vec<overlay::Box2> = marks
                .iter()
                .flat_map(|m| [m.glyph_box(), m.caption_box])
                .collect();
            for opt in &opts {
                for gy in 1..8 {
                    for gx in 1..10 {
                        let (x, y) = (w * gx / 10, h * gy / 8);
                        let p = lightlab::probe::probe(&scene, w, h, x, y);
                        let Some(l) = overlay::layout_probe(w, h, &scene, &p, opt, &obstacles)
                        else {
                            continue;
                        };
                        let at = format!("{name} {w}x{h} at {x},{y}");
                        for (i, a) in l.arrows.iter().enumerate() {
                            assert!(
                                a.label_box.inside(&bounds),
                                "{at}: {} leaves the picture",
                                a.label
                            );
                            for b in &l.arrows[..i] {
                                assert!(
                                    !a.label_box.intersects(&b.label_box),
                                    "{at}: {} covers {}",
                                    a.label,
                                    b.label
                                );
                            }
                            for k in &l.keep_clear {
                                assert!(
                                    !a.label_box.intersects(k),
                                    "{at}: {} covers an arrow head, S or a light glyph",
                                    a.label
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}

// Presets framed for the classroom's screens.

#[test]
fn every_object_of_every_preset_is_in_view_at_4_3_and_16_9() {
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        for (w, h) in [(160u32, 120u32), (192, 108)] {
            let mut seen = vec![false; scene.objects.len()];
            for y in 0..h {
                for x in 0..w {
                    let p = lightlab::probe::probe(&scene, w, h, x, y);
                    if let Some(o) = p.object {
                        seen[o] = true;
                    }
                }
            }
            for (i, s) in seen.iter().enumerate() {
                assert!(*s, "{name} at {w}x{h}: object {i} is out of the picture");
            }
        }
    }
}

// Interactive on every preset: the resolution of a drag.

#[test]
fn a_drag_predicted_slow_never_starts_at_full_resolution() {
    use lightlab::app::viewport::{FRAME_BUDGET_MS, ViewState};
    let mut v = ViewState::default();
    let full = (1000u32, 750u32);
    // A recast of the full frame took 200 ms.
    v.measured(200.0, 750_000.0, true);
    let first = v.interactive_size(full, true, false);
    assert!(first.0 < full.0, "first orbit frame {first:?}");
    let k = f64::from(first.0) / f64::from(full.0);
    assert!(200.0 * k * k <= FRAME_BUDGET_MS * 1.01, "scale {k}");
    // At rest: the full size again.
    assert_eq!(v.interactive_size(full, false, false), full);
}

#[test]
fn a_slider_drag_keeps_its_size_and_a_cheap_reshade_keeps_full_resolution() {
    use lightlab::app::viewport::ViewState;
    let full = (1000u32, 750u32);
    // The scene's edits only re-shade: the first slider frame is full size.
    let mut v = ViewState::default();
    v.measured(200.0, 750_000.0, true);
    assert_eq!(v.interactive_size(full, false, true), full);
    // Its edits trace reflections again: as dear as a recast, so smaller,
    // and the size stays while the slider moves.
    let mut v = ViewState {
        edits_recast: true,
        ..ViewState::default()
    };
    v.measured(200.0, 750_000.0, true);
    let first = v.interactive_size(full, false, true);
    assert!(first.0 < full.0);
    for _ in 0..5 {
        v.measured(3.0, f64::from(first.0 * first.1), false);
        assert_eq!(v.interactive_size(full, false, true), first);
    }
}

#[test]
fn an_orbit_dominated_by_a_fixed_cost_still_climbs_to_what_the_budget_allows() {
    use lightlab::app::viewport::{FRAME_BUDGET_MS, SCALES, ViewState};
    // ms = 10 + 2e-5 * pixels: the smallest size costs almost as much as a
    // larger one, which a per-pixel prediction alone would never try.
    let cost = |w: u32, h: u32| 10.0 + 2e-5 * f64::from(w) * f64::from(h);
    let full = (1000u32, 750u32);
    let mut v = ViewState::default();
    v.measured(cost(1000, 750), 750_000.0, true);
    let mut size = v.interactive_size(full, true, false);
    for _ in 0..30 {
        v.measured(cost(size.0, size.1), f64::from(size.0 * size.1), true);
        size = v.interactive_size(full, true, false);
    }
    let t = cost(size.0, size.1);
    assert!(t <= FRAME_BUDGET_MS, "settled at {size:?}: {t} ms");
    // And the next step up would not fit.
    let k = f64::from(size.0) / f64::from(full.0);
    if let Some(up) = SCALES
        .iter()
        .copied()
        .filter(|&s| s > k + 1e-3)
        .reduce(f64::min)
    {
        let t_up = 10.0 + 2e-5 * 750_000.0 * up * up;
        assert!(
            t_up > FRAME_BUDGET_MS * 0.85,
            "could have used scale {up} ({t_up} ms)"
        );
    }
}

// The smaller classroom items.

#[test]
fn a_new_point_light_is_in_view_and_its_bulb_can_be_grabbed() {
    // Tall enough that the Lights panel's buttons are in view.
    let mut h = harness_at(Vec2::new(1280.0, 1600.0));
    let n = h.state().doc.scene.lights.len();
    h.get_by_label("+ point").click();
    h.run();
    let app = h.state();
    assert_eq!(app.doc.scene.lights.len(), n + 1);
    let lightlab::scene::LightKind::Point { position, .. } = app.doc.scene.lights[n].kind else {
        panic!("a point light");
    };
    let (w, hh) = app.probe_size();
    assert!(
        lightlab::probe::pixel_of(&app.doc.scene, w, hh, position).is_some(),
        "the new bulb is in the picture"
    );
    let marks = overlay::light_marks(&app.doc.scene, w, hh, 1.0);
    assert!(marks.iter().any(|m| m.index == n && !m.off_screen));
}

#[test]
fn the_material_panel_follows_the_clicked_object() {
    let mut h = harness_at(Vec2::new(1280.0, 800.0));
    let r = h.state().viewport_rect;
    // The floor, near the bottom of the picture.
    crate::app::click_at(
        &mut h,
        r.center_bottom() + Vec2::new(0.0, -r.height() * 0.05),
    );
    let app = h.state();
    let name = app
        .inspect
        .probe
        .as_ref()
        .and_then(|p| p.material.clone())
        .expect("a hit");
    assert_eq!(app.doc.scene.materials[app.inspect.material].name, name);
    assert_eq!(name, "floor");
    crate::app::click_at(&mut h, r.center() + Vec2::new(0.0, -r.height() * 0.1));
    let app = h.state();
    assert_eq!(app.doc.scene.materials[app.inspect.material].name, "red");
}

#[test]
fn the_azimuth_slider_stays_where_it_is_put_at_minus_180() {
    let mut h = harness_at(Vec2::new(1280.0, 1400.0));
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "Light 1 azimuth °")
        .set_value_accesskit(-180.0);
    h.run();
    h.run();
    let node = h.get_by_role_and_label(egui::accesskit::Role::Slider, "Light 1 azimuth °");
    let v = node.accesskit_node().numeric_value().expect("a value");
    assert!((v + 180.0).abs() < 1e-3, "the slider shows {v}");
}

#[test]
fn the_status_bar_says_when_a_frame_cast_no_rays() {
    let mut h = harness_at(Vec2::new(1280.0, 800.0));
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "ks")
        .set_value_accesskit(0.6);
    h.run();
    h.run();
    h.get_by_label_contains("re-shaded from the cached hits: no rays cast");
    // A notice fades instead of describing a state long gone: it is news.
    h.state_mut().notice = "saved x.toml".into();
    h.run();
    h.get_by_label_contains("saved x.toml");
}

#[test]
fn open_probe_selects_exactly_the_pixel_given() {
    // As `lightlab open FILE --probe 280,230` asks it, before the first frame.
    let mut app = LightLab::new_synchronous(LightLab::default_scene());
    app.pending_probe = Some((280, 230));
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut LightLab| app.ui(ui), app);
    h.run();
    h.run();
    let p = h.state().inspect.probe.clone().expect("selected");
    assert_eq!(p.pixel, [280, 230]);
    assert_eq!(
        p.size[0],
        h.state().viewport_px.0,
        "a pixel of the settled frame"
    );
}

#[test]
fn png_export_at_a_chosen_size_scales_the_picture_and_keeps_s() {
    let path = crate::util::temp_path("export-size", "png");
    let mut h = harness_at(Vec2::new(1280.0, 800.0));
    let r = h.state().viewport_rect;
    crate::app::click_at(&mut h, r.center() + Vec2::new(0.0, -r.height() * 0.1));
    h.state_mut().export_size = lightlab::app::ExportSize::FullHd;
    h.state_mut().export_png(&path);
    assert!(h.state().doc.error.is_none(), "{:?}", h.state().doc.error);
    let img = image::open(&path).expect("a PNG").to_rgba8();
    assert_eq!((img.width(), img.height()), (1920, 1080));
    let text = lightlab::io::png_scene::read(&path)
        .expect("read")
        .expect("scene");
    assert!(lightlab::io::parse_scene(&text, "embedded").is_ok());
    let _ = std::fs::remove_file(path);
}

#[test]
fn compare_lists_what_b_changes() {
    let mut h = harness_at(Vec2::new(1280.0, 800.0));
    h.key_press(Key::C);
    h.run();
    let a = h.state().doc.scene.clone();
    let c = h.state_mut().windows.compare.as_mut().expect("open");
    c.scene.materials[0].ks = 0.8;
    let lines = c.differences(&a, 12);
    assert!(lines.iter().any(|l| l.contains("ks = 0.8")), "{lines:?}");
}

#[test]
fn task_feedback_speaks_the_lectures_words() {
    for lesson in lightlab::io::lesson::builtin_lessons().expect("lessons") {
        for (i, step) in lesson.steps.iter().enumerate() {
            if step.task.is_none() {
                continue;
            }
            let v = step.check(&step.scene).expect("checkable");
            for line in &v.report {
                for internal in ["probe.", "lights[", "render.terms", "materials.", "_dot_"] {
                    assert!(
                        !line.contains(internal),
                        "{} step {}: {line:?} shows the internal name {internal}",
                        lesson.id,
                        i + 1
                    );
                }
            }
        }
    }
}

#[test]
fn the_probe_text_says_each_step_once_and_numbers_its_sections_once() {
    let scene = crate::util::preset("default");
    let p = lightlab::probe::probe(&scene, 640, 480, 320, 200);
    let text = p.explain();
    assert_eq!(text.matches("N = (S - C)/r").count(), 1, "{text}");
    let headers: Vec<&str> = text
        .lines()
        .filter(|l| l.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .map(|l| l.split(' ').next().unwrap_or_default())
        .collect();
    let mut unique = headers.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), headers.len(), "sections {headers:?}");
    // With the specular term off, no clamp is printed as if it were used.
    let mut off = scene.clone();
    off.render.terms.specular = false;
    let text = lightlab::probe::probe(&off, 640, 480, 320, 200).explain();
    assert!(!text.contains("clamped"), "{text}");
    assert!(
        text.contains("the specular term is off: not used"),
        "{text}"
    );
    assert!(!text.contains("specular = ks"), "{text}");
}

#[test]
fn accuracy_samples_are_all_computed_by_one_path() {
    // 1 spp is the supersampling code with one sample, like 4, 16 and 64
    // spp: the time column compares sample counts, not two renderers.
    let scene = crate::util::preset("default");
    let mut r = lightlab::render::Renderer::new(0);
    let one = lightlab::accuracy::render_setting(
        &scene,
        64,
        48,
        &lightlab::accuracy::Setting::Samples(1),
        &mut r,
    );
    let (direct, _) = lightlab::render::supersample::render_linear(&scene, 64, 48, 1);
    assert_eq!(one, direct);
}

#[test]
fn lesson_italics_are_shown_as_italics_not_as_stars() {
    let mut h = harness_at(Vec2::new(1280.0, 1000.0));
    let lessons = h.state().teaching.player.lessons.clone();
    let (li, si) = lessons
        .iter()
        .enumerate()
        .find_map(|(li, l)| {
            l.steps
                .iter()
                .position(|s| s.text.contains("*local*"))
                .map(|si| (li, si))
        })
        .expect("a step with *local*");
    h.state_mut().mode = Mode::Lesson;
    h.state_mut().open_lesson(li);
    h.state_mut().go_to_step(si);
    h.run();
    assert!(
        h.query_by_label_contains("*local*").is_none(),
        "stars shown"
    );
    h.get_by_label_contains("local");
}

#[test]
fn no_mode_makes_the_top_bar_longer_than_explore() {
    // At 1024 x 700 the app's bar is one row in Explore (the classroom
    // screenshots); each mode renames the left panel's toggle and must not
    // push Help further along (or onto a second row) than Explore does.
    use lightlab::app::Mode;
    for presenter in [false, true] {
        let mut end = None;
        for mode in [Mode::Explore, Mode::Lesson, Mode::Quiz, Mode::Worksheet] {
            let mut h = harness_at(Vec2::new(1024.0, 700.0));
            h.state_mut().mode = mode;
            h.state_mut().look.presenter = presenter;
            h.run();
            h.run();
            let help = h.get_by_label("Help").rect();
            let at = (help.max.y.round() as i32, help.max.x.round() as i32);
            let explore = *end.get_or_insert(at);
            assert!(
                at <= explore,
                "{mode:?} (presenter {presenter}): Help ends at {at:?}, in Explore at {explore:?}"
            );
        }
    }
}
