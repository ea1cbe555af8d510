//! Lessons and quizzes: every built-in lesson loads and every task is
//! achievable; the checker reports broken lessons with line:col; quizzes
//! are reproducible, graded right, and their numbers come from the probe.

use crate::util::{root, temp_path};
use lightlab::io::lesson::{BuiltIn, builtin_lessons, load_lesson, parse_lesson};
use lightlab::lesson::quiz::{self, Answer, Kind, Response};
use lightlab::lesson::{Progress, path};

#[test]
fn every_built_in_lesson_loads_and_every_task_is_achievable() {
    let lessons = builtin_lessons().expect("built-in lessons load");
    assert_eq!(lessons.len(), 13);
    let mut tasks = 0;
    for l in &lessons {
        assert!(!l.steps.is_empty(), "{}", l.id);
        for (i, step) in l.steps.iter().enumerate() {
            assert!(step.scene.problems().is_empty(), "{} step {i}", l.id);
            if let Some(t) = &step.task {
                tasks += 1;
                // Not solved before the student acts ...
                let before = step.check(&step.scene).expect("check");
                assert!(!before.done, "{} step {i} is solved from the start", l.id);
                // ... and solved by its worked solution.
                let solved = step.solved().expect("solution applies");
                let after = step.check(&solved).expect("check");
                assert!(after.done, "{} step {i}: {:?}", l.id, after.report);
                assert!(!t.goal.is_empty() && !t.hints.is_empty());
            }
        }
    }
    assert!(tasks >= 20, "only {tasks} tasks");
}

#[test]
fn lesson_files_on_disk_match_the_built_in_ones_and_pass_check() {
    let dir = root().join("lessons");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("lessons/") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "toml") {
            load_lesson(&p).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert_eq!(n, 13);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args(["check"])
        .arg(&dir)
        .output()
        .expect("run lightlab check");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn lesson_error(text: &str) -> String {
    match parse_lesson(text, "bad.toml", "bad", &BuiltIn) {
        Ok(_) => panic!("should fail:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const GOOD: &str = r#"title = "T"
[[steps]]
title = "S"
text = "t"
scene = "default"
probe = [0.45, 0.35]
[steps.task]
goal = "g"
all = [ { quantity = "materials.red.ks", below = 0.01 } ]
hints = ["h"]
solution = { "materials.red.ks" = 0.0 }
"#;

#[test]
fn a_good_lesson_loads() {
    let l = parse_lesson(GOOD, "good.toml", "good", &BuiltIn).expect("loads");
    assert_eq!(l.id, "good");
    assert_eq!(l.steps.len(), 1);
}

#[test]
fn broken_lessons_are_reported_with_line_and_column() {
    let e = lesson_error(&GOOD.replace("materials.red.ks\", below", "materials.rde.ks\", below"));
    assert!(
        e.contains("bad.toml:9:22: error:") && e.contains("no material 'rde'"),
        "{e}"
    );
    let e = lesson_error(&GOOD.replace("scene = \"default\"", "scene = \"nosuch\""));
    assert!(
        e.contains("bad.toml:5:9: error:") && e.contains("nosuch"),
        "{e}"
    );
    let e = lesson_error(&GOOD.replace(
        "\"materials.red.ks\" = 0.0 }",
        "\"materials.red.ks\" = 0.5 }",
    ));
    assert!(
        e.contains("bad.toml:11:12: error:") && e.contains("does not solve"),
        "{e}"
    );
    let e = lesson_error(&GOOD.replace("probe = [0.45, 0.35]", "probe = [1.5, 0.35]"));
    assert!(
        e.contains("bad.toml:6:9: error:") && e.contains("outside the image"),
        "{e}"
    );
    let e = lesson_error(&GOOD.replace("title = \"S\"", "title = \"S\"\nshow = [\"sliders\"]"));
    assert!(
        e.contains("bad.toml:4:9: error:") && e.contains("not a control"),
        "{e}"
    );
    let e = lesson_error(&GOOD.replace("below = 0.01", "below = 0.01, above = 0.0"));
    assert!(e.contains("exactly one of"), "{e}");
    let e = lesson_error(&GOOD.replace("goal = \"g\"", "goal = \"g\"\ncolour = 1"));
    assert!(
        e.contains("bad.toml:9:1: error:") && e.contains("unknown field"),
        "{e}"
    );
    // Already solved before the student does anything.
    let e = lesson_error(&GOOD.replace("below = 0.01", "below = 0.9"));
    assert!(e.contains("already solved"), "{e}");
}

#[test]
fn check_reports_a_broken_lesson_file() {
    let p = temp_path("lesson", "toml");
    std::fs::write(
        &p,
        GOOD.replace(
            "\"materials.red.ks\" = 0.0 }",
            "\"materials.red.kq\" = 0.0 }",
        ),
    )
    .expect("write");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .arg("check")
        .arg(&p)
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(":11:12: error:") && !err.contains("panicked"),
        "{err}"
    );
    let _ = std::fs::remove_file(p);
}

#[test]
fn hints_appear_one_per_wrong_try_and_progress_records_success() {
    let l = parse_lesson(GOOD, "good.toml", "good", &BuiltIn).expect("loads");
    let step = &l.steps[0];
    let mut p = Progress::default();
    let wrong = step.check(&step.scene).expect("check");
    assert!(!wrong.done);
    p.record(&wrong);
    assert_eq!(p.hints(step), ["h".to_string()]);
    p.record(&wrong);
    assert_eq!(p.hints(step).len(), 1, "no more hints than written");
    let right = step.check(&step.solved().expect("solved")).expect("check");
    p.record(&right);
    assert_eq!(p.done, vec![0]);
}

#[test]
fn scene_paths_get_and_set() {
    let mut s = crate::util::preset("default");
    assert_eq!(
        path::get(&s, "materials.red.ks").expect("ks"),
        path::Value::Num(0.30000001192092896)
    );
    path::set(&mut s, "lights[2].position.y", &path::Value::Num(7.0)).expect("set");
    assert_eq!(
        path::get(&s, "lights[2].position.y").expect("y"),
        path::Value::Num(7.0)
    );
    path::set(&mut s, "render.model", &path::Value::Text("blinn".into())).expect("model");
    assert_eq!(s.render.model, lightlab::scene::Model::Blinn);
    assert!(path::get(&s, "lights[9].intensity").is_err());
    assert!(
        path::get(&s, "lights[1].position.x").is_err(),
        "a directional light has no position"
    );
    assert!(path::set(&mut s, "effects.max_depth", &path::Value::Num(1.5)).is_err());
}

#[test]
fn the_same_seed_gives_the_same_quiz() {
    let a = quiz::generate(42, 20, &[]);
    let b = quiz::generate(42, 20, &[]);
    let c = quiz::generate(43, 20, &[]);
    assert_eq!(a, b);
    assert_ne!(a, c);
    // Every kind appears.
    for k in Kind::ALL {
        assert!(a.iter().any(|q| q.kind == k), "{k:?}");
    }
}

#[test]
fn grading_right_wrong_and_within_tolerance() {
    for q in quiz::generate(7, 25, &[]) {
        match &q.answer {
            Answer::Choice(i) => {
                assert!(q.grade(&Response::Choice(*i)).correct);
                assert!(
                    !q.grade(&Response::Choice((i + 1) % q.choices.len()))
                        .correct
                );
                assert!(!q.grade(&Response::Number(0.0)).correct);
            }
            Answer::Number { value, tolerance } => {
                assert!(q.grade(&Response::Number(*value)).correct);
                assert!(q.grade(&Response::Number(value + tolerance * 0.9)).correct);
                assert!(!q.grade(&Response::Number(value + tolerance * 1.5)).correct);
                assert!(!q.grade(&Response::Number(f64::NAN)).correct);
            }
            Answer::Point { .. } => panic!("generate(.., &[]) has no predict questions"),
        }
    }
}

/// The lecture's computation at S in f64, from the numbers a numeric
/// question states (its scene): independent of the renderer and the probe.
fn lecture_in_f64(scene: &lightlab::scene::Scene, asked: &str, uv: Option<[f64; 2]>) -> f64 {
    use glam::DVec3;
    use lightlab::scene::{LightKind, Shape};
    let d = |v: glam::Vec3| DVec3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z));
    let m = &scene.materials[0];
    let (ka, kd, ks, n) = (
        f64::from(m.ka),
        f64::from(m.kd),
        f64::from(m.ks),
        f64::from(m.n),
    );
    let cd = d(m.color);
    let cs = d(m.specular);
    let s = d(scene.camera.target);
    let q = d(scene.camera.eye);
    let v = (q - s).normalize();
    let mut nrm = match &scene.objects[0].shape {
        &Shape::Sphere { center, radius } => (s - d(center)) / f64::from(radius),
        &Shape::Plane { coefficients: c } => {
            DVec3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2])).normalize()
        }
        // The right-hand rule: (V1 - V0) x (V2 - V0).
        Shape::Mesh(m) => {
            let [v0, v1, v2] = m.corners(0).expect("one triangle");
            (d(v1) - d(v0)).cross(d(v2) - d(v0)).normalize()
        }
        // The gradient by central differences in f64, from the formula.
        Shape::Implicit(f) => {
            let at = |p: DVec3| f.f.eval(&[p.x, p.y, p.z]);
            let h = 1e-6;
            DVec3::new(
                at(s + DVec3::X * h) - at(s - DVec3::X * h),
                at(s + DVec3::Y * h) - at(s - DVec3::Y * h),
                at(s + DVec3::Z * h) - at(s - DVec3::Z * h),
            )
            .normalize()
        }
        // dP/du x dP/dv by central differences in f64, at the (u, v) the
        // question states (the probe's, found by projecting S).
        Shape::Parametric(ps) => {
            let [u, v] = uv.expect("a parametric question states (u, v)");
            let at = |u: f64, v: f64| {
                DVec3::new(ps.x.eval(&[u, v]), ps.y.eval(&[u, v]), ps.z.eval(&[u, v]))
            };
            let h = 1e-6;
            let du = (at(u + h, v) - at(u - h, v)) / (2.0 * h);
            let dv = (at(u, v + h) - at(u, v - h)) / (2.0 * h);
            du.cross(dv).normalize()
        }
    };
    if nrm.dot(v) < 0.0 {
        nrm = -nrm;
    }
    let mut ia = DVec3::ZERO;
    let mut total = DVec3::ZERO;
    let mut per_light = Vec::new();
    let mut vectors = Vec::new();
    let mut ls = Vec::new();
    for l in &scene.lights {
        let is = d(l.color) * f64::from(l.intensity);
        let lv = match l.kind {
            LightKind::Ambient => {
                ia += is;
                per_light.push(None);
                continue;
            }
            LightKind::Point { position, .. } => (d(position) - s).normalize(),
            LightKind::Directional { direction } => -d(direction).normalize(),
        };
        let n_dot_l = nrm.dot(lv);
        let r = 2.0 * n_dot_l * nrm - lv;
        vectors.push(r);
        ls.push(lv);
        let cos_phi = if n_dot_l > 0.0 {
            r.dot(v).max(0.0)
        } else {
            0.0
        };
        let diffuse = kd * is * cd * n_dot_l.max(0.0);
        let specular = ks * is * cs * cos_phi.powf(n);
        total += diffuse + specular;
        per_light.push(Some((n_dot_l, cos_phi, diffuse, specular)));
    }
    let color = ka * ia * cd + total;
    let light = |i: usize| per_light[i].expect("a directional or point light");
    let max3 = |v: DVec3| v.x.max(v.y).max(v.z);
    match asked {
        "probe.lights[1].n_dot_l" => light(1).0,
        "probe.lights[1].cos_phi" => light(1).1,
        "probe.lights[1].diffuse" => max3(light(1).2),
        "probe.lights[1].specular" => max3(light(1).3),
        "probe.lights[2].diffuse" => max3(light(2).2),
        "probe.lights[1].diffuse.r" => light(1).2.x,
        "probe.color" => max3(color),
        "probe.color.g" => color.y,
        "probe.display.b" => (255.0 * color.z.clamp(0.0, 1.0)).round(),
        "probe.exact_normal.x" => nrm.x,
        "probe.exact_normal.z" => nrm.z,
        "probe.lights[1].l.x" => ls[0].x,
        "probe.view.z" => v.z,
        "probe.lights[1].r_dot_v" => vectors[0].dot(v),
        "probe.normal.x" => nrm.x,
        "probe.normal.y" => nrm.y,
        "probe.normal.z" => nrm.z,
        // The first point light is light 1, the first R computed.
        "probe.lights[1].r.x" => vectors[0].x,
        "probe.lights[1].r.y" => vectors[0].y,
        "probe.lights[1].r.z" => vectors[0].z,
        other => panic!("unexpected asked quantity {other}"),
    }
}

#[test]
fn every_numeric_key_is_the_probes_value_and_agrees_with_an_independent_computation() {
    let mut kinds = std::collections::BTreeSet::new();
    for seed in 1..=50 {
        for q in quiz::generate(seed, 60, &[Kind::Numeric]) {
            let p = q.probe.clone().expect("numeric questions keep their probe");
            let scene = q.scene.clone().expect("and their scene");
            let Answer::Number { value, tolerance } = q.answer else {
                panic!("numeric");
            };
            let asked = q.asked.clone().expect("the asked quantity");
            kinds.insert(asked.clone());
            // The key is the probe's value of the quantity named.
            let probe_value = lightlab::lesson::path::probe_value(&p, &asked)
                .expect("a probe quantity")
                .as_f64()
                .expect("a number");
            assert_eq!(value, probe_value, "seed {seed} question {}", q.number);
            // An independent f64 computation from the stated numbers agrees.
            let uv = match &p.normal_derivation {
                Some(lightlab::probe::NormalDerivation::Parametric { uv, .. }) => Some(*uv),
                _ => None,
            };
            if let Some([u, v]) = uv {
                // The prompt states the (u, v) the key is computed at.
                assert!(
                    q.prompt.contains(&format!("({u:.4}, {v:.4})")),
                    "{}",
                    q.prompt
                );
            }
            let independent = lecture_in_f64(&scene, &asked, uv);
            assert!(
                (independent - value).abs() <= tolerance,
                "seed {seed} question {} ({asked}): key {value}, f64 {independent}, tolerance {tolerance}",
                q.number
            );
            // A student who guesses 0 or 1 is not marked right, except
            // for the specular term of a light the prompt puts behind the
            // surface, which is 0 by the lecture's rule.
            let behind = p.lights.iter().any(|l| l.n_dot_l < 0.0);
            if behind && asked.ends_with("specular") {
                assert_eq!(value, 0.0, "seed {seed} question {}", q.number);
                assert!(q.prompt.contains("behind the surface"), "{}", q.prompt);
                continue;
            }
            for guess in [0.0, 1.0] {
                assert!(
                    !q.grade(&quiz::Response::Number(guess)).correct,
                    "seed {seed} question {} ({asked} = {value}): {guess} passes",
                    q.number
                );
            }
            // A student who clamps R.V as the lecture does is marked right.
            if asked.ends_with("cos_phi") {
                assert!(value >= 0.0);
            }
        }
    }
    let all: std::collections::BTreeSet<String> = quiz::numeric_quantities()
        .iter()
        .map(|q| (*q).to_string())
        .collect();
    assert_eq!(kinds, all, "every kind appears");
    // The JSON export carries each numeric item's scene, pixel and size.
    let qs = quiz::generate(7, 10, &[Kind::Numeric]);
    let json: serde_json::Value =
        serde_json::from_str(&lightlab::io::quiz::json(&qs, 7).expect("json")).expect("parses");
    for item in json["questions"].as_array().expect("items") {
        let scenes = item["scenes"].as_array().expect("scenes");
        assert_eq!(scenes.len(), 1, "{item}");
        let text = scenes[0].as_str().expect("TOML");
        let scene = lightlab::io::parse_scene(text, "export")
            .expect("a valid scene")
            .scene;
        let size = &item["size"];
        let pixel = &item["pixel"];
        let p = lightlab::probe::probe(
            &scene,
            size[0].as_u64().expect("w") as u32,
            size[1].as_u64().expect("h") as u32,
            pixel[0].as_u64().expect("x") as u32,
            pixel[1].as_u64().expect("y") as u32,
        );
        let asked = item["asked"].as_str().expect("asked");
        let again = lightlab::lesson::path::probe_value(&p, asked)
            .expect("quantity")
            .as_f64()
            .expect("number");
        let key = item["answer"]["number"]["value"].as_f64().expect("key");
        assert!((again - key).abs() < 1e-6, "{asked}: {again} vs {key}");
    }
}

#[test]
fn struct_questions_are_unambiguous() {
    for q in quiz::generate(5, 60, &[Kind::LightStruct]) {
        let code = q.code.clone().expect("code");
        let has_dir = ["dir;", "direction;", "towards;", "heading;"]
            .iter()
            .any(|f| code.contains(f));
        let has_pos = ["pos;", "position;", "loc;", "location;", "origin;"]
            .iter()
            .any(|f| code.contains(f));
        let expected = match (has_dir, has_pos) {
            (false, false) => 0,
            (true, false) => 1,
            (false, true) => 2,
            _ => panic!("both a direction and a position:\n{code}"),
        };
        assert_eq!(q.answer, Answer::Choice(expected), "{code}");
    }
}

#[test]
fn struct_questions_follow_the_lecture_and_do_not_give_the_answer_away() {
    let qs = quiz::generate(8, 300, &[Kind::LightStruct]);
    let mut counts: std::collections::BTreeMap<usize, std::collections::BTreeSet<usize>> =
        std::collections::BTreeMap::new();
    let mut lecture = std::collections::BTreeSet::new();
    for q in &qs {
        let code = q.code.clone().expect("code");
        let Answer::Choice(kind) = q.answer else {
            panic!("a choice");
        };
        let fields = code.matches(';').count() - 1;
        counts.entry(kind).or_default().insert(fields);
        for (text, k) in quiz::LECTURE_STRUCTS {
            if code == text {
                assert_eq!(kind, k, "{code}");
                lecture.insert(k);
            }
        }
    }
    assert_eq!(
        lecture.len(),
        3,
        "the lecture's lightA, lightB and lightC all appear"
    );
    // Two fields can be any of the three kinds: the count tells nothing.
    for kind in 0..3 {
        assert!(
            counts[&kind].contains(&2),
            "kind {kind}: {:?}",
            counts[&kind]
        );
    }
}

#[test]
fn every_spot_the_bug_picture_pair_differs_visibly() {
    let (w, h) = lightlab::io::quiz::PICTURE_SIZE;
    let mut seen = std::collections::BTreeSet::new();
    for seed in 1..=4 {
        for q in quiz::generate(seed, 8, &[Kind::SpotTheBug]) {
            let a = lightlab::io::quiz::picture_rgba(&q.pictures[0]);
            let b = lightlab::io::quiz::picture_rgba(&q.pictures[1]);
            assert_eq!(a.len(), (w * h * 4) as usize);
            let share = quiz::visible_share(&a, &b, 40);
            let bug = q.pictures[1].bug.expect("B has the bug");
            seen.insert(format!("{bug:?}"));
            assert!(
                share >= 0.02,
                "seed {seed} question {} ({bug:?}): only {:.2} % of the pixels differ by 40 codes",
                q.number,
                share * 100.0
            );
        }
    }
    assert!(
        seen.contains("NoClampOfNDotL") && seen.contains("AmbientPerLight"),
        "{seen:?}"
    );
}

#[test]
fn exports_are_well_formed() {
    let qs = quiz::generate(3, 10, &[]);
    let xml = lightlab::io::quiz::moodle_xml(&qs).expect("moodle");
    assert!(xml.starts_with("<?xml") && xml.trim_end().ends_with("</quiz>"));
    assert_eq!(xml.matches("<question ").count(), 10);
    assert!(xml.contains("type=\"multichoice\"") && xml.contains("type=\"numerical\""));
    assert!(xml.contains("<tolerance>") && xml.contains("encoding=\"base64\""));
    // Every tag opened is closed (a light well-formedness check without an XML crate).
    for tag in [
        "quiz",
        "question",
        "questiontext",
        "answer",
        "name",
        "generalfeedback",
    ] {
        let open =
            xml.matches(&format!("<{tag}>")).count() + xml.matches(&format!("<{tag} ")).count();
        assert_eq!(open, xml.matches(&format!("</{tag}>")).count(), "{tag}");
    }
    let gift = lightlab::io::quiz::gift(&qs).expect("gift");
    assert_eq!(gift.matches("::Light Lab ").count(), 10);
    assert!(gift.contains("#") && gift.contains("=") && gift.contains("data\\:image/png;base64,"));
    // GIFT carries feedback: per answer and the worked solution.
    assert!(gift.contains("#Right.") && gift.contains("####"), "{gift}");
    assert_eq!(gift.matches("####").count(), 10);
    // Pictures are named as the prompts name them.
    assert!(!gift.contains("left picture") && gift.contains("Picture A"));
    let json: serde_json::Value =
        serde_json::from_str(&lightlab::io::quiz::json(&qs, 3).expect("json")).expect("parses");
    assert_eq!(json["seed"], 3);
    let items = json["questions"].as_array().expect("array");
    assert_eq!(items.len(), 10);
    for q in items {
        for f in [
            "number", "kind", "prompt", "choices", "answer", "solution", "scenes",
        ] {
            assert!(q.get(f).is_some(), "{f} missing in {q}");
        }
    }
    // Pictures are valid PNGs of the stated size.
    let b64 = lightlab::io::quiz::base64(b"Light Lab");
    assert_eq!(b64, "TGlnaHQgTGFi");
    let pic = qs
        .iter()
        .find(|q| !q.pictures.is_empty())
        .expect("a picture question");
    let rgba = lightlab::io::quiz::picture_rgba(&pic.pictures[0]);
    let png = lightlab::io::quiz::png_bytes(320, 240, &rgba).expect("png");
    let img = image::load_from_memory(&png).expect("decodes");
    assert_eq!((img.width(), img.height()), (320, 240));
}

#[test]
fn quiz_cli_exports_and_grades() {
    let out_path = temp_path("quiz", "xml");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args([
            "quiz", "export", "--format", "moodle", "--seed", "9", "--count", "4", "-o",
        ])
        .arg(&out_path)
        .status()
        .expect("run");
    assert!(st.success());
    assert!(
        std::fs::read_to_string(&out_path)
            .expect("written")
            .contains("<quiz>")
    );
    let _ = std::fs::remove_file(out_path);
    // Answer a struct question on the terminal with its right letter.
    let qs = quiz::generate(9, 1, &[Kind::LightStruct]);
    let Answer::Choice(i) = qs[0].answer else {
        panic!()
    };
    let letter = (b'a' + i as u8) as char;
    let csv = temp_path("scores", "csv");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args([
            "quiz",
            "--seed",
            "9",
            "--count",
            "1",
            "--kinds",
            "light-struct",
            "--csv",
        ])
        .arg(&csv)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    use std::io::Write;
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(format!("{letter}\n").as_bytes())
        .expect("answer");
    let out = child.wait_with_output().expect("wait");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Score: 1 of 1"), "{text}");
    let scores = std::fs::read_to_string(&csv).expect("csv");
    assert!(
        scores.lines().nth(1).expect("row").ends_with(",true"),
        "{scores}"
    );
    let _ = std::fs::remove_file(csv);
}

#[test]
fn misconception_renders_differ_from_the_correct_image() {
    use lightlab::lesson::misconception::{Misconception, render};
    let questions = quiz::generate(1, 60, &[Kind::SpotTheBug]);
    for bug in Misconception::ALL {
        // The question showing this bug, with the scene made for it.
        let q = questions
            .iter()
            .find(|q| q.pictures[1].bug == Some(bug))
            .expect("every bug appears in 60 questions");
        let scene = q.pictures[0].scene.clone();
        let correct = lightlab::render::render(&scene, 64, 48).rgba;
        let wrong = render(&scene, 64, 48, bug);
        assert_eq!(wrong.len(), correct.len());
        let differing = wrong
            .chunks(4)
            .zip(correct.chunks(4))
            .filter(|(a, b)| a != b)
            .count();
        assert!(differing > 30, "{bug:?} changes only {differing} pixels");
    }
}

#[test]
fn predict_questions_grade_by_the_angle_between_normals() {
    for q in quiz::generate(21, 6, &[Kind::Predict]) {
        let Answer::Point { u, v, degrees, .. } = q.answer else {
            panic!("a point answer");
        };
        assert!(q.grade(&Response::Point(u, v)).correct);
        let scene = &q.pictures[0].scene;
        // The peak is where N is half-way between L and V.
        let p = lightlab::lesson::probe_at(scene, [u, v]);
        let n = glam::Vec3::from(p.normal.expect("on the ball"));
        let l = glam::Vec3::from(p.lights[0].l);
        let view = glam::Vec3::from(p.view.expect("V"));
        let half = (l + view).normalize();
        assert!(n.dot(half) > 0.99, "N.H = {}", n.dot(half));
        // A click on the other side of the ball is wrong.
        let far = [1.0 - u, 1.0 - v];
        if let Some(a) = quiz::angle_between_points(scene, [u, v], far) {
            assert_eq!(
                q.grade(&Response::Point(far[0], far[1])).correct,
                a <= degrees
            );
        }
        assert!(
            !q.grade(&Response::Point(0.01, 0.01)).correct,
            "the background is wrong"
        );
    }
    // LMS exports leave predict questions out.
    let qs = quiz::generate(21, 4, &[Kind::Predict, Kind::LightStruct]);
    let xml = lightlab::io::quiz::moodle_xml(&qs).expect("moodle");
    assert_eq!(xml.matches("<question ").count(), 2);
}

#[test]
fn typed_answers_are_read_as_a_student_means_them() {
    let q = quiz::generate(5, 1, &[Kind::LightStruct]).remove(0);
    let point = q.choices.iter().position(|c| c == "point").expect("point");
    let directional = q
        .choices
        .iter()
        .position(|c| c == "directional")
        .expect("dir");
    // A word is the choice it names, not the letter it starts with.
    assert_eq!(
        quiz::parse_response(&q, "point"),
        Ok(quiz::Response::Choice(point))
    );
    assert_eq!(
        quiz::parse_response(&q, " Point light "),
        Ok(quiz::Response::Choice(point))
    );
    assert_eq!(
        quiz::parse_response(&q, "direc"),
        Ok(quiz::Response::Choice(directional))
    );
    assert_eq!(quiz::parse_response(&q, "B"), Ok(quiz::Response::Choice(1)));
    // What cannot be read is refused with a hint, not graded.
    for bad in ["", "x", "pa", "sun", "12"] {
        let e = quiz::parse_response(&q, bad).expect_err(bad);
        assert!(!e.to_string().is_empty());
    }
    let n = quiz::generate(5, 1, &[Kind::Numeric]).remove(0);
    assert_eq!(
        quiz::parse_response(&n, "0,25"),
        Ok(quiz::Response::Number(0.25))
    );
    assert!(quiz::parse_response(&n, "a quarter").is_err());
    assert!(quiz::parse_response(&n, "NaN").is_err());
}

#[test]
fn the_terminal_quiz_asks_again_names_its_pictures_and_writes_who_and_which_seed() {
    let csv = crate::util::temp_path("quiz-scores", "csv");
    let pics = crate::util::temp_path("quiz-pictures", "dir");
    let qs = quiz::generate(3, 2, &[Kind::SpotTheBug]);
    let Answer::Choice(right) = qs[0].answer else {
        panic!("a choice");
    };
    let letter = char::from(b'a' + right as u8);
    let args: Vec<&std::ffi::OsStr> = [
        "quiz",
        "--seed",
        "3",
        "--count",
        "2",
        "--kinds",
        "spot-the-bug",
        "--student",
        "Ada Lovelace",
        "--csv",
    ]
    .iter()
    .map(std::ffi::OsStr::new)
    .chain([
        csv.as_os_str(),
        std::ffi::OsStr::new("--pictures"),
        pics.as_os_str(),
    ])
    .collect();
    let (status, text) = crate::util::run_typed(&args, &format!("zzz\n{letter}\nq\n"));
    assert!(status.success(), "{text}");
    assert!(
        text.contains("Try again"),
        "an unreadable entry is asked again:\n{text}"
    );
    assert!(
        text.contains("picture A:") && text.contains("picture B:"),
        "{text}"
    );
    assert!(pics.join("question-1-A.png").is_file() && pics.join("question-1-B.png").is_file());
    let scores = std::fs::read_to_string(&csv).expect("csv");
    let first = scores.lines().nth(1).expect("a row");
    assert!(
        first.starts_with("\"Ada Lovelace\",3,1,spot-the-bug,"),
        "{scores}"
    );
    assert!(
        first.ends_with(",true"),
        "the re-asked question counts the right answer: {scores}"
    );
    let _ = std::fs::remove_file(csv);
    let _ = std::fs::remove_dir_all(pics);
}

#[test]
fn at_least_ten_tasks_ask_for_a_prediction_first_and_none_is_a_free_guess() {
    let lessons = lightlab::io::lesson::builtin_lessons().expect("the built-in lessons load");
    let mut predictions = 0;
    for l in &lessons {
        for (i, step) in l.steps.iter().enumerate() {
            let Some(p) = step.task.as_ref().and_then(|t| t.predict.as_ref()) else {
                continue;
            };
            predictions += 1;
            let value = step
                .predicted_value(lightlab::lesson::TASK_PROBE_SIZE)
                .expect("a probe number")
                .expect("a prediction");
            // Neither 0 nor 1 would pass without thinking.
            assert!(
                !lightlab::lesson::quiz::trivially_guessed(value),
                "{} step {}: {} = {value}",
                l.id,
                i + 1,
                p.quantity
            );
            // The question does not print its answer.
            assert!(
                !p.question.contains(&format!("{value:.2}")),
                "{} step {}: {}",
                l.id,
                i + 1,
                p.question
            );
            // The committed guess is compared with the tool's value.
            let right = step
                .check_prediction(value, lightlab::lesson::TASK_PROBE_SIZE)
                .expect("checked");
            assert!(right.right() && right.said().contains(": right."));
            let delta = 3.0 * right.tolerance + 0.5;
            let off = step
                .check_prediction(value + delta, lightlab::lesson::TASK_PROBE_SIZE)
                .expect("checked");
            assert!(
                !off.right() && off.said().contains(&format!("off by {delta:.4}")),
                "{}",
                off.said()
            );
        }
    }
    assert!(
        predictions >= 10,
        "{predictions} tasks ask for a prediction"
    );
}
