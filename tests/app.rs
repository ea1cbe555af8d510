//! The app, driven like a user would (egui_kittest: no GPU, no display).

use egui::{Event, Key, Modifiers, PointerButton, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use lightlab::app::LightLab;

fn harness() -> Harness<'static, LightLab> {
    let app = LightLab::new_synchronous(LightLab::default_scene());
    let mut h = Harness::builder()
        .with_size(Vec2::new(1400.0, 900.0))
        .build_ui_state(|ui, app: &mut LightLab| app.ui(ui), app);
    h.run();
    h
}

pub fn click_at(h: &mut Harness<'static, LightLab>, pos: Pos2) {
    h.event(Event::PointerMoved(pos));
    for pressed in [true, false] {
        h.event(Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
    }
    h.run();
}

/// The names of the passes that ran for `frame`.
fn passes_run(frame: &lightlab::render::Frame) -> Vec<&str> {
    frame
        .stats
        .passes
        .iter()
        .filter(|p| p.ran)
        .map(|p| p.name.as_str())
        .collect()
}

/// A point on the sphere of the default scene: the sphere is in the middle
/// of the image, a little above the centre.
fn sphere_pos(h: &Harness<'static, LightLab>) -> Pos2 {
    let r = h.state().viewport_rect;
    Pos2::new(
        r.center().x - r.width() * 0.05,
        r.center().y - r.height() * 0.12,
    )
}

#[test]
fn moving_the_ks_slider_changes_the_material_and_the_pixels() {
    let mut h = harness();
    let before = h.state().frame().expect("a first frame").rgba.clone();
    let spec_before = h.state().stats().expect("stats").terms.specular;
    assert!(spec_before > 0, "the default scene has a highlight");
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "ks")
        .set_value_accesskit(0.0);
    h.run();
    let app = h.state();
    assert_eq!(app.doc.scene.materials[0].ks, 0.0);
    let frame = app.frame().expect("a frame");
    assert_ne!(frame.rgba, before, "the image must change when ks changes");
    assert!(frame.stats.terms.specular < spec_before);
    // Only the shade pass reran: a material edit casts no new rays.
    assert_eq!(passes_run(frame), ["shade"]);
}

#[test]
fn clicking_the_sphere_selects_s_and_shows_the_probe_numbers() {
    let mut h = harness();
    let pos = sphere_pos(&h);
    click_at(&mut h, pos);
    let app = h.state();
    let p = app.inspect.probe.clone().expect("a probe after clicking");
    assert!(p.hit);
    assert_eq!(p.kind, Some("sphere"));
    // The same numbers as `lightlab probe` for that pixel of the frame.
    let f = app.frame().expect("frame");
    let direct = lightlab::probe::probe(&app.doc.scene, f.width, f.height, p.pixel[0], p.pixel[1]);
    assert_eq!(p, direct);
    assert_eq!(p.display, f.pixel(p.pixel[0], p.pixel[1]));
    let shown = format!("display = round(255 * clamp(I, 0, 1)) = {:?}", p.display);
    h.get_by_label_contains(&shown);
    h.get_by_label_contains("R_vec = 2(N.L)N - L");
    // Clicking the background clears the selection.
    let r = h.state().viewport_rect;
    click_at(&mut h, Pos2::new(r.min.x + 5.0, r.min.y + 5.0));
    assert!(h.state().inspect.probe.is_none());
}

#[test]
fn adding_and_removing_a_light() {
    let mut h = harness();
    let n = h.state().doc.scene.lights.len();
    h.get_by_label("+ point").click();
    h.run();
    assert_eq!(h.state().doc.scene.lights.len(), n + 1);
    assert!(matches!(
        h.state().doc.scene.lights[n].kind,
        lightlab::scene::LightKind::Point { .. }
    ));
    // The new light is at the bottom of the (scrolling) controls panel.
    let remove = format!("Remove light {n}");
    h.get_by_label(&remove).scroll_to_me();
    h.run();
    h.get_by_label(&remove).click();
    h.run();
    assert_eq!(h.state().doc.scene.lights.len(), n);
}

#[test]
fn toggling_the_specular_term_removes_all_specular_work() {
    let mut h = harness();
    h.get_by_label("specular").click();
    h.run();
    let app = h.state();
    assert!(!app.doc.scene.render.terms.specular);
    assert_eq!(app.stats().expect("stats").terms.specular, 0);
}

#[test]
fn a_broken_scene_shows_its_error_and_keeps_the_old_scene() {
    let mut h = harness();
    let path = std::env::temp_dir().join(format!("lightlab-broken-{}.toml", std::process::id()));
    let text = lightlab::io::presets::DEFAULT_SCENE.replace("ka = 0.1", "ka = 1.4");
    std::fs::write(&path, &text).expect("write temp file");
    let before = h.state().doc.scene.clone();
    h.state_mut().path_input = path.display().to_string();
    h.run();
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Open").click();
    h.run();
    let app = h.state();
    assert_eq!(app.doc.scene, before, "the old scene is kept");
    let err = app.doc.error.clone().expect("an error is shown");
    let line = text_line(&path, "ka = 1.4");
    assert!(
        err.contains(&format!(":{line}:6: error: ka = 1.4 is out of range")),
        "{err}"
    );
    h.get_by_label_contains("ka = 1.4 is out of range");
    let _ = std::fs::remove_file(path);
}

#[test]
fn undo_restores_a_value_and_redo_reapplies_it() {
    let mut h = harness();
    let ks = h.state().doc.scene.materials[0].ks;
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "ks")
        .set_value_accesskit(0.9);
    h.run();
    assert_eq!(h.state().doc.scene.materials[0].ks, 0.9);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(h.state().doc.scene.materials[0].ks, ks);
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run();
    assert_eq!(h.state().doc.scene.materials[0].ks, 0.9);
}

#[test]
fn every_slider_and_checkbox_has_a_unique_label() {
    let h = harness();
    let mut seen = std::collections::HashSet::new();
    for role in [
        egui::accesskit::Role::Slider,
        egui::accesskit::Role::CheckBox,
    ] {
        for node in h.get_all_by_role(role) {
            let label = node.accesskit_node().label().unwrap_or_default();
            assert!(!label.is_empty(), "a {role:?} without a label");
            assert!(seen.insert(label.clone()), "duplicate label {label:?}");
        }
    }
    assert!(seen.contains("ks") && seen.contains("n") && seen.contains("Light 2 intensity"));
}

/// The 1-based line of `needle` in the file at `path`.
fn text_line(path: &std::path::Path, needle: &str) -> usize {
    let text = std::fs::read_to_string(path).expect("read back");
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle present")
        + 1
}

#[test]
fn a_student_completes_a_lesson_task_in_the_ui() {
    let mut h = harness();
    // Lesson 7, step 2: "make the highlight disappear without touching the light".
    let i = h
        .state()
        .teaching
        .player
        .lessons
        .iter()
        .position(|l| l.id == "07-specular-reflection")
        .expect("lesson 7 is built in");
    h.state_mut().mode = lightlab::app::Mode::Lesson;
    h.state_mut().open_lesson(i);
    h.run();
    h.key_press(Key::PageDown);
    h.run();
    assert_eq!(
        h.state().progress().step,
        1,
        "PageDown goes to the next step"
    );
    // Think first: until a number is committed the numbers at S are hidden
    // and the controls (and the check) are locked.
    h.get_by_label_contains("Think first: the specular term ks·Is·max(0, R·V)^n of light 1");
    h.get_by_label_contains("The numbers at S appear once");
    assert!(h.query_by_label_contains("R_vec = 2(N.L)N - L").is_none());
    let ks = h.get_by_role_and_label(egui::accesskit::Role::Slider, "ks");
    assert!(ks.accesskit_node().is_disabled(), "ks is locked");
    assert!(
        h.get_by_label("Check my answer")
            .accesskit_node()
            .is_disabled()
    );
    // The scene's keys are off too: 3 does not switch the specular term.
    h.key_press(Key::Num3);
    h.run();
    assert!(
        h.state().doc.scene.render.terms.specular,
        "3 is ignored while waiting"
    );
    // Something that is not a number is not committed.
    h.get_by_label("My prediction:").focus();
    h.run();
    h.get_by_label("My prediction:").type_text("about a half");
    h.run();
    h.get_by_label("Commit").click();
    h.run();
    h.get_by_label_contains("'about a half' is not a number");
    assert!(h.state().awaits_prediction());
    // A wrong number: committed, and the tool says by how much it is off.
    h.state_mut().teaching.player.guess = "0,05".into();
    h.get_by_label("Commit").click();
    h.run();
    let c = h
        .state()
        .teaching
        .player
        .prediction
        .clone()
        .expect("committed");
    assert_eq!(c.guess, 0.05);
    assert!(!c.right(), "{c:?}");
    h.get_by_label_contains("You predicted 0.05; Light Lab computes");
    h.get_by_label_contains("off by");
    // Now the numbers and the controls are there.
    h.get_by_label_contains("R_vec = 2(N.L)N - L");
    let ks = h.get_by_role_and_label(egui::accesskit::Role::Slider, "ks");
    assert!(!ks.accesskit_node().is_disabled());
    // A wrong try first: a hint appears.
    h.get_by_label("Check my answer").click();
    h.run();
    assert_eq!(h.state().progress().tries, 1);
    h.get_by_label_contains("Hint 1:");
    // Now do it: ks to 0 with the slider.
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "ks")
        .set_value_accesskit(0.0);
    h.run();
    h.get_by_label("Check my answer").click();
    h.run();
    assert!(h.state().progress().done.contains(&1));
    h.get_by_label_contains("Well done");
}

#[test]
fn a_student_answers_a_quiz_question_in_the_ui() {
    let mut h = harness();
    h.get_by_label("Quiz").click();
    h.run();
    h.get_by_label("Start quiz").click();
    h.run();
    let q = h.state().teaching.quiz.questions[0].clone();
    let lightlab::lesson::quiz::Answer::Choice(right) = q.answer else {
        panic!("seed 1 starts with a struct question");
    };
    h.get_by_label(&q.choices[right]).click();
    h.run();
    h.get_by_label("Submit").click();
    h.run();
    assert_eq!(h.state().teaching.quiz.score(), 1);
    h.get_by_label_contains("right: the answer is");
    h.get_by_label("Next question").click();
    h.run();
    assert_eq!(h.state().teaching.quiz.index, 1);
}

#[test]
fn the_file_dialog_opens_a_scene_from_a_folder() {
    let dir = std::env::temp_dir().join(format!("lightlab-dialog-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("sub")).expect("mkdir");
    let text = lightlab::io::presets::DEFAULT_SCENE.replace("ks = 0.3", "ks = 0.55");
    std::fs::write(dir.join("sub/picked.toml"), text).expect("write");
    let mut h = harness();
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Open…").click();
    h.run();
    h.state_mut()
        .windows
        .file_dialog
        .as_mut()
        .expect("dialog open")
        .dir = dir.clone();
    h.run();
    h.get_by_label("[folder] sub").click();
    h.run();
    h.get_by_label("picked.toml").click();
    h.run();
    h.get_by_label("Open file").click();
    h.run();
    assert!(h.state().windows.file_dialog.is_none());
    assert_eq!(h.state().doc.scene.materials[0].ks, 0.55);
    // Save through the dialog, then the file loads again.
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Save…").click();
    h.run();
    h.state_mut()
        .windows
        .file_dialog
        .as_mut()
        .expect("dialog")
        .name = "saved.toml".into();
    h.run();
    h.get_by_label("Save file").click();
    h.run();
    let saved = h.state().doc.scene_path.clone().expect("saved path");
    let back = lightlab::io::load_scene(&saved)
        .expect("saved file loads")
        .scene;
    assert_eq!(back, h.state().doc.scene);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_predict_question_hides_the_highlight_and_reveals_it_after_the_click() {
    let mut h = harness();
    h.get_by_label("Quiz").click();
    h.run();
    // Seed 1 cycles the kinds; the sixth question is a predict question.
    h.get_by_label("Start quiz").click();
    h.run();
    let before = h.state().doc.scene.clone();
    let i = h
        .state()
        .teaching
        .quiz
        .questions
        .iter()
        .position(|q| q.kind == lightlab::lesson::quiz::Kind::Predict)
        .expect("a predict question");
    h.state_mut().teaching.quiz.index = i;
    h.run();
    assert!(
        !h.state().doc.scene.render.terms.specular,
        "the highlight is hidden"
    );
    // The question's scene is lent, not an edit: Undo cannot swap the
    // student's own scene in under the question.
    h.run();
    assert!(
        h.get_by_label("Undo").accesskit_node().is_disabled(),
        "nothing to undo"
    );
    let lightlab::lesson::quiz::Answer::Point { point, .. } =
        h.state().teaching.quiz.questions[i].answer
    else {
        panic!("point answer");
    };
    // Before the answer, the computation panel shows no numbers at S.
    let centre = h.state().viewport_rect.center();
    click_at(&mut h, centre);
    assert!(
        h.query_by_label_contains("cos θ").is_none() && h.query_by_label_contains("R·V").is_none(),
        "no cos phi readout before the answer"
    );
    // Nor the arrows: the picture on screen is the frame's own pixels.
    {
        let app = h.state();
        let f = app.frame().expect("a frame");
        assert!(
            app.inspect.probe.as_ref().is_some_and(|p| p.hit),
            "a point on the ball"
        );
        assert!(
            app.viewport_pixels().as_deref() == Some(&f.rgba[..]),
            "no arrows over the picture before the answer"
        );
    }
    // Click the right point: the 3-D peak, wherever this viewport shows it.
    let r = h.state().viewport_rect;
    let (fw, fh) = h.state().probe_size();
    let (x, y) = lightlab::probe::pixel_of(&h.state().doc.scene, fw, fh, glam::Vec3::from(point))
        .expect("the peak is in view");
    click_at(
        &mut h,
        egui::Pos2::new(
            r.min.x + (x as f32 + 0.5) / fw as f32 * r.width(),
            r.min.y + (y as f32 + 0.5) / fh as f32 * r.height(),
        ),
    );
    h.get_by_label("Submit").click();
    h.run();
    assert!(h.state().doc.scene.render.terms.specular, "revealed");
    h.run();
    {
        let app = h.state();
        let f = app.frame().expect("a frame");
        assert!(
            app.viewport_pixels().as_deref() != Some(&f.rgba[..]),
            "after the answer the vectors at the peak are drawn"
        );
    }
    assert_eq!(h.state().teaching.quiz.score(), 1);
    // Leaving the question gives the viewport its scene back.
    h.get_by_label("Next question").click();
    h.run();
    h.state_mut().teaching.quiz.index = h.state().teaching.quiz.questions.len();
    h.run();
    assert_eq!(h.state().doc.scene, before);
}

#[test]
fn every_lesson_step_and_quiz_kind_renders_with_the_app_fonts() {
    // kittest fails on a glyph the fonts lack: show every step of every
    // lesson and one question of every kind.
    let mut h = harness();
    h.state_mut().mode = lightlab::app::Mode::Lesson;
    let n = h.state().teaching.player.lessons.len();
    for i in 0..n {
        h.state_mut().open_lesson(i);
        let steps = h.state().teaching.player.lessons[i].steps.len();
        for s in 0..steps {
            h.state_mut().go_to_step(s);
            h.run();
        }
    }
    h.state_mut().mode = lightlab::app::Mode::Quiz;
    h.state_mut().teaching.quiz.count = 12;
    h.state_mut().teaching.quiz.start();
    for k in 0..12 {
        h.state_mut().teaching.quiz.index = k;
        h.run();
    }
}

#[test]
fn the_surfaces_panel_switches_shading_and_retessellates() {
    let scene = crate::util::preset("mesh-coarse");
    let app = LightLab::new_synchronous(scene);
    let mut h = Harness::builder()
        .with_size(Vec2::new(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut LightLab| app.ui(ui), app);
    h.run();
    assert_eq!(
        h.state().doc.scene.render.shading,
        lightlab::scene::ShadingMode::Gouraud
    );
    let gouraud = h.state().frame().expect("a frame").rgba.clone();
    // Phong shading: the highlight comes back, the picture changes.
    h.get_by_label("phong").click();
    h.run();
    assert_eq!(
        h.state().doc.scene.render.shading,
        lightlab::scene::ShadingMode::Phong
    );
    let phong = h.state().frame().expect("a frame").rgba.clone();
    assert!(phong != gouraud, "switching to Phong must change the image");
    // More slices: the mesh is rebuilt with more triangles.
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "mesh ball slices")
        .set_value_accesskit(48.0);
    h.run();
    let lightlab::scene::Shape::Mesh(m) = &h.state().doc.scene.objects[0].shape else {
        panic!("still a mesh");
    };
    assert_eq!(m.triangles.len(), 48 * 2 * (6 - 1));
    // The reversed-winding mistake.
    h.get_by_label("flipped N (reversed winding)").click();
    h.run();
    assert!(h.state().doc.scene.render.normals.flip);
}

/// The dark bars around a letterboxed image, and the gaps of the compare
/// view, cover exactly what the images leave: no pixel twice, none left.
#[test]
fn viewport_bars_cover_exactly_what_the_images_leave() {
    use egui::Rect;
    use lightlab::app::viewport::uncovered;
    let whole = Rect::from_min_size(Pos2::new(300.0, 40.0), Vec2::new(1000.0, 600.0));
    let area = |r: &Rect| r.width() * r.height();
    let cases: Vec<Vec<Rect>> = vec![
        // Pillarboxed (a narrower image, centred): two bars.
        vec![Rect::from_center_size(
            whole.center(),
            Vec2::new(800.0, 600.0),
        )],
        // Letterboxed: two bars.
        vec![Rect::from_center_size(
            whole.center(),
            Vec2::new(1000.0, 450.0),
        )],
        // Filling the viewport: no bar at all.
        vec![whole],
        // The compare view: three images in a 2 x 2 grid with gaps.
        vec![
            Rect::from_min_size(whole.min, Vec2::new(498.0, 298.0)),
            Rect::from_min_size(whole.min + Vec2::new(502.0, 0.0), Vec2::new(498.0, 298.0)),
            Rect::from_min_size(whole.min + Vec2::new(0.0, 302.0), Vec2::new(498.0, 298.0)),
        ],
        // No image yet (before the first frame): the whole viewport.
        vec![],
    ];
    let expected_bars = [2, 2, 0, 6, 1];
    for (images, want) in cases.iter().zip(expected_bars) {
        let bars = uncovered(whole, images);
        let covered: f32 =
            images.iter().map(area).sum::<f32>() + bars.iter().map(area).sum::<f32>();
        assert!(
            (covered - area(&whole)).abs() < 1e-2,
            "{covered} of {}",
            area(&whole)
        );
        for b in &bars {
            assert!(whole.contains_rect(*b), "{b:?} outside");
            for r in images {
                let o = b.intersect(*r);
                assert!(o.width() <= 0.0 || o.height() <= 0.0, "{b:?} over {r:?}");
            }
        }
        assert_eq!(bars.len(), want, "{bars:?}");
    }
}

/// The viewport image is sampled with the nearest texel when it is shown
/// pixel for pixel, bilinearly when it is scaled.
#[test]
fn viewport_texture_is_sampled_nearest_only_pixel_for_pixel() {
    use egui::{Rect, TextureOptions};
    use lightlab::app::viewport::sampling;
    let rect = Rect::from_min_size(Pos2::new(10.0, 20.0), Vec2::new(640.0, 360.0));
    assert_eq!(sampling(rect, 1.0, (640, 360)), TextureOptions::NEAREST);
    assert_eq!(sampling(rect, 2.0, (1280, 720)), TextureOptions::NEAREST);
    // Scaled.
    assert_eq!(sampling(rect, 1.0, (320, 180)), TextureOptions::LINEAR);
    assert_eq!(sampling(rect, 2.0, (640, 360)), TextureOptions::LINEAR);
    assert_eq!(sampling(rect, 1.0, (640, 361)), TextureOptions::LINEAR);
    // Half a pixel off the grid: every pixel centre between two texels.
    let off = rect.translate(Vec2::new(0.5, 0.0));
    assert_eq!(sampling(off, 1.0, (640, 360)), TextureOptions::LINEAR);
    // ... which at two pixels to the point is on the grid again.
    assert_eq!(sampling(off, 2.0, (1280, 720)), TextureOptions::NEAREST);
}

/// The viewport's image is drawn with its corners on the pixel grid (what
/// nearest-texel sampling needs), at every classroom zoom.
#[test]
fn viewport_image_sits_on_the_pixel_grid() {
    let mut h = harness();
    for scale in [1.0, 1.25, 1.5, 2.0] {
        // The classroom zoom: pixels per point = scale.
        h.state_mut().look.ui_scale = scale;
        h.run();
        let ppp = h.ctx.pixels_per_point();
        assert!((ppp - scale).abs() < 1e-4, "{ppp}");
        let r = h.state().viewport_rect;
        for v in [r.min.x, r.min.y, r.max.x, r.max.y] {
            let px = v * ppp;
            assert!((px - px.round()).abs() < 1e-3, "ppp {ppp}: {r:?}");
        }
    }
}

/// The render thread renders into the frames the UI hands back: the same
/// bytes as a fresh render, in the handed-back buffer.
#[test]
fn the_render_thread_renders_into_frames_handed_back() {
    use lightlab::app::worker::{Done, Worker};
    use lightlab::render::{Renderer, quality::render_frame};
    let mut w = Worker::spawn(egui::Context::default());
    let wait = |w: &mut Worker| -> Done {
        for _ in 0..4000 {
            if let Some(d) = w.poll() {
                return d;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        panic!("no frame from the render thread in 20 s");
    };
    let scene = LightLab::default_scene();
    w.submit(&scene, 64, 48, None);
    let first = wait(&mut w);
    let buffer = first.frame.rgba.as_ptr();
    w.recycle(first.frame);
    let mut moved = scene.clone();
    moved.camera.eye += glam::Vec3::new(0.4, 0.2, 0.0);
    w.submit(&moved, 64, 48, None);
    let second = wait(&mut w);
    assert_eq!(
        second.frame.rgba.as_ptr(),
        buffer,
        "not rendered into the spare"
    );
    let fresh = render_frame(&mut Renderer::new(0), &moved, 64, 48);
    assert!(
        second.frame.rgba == fresh.rgba,
        "not the fresh frame's bytes"
    );
}

/// An orbit's frames keep no re-shade cache (see `Renderer::set_keep_cache`),
/// its release asks for the frame again, which keeps it, and a slider moved
/// after it reruns only the shade pass: what the pass table shows a student.
#[test]
fn after_an_orbit_a_slider_reruns_only_the_shade_pass() {
    let mut h = harness();
    let r = h.state().viewport_rect;
    // The sky, far from the sphere, the probe point and the bulb.
    let start = Pos2::new(r.left() + r.width() * 0.1, r.top() + r.height() * 0.06);
    let camera = h.state().doc.scene.camera;
    h.event(Event::PointerMoved(start));
    h.event(Event::PointerButton {
        pos: start,
        button: PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::NONE,
    });
    h.run();
    let mut end = start;
    for _ in 0..6 {
        end += Vec2::new(10.0, 0.0);
        h.event(Event::PointerMoved(end));
        h.run();
    }
    assert_ne!(
        h.state().doc.scene.camera,
        camera,
        "the drag orbits the camera"
    );
    let during = h.state().frame().expect("a frame").stats.clone();
    assert!(
        during.passes.iter().any(|p| p.name == "primary" && p.ran),
        "{:?}",
        during.passes
    );
    // With a hand-written kernel (AVX2 or AVX-512), the frame keeps no cache.
    let hand_written = during.path.starts_with("fast (avx");
    assert_eq!(
        during
            .passes
            .iter()
            .any(|p| p.why.contains("no re-shade cache kept")),
        hand_written,
        "{} {:?}",
        during.path,
        during.passes
    );
    h.event(Event::PointerButton {
        pos: end,
        button: PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    h.run();
    // The release's frame (full size again, if the drag's were smaller)
    // keeps the cache.
    let settled = h.state().frame().expect("a frame").stats.clone();
    assert!(
        !settled
            .passes
            .iter()
            .any(|p| p.why.contains("no re-shade cache kept")),
        "{:?}",
        settled.passes
    );
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "ks")
        .set_value_accesskit(0.9);
    h.run();
    let frame = h.state().frame().expect("a frame");
    assert_eq!(passes_run(frame), ["shade"], "{:?}", frame.stats.passes);
}

#[test]
fn a_student_works_a_worksheet_in_the_ui_with_one_wrong_step() {
    use lightlab::lesson::worksheet::Value;
    let mut h = harness();
    let before = h.state().doc.scene.camera;
    h.get_by_label("Worksheet").click();
    h.run();
    h.get_by_label("New sheet").click();
    h.run();
    h.run();
    let sheet = h
        .state()
        .teaching
        .sheet
        .run
        .as_ref()
        .expect("started")
        .sheet
        .clone();
    assert_eq!(
        h.state().doc.scene.camera.eye,
        sheet.scene.camera.eye,
        "the viewport shows the sheet's scene from Q"
    );
    h.get_by_label_contains("Step 1 of 12: L, the unit vector from S towards the light");
    assert!(
        h.get_by_label("Undo").accesskit_node().is_disabled(),
        "the sheet's scene is not an undo step"
    );
    h.get_by_label_contains(&sheet.given[0]);
    // The numbers at S would give the answers away: hidden until the end.
    h.get_by_label_contains("The numbers at S appear once");
    assert!(h.query_by_label_contains("R_vec = 2(N.L)N - L").is_none());
    let Value::Vector(l) = sheet.steps[0].answer else {
        panic!("L is a vector");
    };
    // A wrong step, typed as a student types: L from the light to S.
    for (axis, c) in ["L x", "L y", "L z"].iter().zip(l) {
        h.get_by_label(axis).focus();
        h.run();
        h.get_by_label(axis)
            .type_text(&format!("{:.4}", -c).replace('.', ","));
        h.run();
    }
    assert!(
        h.get_by_label("Show the correct value")
            .accesskit_node()
            .is_disabled(),
        "a value is shown only after a try"
    );
    h.get_by_label("Check").click();
    h.run();
    h.get_by_label_contains("Not yet (L points from the light to S)");
    assert_eq!(
        h.state().teaching.sheet.run.as_ref().map(|r| r.index),
        Some(0)
    );
    assert!(
        !h.get_by_label("Show the correct value")
            .accesskit_node()
            .is_disabled()
    );
    // Corrected, and then every step right.
    h.state_mut().teaching.sheet.xyz = l.map(|c| format!("{c:.4}"));
    h.get_by_label("Check").click();
    h.run();
    h.get_by_label_contains("Right: L = ");
    for step in &sheet.steps[1..] {
        match step.answer {
            Value::Vector(v) => h.state_mut().teaching.sheet.xyz = v.map(|c| format!("{c:.4}")),
            Value::Scalar(x) => h.state_mut().teaching.sheet.number = format!("{x:.4}"),
        }
        h.run();
        h.get_by_label("Check").click();
        h.run();
        h.get_by_label_contains(&format!("Right: {} = ", step.id.symbol()));
    }
    h.run();
    h.get_by_label_contains(
        "Done: 11 of 12 steps right at the first try, 1 after another try, 0 shown",
    );
    // Now the tool's own numbers at S are there to compare with.
    h.get_by_label_contains("R_vec = 2(N.L)N - L");
    // Leaving the worksheet gives the viewport its scene back.
    h.get_by_label("Explore").click();
    h.run();
    assert_eq!(h.state().doc.scene.camera, before);
}
