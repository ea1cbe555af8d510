//! The classroom features: presenter mode, shortcuts as the help lists
//! them, labels, the compare view, PNG round trips, the screenshot command.

use crate::util::temp_path;
use egui::{Key, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use lightlab::app::LightLab;
use lightlab::app::classroom::SHORTCUTS;

fn harness() -> Harness<'static, LightLab> {
    let app = LightLab::new_synchronous(LightLab::default_scene());
    let mut h = Harness::builder()
        .with_size(Vec2::new(1400.0, 900.0))
        .build_ui_state(|ui, app: &mut LightLab| app.ui(ui), app);
    h.run();
    h
}

#[test]
fn presenter_mode_scales_the_ui_and_f5_switches_it_back() {
    let mut h = harness();
    assert!((h.ctx.zoom_factor() - 1.0).abs() < 1e-6);
    h.key_press(Key::F5);
    h.run();
    assert!(h.state().look.presenter);
    assert!(
        h.ctx.zoom_factor() >= lightlab::app::classroom::PRESENTER_SCALE,
        "zoom {}",
        h.ctx.zoom_factor()
    );
    assert_eq!(
        h.state().look.theme,
        lightlab::app::classroom::Theme::HighContrast
    );
    assert!(
        h.state().overlay_options().line_width
            > lightlab::overlay::OverlayOptions::default().line_width
    );
    h.key_press(Key::F5);
    h.run();
    assert!(!h.state().look.presenter);
    assert!((h.ctx.zoom_factor() - 1.0).abs() < 1e-6);
    // The UI scale is part of the saved state.
    h.state_mut().look.ui_scale = 1.5;
    h.run();
    assert_eq!(h.state().persisted().ui_scale, 1.5);
}

#[test]
fn every_shortcut_does_what_the_help_overlay_says() {
    let mut h = harness();
    // The help overlay lists every shortcut.
    h.key_press(Key::F1);
    h.run();
    assert!(h.state().look.help);
    for s in SHORTCUTS {
        h.get_by_label(s.does);
    }
    h.key_press(Key::Escape);
    h.run();
    assert!(!h.state().look.help);
    let terms = |h: &Harness<'static, LightLab>| h.state().doc.scene.render.terms;
    for (key, which) in [(Key::Num1, 0), (Key::Num2, 1), (Key::Num3, 2)] {
        let before = terms(&h);
        h.key_press(key);
        h.run();
        let after = terms(&h);
        let pick = |t: lightlab::scene::Terms| [t.ambient, t.diffuse, t.specular][which];
        assert_ne!(pick(before), pick(after), "{key:?} toggles term {which}");
    }
    let model = h.state().doc.scene.render.model;
    h.key_press(Key::B);
    h.run();
    assert_ne!(h.state().doc.scene.render.model, model);
    let shadows = h.state().doc.scene.effects.shadows;
    h.key_press(Key::S);
    h.run();
    assert_ne!(h.state().doc.scene.effects.shadows, shadows);
    // R resets an orbited camera.
    h.state_mut().doc.scene.camera.eye.x = 3.0;
    h.run();
    h.key_press(Key::R);
    h.run();
    assert_eq!(h.state().doc.scene.camera, h.state().doc.home_camera);
    // C opens the compare view.
    h.key_press(Key::C);
    h.run();
    assert!(h.state().windows.compare.is_some());
    // L cycles the light of the diagram (with a probe selected).
    h.state_mut()
        .select(Some(lightlab::app::Selection::at(0.45, 0.35)));
    h.run();
    let d = h.state().inspect.diagram_light;
    h.key_press(Key::L);
    h.run();
    assert_ne!(h.state().inspect.diagram_light, d);
}

#[test]
fn every_interactive_widget_has_a_non_empty_unique_label() {
    use egui::accesskit::Role;
    let mut h = harness();
    // The path box lives in the File menu.
    h.get_by_label("File").click();
    h.run();
    let mut seen = std::collections::HashSet::new();
    for role in [
        Role::Button,
        Role::CheckBox,
        Role::RadioButton,
        Role::Slider,
        Role::SpinButton,
        Role::TextInput,
        Role::ComboBox,
    ] {
        for node in h.get_all_by_role(role) {
            let label = node.accesskit_node().label().unwrap_or_default();
            assert!(
                !label.is_empty(),
                "a {role:?} at {:?} has no label",
                node.rect()
            );
            // Colour buttons are named by their neighbouring label; sliders
            // and the rest must be unique.
            if role != Role::Button || !label.starts_with('#') {
                assert!(
                    seen.insert(format!("{role:?} {label}")),
                    "duplicate {role:?} {label:?}"
                );
            }
        }
    }
    assert!(seen.len() > 40, "only {} widgets", seen.len());
}

#[test]
fn the_compare_view_renders_b_and_the_difference() {
    let mut h = harness();
    h.key_press(Key::C);
    h.run();
    h.get_by_label("B (right)").click();
    h.run();
    assert!(h.state().windows.edit_b);
    // Edit B's n: A keeps its own.
    let n_a = h.state().doc.scene.materials[0].n;
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "n")
        .set_value_accesskit(200.0);
    h.run();
    h.run();
    let app = h.state();
    let c = app.windows.compare.as_ref().expect("compare open");
    assert_eq!(app.doc.scene.materials[0].n, n_a, "A unchanged");
    assert_eq!(c.scene.materials[0].n, 200.0, "B edited");
    assert_eq!(c.scene.camera, app.doc.scene.camera, "linked cameras");
    assert!(c.frame.is_some() && c.textures.is_some());
    assert!(c.max_difference > 0, "n = 32 vs 200 must differ");
    // The scene keys act on the side being edited: 3 turns B's specular
    // term off and leaves A's on.
    h.key_press(Key::Num3);
    h.run();
    let app = h.state();
    assert!(app.doc.scene.render.terms.specular, "A unchanged");
    let c = app.windows.compare.as_ref().expect("compare open");
    assert!(!c.scene.render.terms.specular, "B's specular term is off");
}

#[test]
fn png_export_then_import_restores_the_same_scene() {
    let mut h = harness();
    h.state_mut().doc.scene.materials[0].ks = 0.77;
    h.state_mut()
        .select(Some(lightlab::app::Selection::at(0.45, 0.35)));
    h.run();
    let path = temp_path("export", "png");
    h.state_mut().export_png(&path);
    let exported = h.state().doc.scene.clone();
    let img = image::open(&path).expect("a valid PNG");
    let f = h.state().frame().expect("frame").clone();
    assert_eq!((img.width(), img.height()), (f.width, f.height));
    // Same pixels as `lightlab render --probe` at this size (overlay included).
    let mut expected = f.rgba.clone();
    let p = h.state().inspect.probe.clone().expect("probe");
    lightlab::overlay::draw_probe(
        &mut expected,
        f.width,
        f.height,
        &exported,
        &p,
        &lightlab::overlay::OverlayOptions::default(),
    );
    assert_eq!(img.to_rgba8().into_raw(), expected);
    // Open it in a fresh app: the scene comes back.
    let mut other = LightLab::new_synchronous(LightLab::default_scene());
    other.open_path(&path);
    assert!(other.doc.error.is_none(), "{:?}", other.doc.error);
    assert_eq!(other.doc.scene, exported);
    // A PNG without a scene is refused with a clear message.
    let plain = temp_path("plain", "png");
    lightlab::io::write_png(&plain, 4, 4, &[0u8; 64]).expect("write");
    other.open_path(&plain);
    assert!(
        other
            .doc
            .error
            .as_deref()
            .unwrap_or("")
            .contains("carries no scene")
    );
    let _ = std::fs::remove_file(path);
    let _ = std::fs::remove_file(plain);
}

#[test]
fn probe_copies_as_markdown_and_latex() {
    let scene = LightLab::default_scene();
    let p = lightlab::probe::probe(&scene, 640, 480, 250, 150);
    let md = p.explain_markdown();
    assert!(md.contains(") = 2(N·L)N − L"), "{md}");
    // The lecture's order: P, Q, S, then L, V, N, R.
    let at = |needle: &str| md.find(needle).unwrap_or_else(|| panic!("{needle}: {md}"));
    assert!(at("| P (light 2)") < at("| Q (eye)") && at("| Q (eye)") < at("| S (point"));
    assert!(at("| L (light 1)") < at("| V = ") && at("| V = ") < at("| N |"));
    assert!(at("| N |") < at("| R (light 1)"));
    assert!(md.contains(&format!("{:?}", p.display)));
    let tex = p.explain_latex();
    assert!(tex.contains("\\begin{align*}") && tex.contains("\\end{align*}"));
    // The same order in LaTeX: P, Q, S; L, V, N; R_vec, |R_vec|, R.
    let at = |needle: &str| {
        tex.find(needle)
            .unwrap_or_else(|| panic!("{needle}: {tex}"))
    };
    assert!(at("P_2 &=") < at("Q &=") && at("Q &=") < at("S &="));
    assert!(at("L_1 &=") < at("V &=") && at("V &=") < at("N &="));
    assert!(at("N &=") < at("\\vec R_1 &=") && at("\\vec R_1 &=") < at("R_1 &= \\frac"));
    assert!(tex.contains("^\\circ"), "theta and phi in degrees");
    assert_eq!(
        tex.matches('{').count(),
        tex.matches('}').count(),
        "balanced braces"
    );
}

/// The command a display is needed for: `xvfb-run` when there is no display.
fn display_command() -> Option<std::process::Command> {
    if std::env::var_os("DISPLAY").is_some() {
        return Some(std::process::Command::new(env!("CARGO_BIN_EXE_lightlab")));
    }
    let found = std::process::Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .is_ok_and(|o| o.status.success());
    if found {
        let mut c = std::process::Command::new("xvfb-run");
        c.args([
            "-a",
            "-s",
            "-screen 0 1600x1000x24",
            env!("CARGO_BIN_EXE_lightlab"),
        ]);
        Some(c)
    } else {
        None
    }
}

#[test]
fn the_screenshot_command_writes_a_png_of_the_window() {
    let Some(mut cmd) = display_command() else {
        println!(
            "SKIPPED the_screenshot_command_writes_a_png_of_the_window: no DISPLAY and no xvfb-run (apt-get install xvfb)"
        );
        return;
    };
    let out = temp_path("window", "png");
    let scene = crate::util::root().join("assets/scenes/default.toml");
    // The app runs with a data folder of its own: it neither reads what
    // the user's Light Lab remembers (a saved window size would change the
    // screenshot) nor writes over it.
    let home = temp_path("home", "dir");
    let data = home.join("data");
    std::fs::create_dir_all(&data).expect("temp data folder");
    let users = eframe::storage_dir("lightlab");
    let snapshot = |dir: &Option<std::path::PathBuf>| -> Vec<(std::path::PathBuf, Vec<u8>)> {
        let Some(d) = dir else { return Vec::new() };
        let Ok(entries) = std::fs::read_dir(d) else {
            return Vec::new();
        };
        let mut files: Vec<_> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.is_file())
            .map(|p| {
                let bytes = std::fs::read(&p).unwrap_or_default();
                (p, bytes)
            })
            .collect();
        files.sort();
        files
    };
    let before = snapshot(&users);
    let status = cmd
        .arg("open")
        .arg(&scene)
        .arg("--screenshot")
        .arg(&out)
        .args(["--probe", "200,200"])
        .env("LIBGL_ALWAYS_SOFTWARE", "1")
        .env("HOME", &home)
        .env("XDG_DATA_HOME", &data)
        .output()
        .expect("run lightlab open --screenshot");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    assert_eq!(
        snapshot(&users),
        before,
        "the user's saved state is untouched"
    );
    assert!(
        !snapshot(&Some(data.join("lightlab"))).is_empty(),
        "the app saved its state in the test's own folder"
    );
    let _ = std::fs::remove_dir_all(&home);
    let img = image::open(&out).expect("a PNG");
    // The default window is 1400x860 points at scale 1.
    assert_eq!((img.width(), img.height()), (1400, 860));
    // It carries the scene it shows.
    let text = lightlab::io::png_scene::read(&out)
        .expect("read")
        .expect("scene embedded");
    assert!(lightlab::io::parse_scene(&text, "embedded").is_ok());
    let _ = std::fs::remove_file(out);
}

#[test]
fn the_accuracy_window_measures_a_knob_and_shows_the_lesson_line() {
    let mut h = harness();
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("Accuracy vs time").click();
    h.run();
    assert!(h.state().windows.accuracy.open);
    h.state_mut().windows.accuracy.size = (32, 24);
    h.get_by_label("Measure").click();
    h.run();
    let rep = h
        .state()
        .windows
        .accuracy
        .report()
        .expect("measured")
        .clone();
    assert_eq!(rep.rows.len(), 4, "1, 4, 16, 64 spp");
    assert!(rep.rows[3].error.rmse < rep.rows[0].error.rmse);
    // The lesson line of the chosen setting is shown.
    let line = lightlab::accuracy::lesson_line(&rep.rows, 1);
    h.get_by_label(&line);
    assert!(
        h.get_all_by_label("4 spp").count() >= 2,
        "the Model panel and the window both offer 4 spp"
    );
}
