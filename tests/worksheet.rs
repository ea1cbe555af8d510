//! The worksheet (the lecture's computation at S, step by step): every key
//! agrees with an independent f64 computation from the sheet's own given
//! numbers, every usual mistake is recognised by name, the terminal asks
//! again and goes on from a shown value, and the exports carry every step.

use glam::DVec3;
use lightlab::lesson::worksheet::{self, Mistake, Outcome, Run, Sheet, StepId, Value, Verdict};
use lightlab::scene::{LightKind, Shape};
use std::collections::BTreeSet;

/// The lecture's computation at S, in f64, from the sheet's scene alone
/// (P, Q, S, the surface, the material, the lights), in the lecture's
/// order: the values of the twelve steps.
fn lecture_in_f64(sheet: &Sheet) -> Vec<Value> {
    let scene = &sheet.scene;
    let d = |v: glam::Vec3| v.as_dvec3();
    let s = d(sheet.point());
    let q = d(scene.camera.eye);
    let m = &scene.materials[0];
    let (ka, kd, ks, n) = (
        f64::from(m.ka),
        f64::from(m.kd),
        f64::from(m.ks),
        f64::from(m.n),
    );
    let ia = f64::from(scene.lights[0].intensity);
    let (p, is) = match scene.lights[1].kind {
        LightKind::Point { position, .. } => (d(position), f64::from(scene.lights[1].intensity)),
        _ => panic!("light 1 of a sheet is a point light"),
    };
    let sun_dir = match scene.lights[2].kind {
        LightKind::Directional { direction } => d(direction),
        _ => panic!("light 2 of a sheet is a directional light"),
    };
    let sun_is = f64::from(scene.lights[2].intensity);
    // N from the surface, turned to the eye's side.
    let raw = match &scene.objects[0].shape {
        Shape::Sphere { center, .. } => s - d(*center),
        Shape::Plane { coefficients: k } => {
            DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]))
        }
        Shape::Mesh(mesh) => {
            let [v0, v1, v2] = mesh.corners(0).expect("one triangle");
            (d(v1) - d(v0)).cross(d(v2) - d(v0))
        }
        other => panic!("a sheet's surface is a sphere, plane or triangle, not {other:?}"),
    };
    let mut nn = raw.normalize();
    if nn.dot(q - s) < 0.0 {
        nn = -nn;
    }
    let l = (p - s).normalize();
    let v = (q - s).normalize();
    let r_vec = 2.0 * nn.dot(l) * nn - l;
    let r = r_vec.normalize();
    let cos_theta = nn.dot(l).max(0.0);
    let spec = if nn.dot(l) > 0.0 {
        r.dot(v).max(0.0).powf(n)
    } else {
        0.0
    };
    let ambient = ka * ia;
    let diffuse = kd * is * cos_theta;
    let specular = ks * is * spec;
    // The directional light: L = −d/|d|.
    let l2 = (-sun_dir).normalize();
    let r2 = 2.0 * nn.dot(l2) * nn - l2;
    let d2 = kd * sun_is * nn.dot(l2).max(0.0);
    let s2 = if nn.dot(l2) > 0.0 {
        ks * sun_is * r2.dot(v).max(0.0).powf(n)
    } else {
        0.0
    };
    let i = ambient + diffuse + d2 + specular + s2;
    let byte = (255.0 * i.min(1.0)).round();
    vec![
        Value::Vector(l.to_array()),
        Value::Vector(v.to_array()),
        Value::Vector(nn.to_array()),
        Value::Vector(r_vec.to_array()),
        Value::Vector(r.to_array()),
        Value::Scalar(cos_theta),
        Value::Scalar(spec),
        Value::Scalar(ambient),
        Value::Scalar(diffuse),
        Value::Scalar(specular),
        Value::Scalar(i),
        Value::Scalar(byte),
    ]
}

#[test]
fn every_worksheet_key_agrees_with_an_independent_computation_and_every_mistake_is_named() {
    let mut mistakes_seen = BTreeSet::new();
    let mut surfaces = BTreeSet::new();
    let mut clamp_sheets = 0;
    for seed in 1..=200 {
        let sheet = worksheet::generate(seed);
        assert_eq!(
            sheet,
            worksheet::generate(seed),
            "seed {seed} is reproducible"
        );
        let ids: Vec<StepId> = sheet.steps.iter().map(|s| s.id).collect();
        assert_eq!(ids, StepId::ALL, "the lecture's order");
        surfaces.insert(sheet.scene.objects[0].shape.kind_name());
        let independent = lecture_in_f64(&sheet);
        for (step, want) in sheet.steps.iter().zip(&independent) {
            assert!(
                step.check(want).is_right(),
                "seed {seed}, {}: key {:?}, independent {:?}",
                step.id.symbol(),
                step.answer,
                want
            );
            // The key itself is right; each suspect is named; none is accepted.
            assert_eq!(step.check(&step.answer), Verdict::Right);
            for sus in &step.suspects {
                match step.check(&sus.value) {
                    Verdict::Mistake { mistake, .. } => {
                        assert_eq!(mistake, sus.mistake, "seed {seed} {}", step.id.symbol());
                        mistakes_seen.insert(format!("{mistake:?}"));
                    }
                    other => panic!("seed {seed} {}: {other:?}", step.id.symbol()),
                }
            }
            // No value a student could guess without computing: only the
            // clamped specular factor and term may be 0, and only when
            // R·V < 0 makes them so.
            if let Value::Scalar(x) = step.answer
                && step.id != StepId::Byte
            {
                let zero = step.check(&Value::Scalar(0.0)).is_right();
                let rv = f64::from(sheet.probe.lights[0].r_dot_v);
                let clamped = matches!(step.id, StepId::CosPhiN | StepId::Specular) && rv < 0.0;
                assert!(
                    !zero || clamped,
                    "seed {seed} {}: 0 passes ({x})",
                    step.id.symbol()
                );
                assert!(
                    !step.check(&Value::Scalar(1.0)).is_right(),
                    "seed {seed} {}: 1 passes",
                    step.id.symbol()
                );
            }
        }
        if sheet.probe.lights[0].r_dot_v < 0.0 {
            clamp_sheets += 1;
            let spec = sheet.step(StepId::CosPhiN).expect("a step");
            assert_eq!(spec.answer, Value::Scalar(0.0), "seed {seed}");
            assert!(
                spec.suspects.iter().any(|s| s.mistake == Mistake::NoClamp),
                "seed {seed}: the missing clamp is named"
            );
        }
    }
    for kind in ["sphere", "plane", "mesh"] {
        assert!(surfaces.contains(kind), "{kind} appears: {surfaces:?}");
    }
    assert!(
        (25..=80).contains(&clamp_sheets),
        "about one sheet in four tests the clamp: {clamp_sheets} of 200"
    );
    // The mistakes the issue names, and the rest, each recognised somewhere.
    for m in [
        "LFromLightToS",
        "LNotNormalized",
        "VFromEyeToS",
        "VNotNormalized",
        "NNotNormalized",
        "NReversed",
        "RPlusL",
        "RReversed",
        "RWithoutTwo",
        "RFromUnnormalizedL",
        "NoClamp",
        "NoExponent",
        "NDotLForRDotV",
        "IntensityLeftOut",
        "CoefficientLeftOut",
        "AmbientPerLight",
        "SecondLightLeftOut",
    ] {
        assert!(
            mistakes_seen.contains(m),
            "{m} is recognised: {mistakes_seen:?}"
        );
    }
}

#[test]
fn a_run_goes_on_from_the_correct_value_after_a_wrong_step() {
    let mut run = Run::new(worksheet::generate(5));
    // L, wrong by the usual mistake, then right.
    let l = run.current().expect("a step").clone();
    let Value::Vector(lv) = l.answer else {
        panic!("L is a vector");
    };
    let verdict = run.submit(Value::Vector(lv.map(|c| -c))).expect("graded");
    assert!(
        verdict.message(&l).contains("L points from the light to S"),
        "{verdict:?}"
    );
    assert!(
        !verdict.message(&l).contains(&l.answer.text(l.id)),
        "the feedback on a wrong value does not print the key"
    );
    assert!(run.submit(l.answer).is_some_and(|v| v.is_right()));
    // V: a value no mistake explains gets the step's hint; then shown.
    let v = run.current().expect("a step").clone();
    match run.submit(Value::Vector([9.0, 9.0, 9.0])) {
        Some(Verdict::Wrong { hint }) => assert!(hint.contains("Q − S"), "{hint}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(run.show(), Some(v.answer));
    // Every later step is keyed on the correct values: the keys pass.
    while let Some(step) = run.current().cloned() {
        assert!(run.submit(step.answer).is_some_and(|v| v.is_right()));
    }
    assert!(run.finished());
    assert_eq!(run.records[0].outcome, Outcome::RightLater);
    assert_eq!(run.records[1].outcome, Outcome::Shown);
    assert_eq!(run.count(Outcome::RightFirst), 10);
    assert_eq!(
        run.summary(),
        "10 of 12 steps right at the first try, 1 after another try, 1 shown"
    );
}

#[test]
fn the_terminal_worksheet_names_the_mistake_asks_again_and_goes_on() {
    let sheet = worksheet::generate(3);
    let l = sheet.steps[0].answer;
    let Value::Vector(lv) = l else {
        panic!("L is a vector");
    };
    let wrong = format!("{} {} {}", -lv[0], -lv[1], -lv[2]);
    let right = format!("({:.4}; {:.4}; {:.4})", lv[0], lv[1], lv[2]).replace('.', ",");
    let args: Vec<&std::ffi::OsStr> = ["worksheet", "--seed", "3"]
        .iter()
        .map(std::ffi::OsStr::new)
        .collect();
    let (status, text) =
        crate::util::run_typed(&args, &format!("{wrong}\n{right}\n0.5 0.5\nshow\nquit\n"));
    assert!(status.success(), "{text}");
    for want in [
        "S = (",
        "Step 1 of 12: L, the unit vector from S towards the light",
        "Not yet (L points from the light to S)",
        "Right: L = ",
        "a vector has three components",
        "Step 3 of 12: N",
        "0 of 12 steps right at the first try, 1 after another try, 1 shown",
    ] {
        assert!(text.contains(want), "'{want}' in:\n{text}");
    }
    let v = sheet.steps[1].answer.text(StepId::V);
    assert!(text.contains(&format!("V = {v}")), "show prints V:\n{text}");
}

#[test]
fn worksheet_exports_carry_every_step_and_its_key() {
    let sheets: Vec<Sheet> = (7..10).map(worksheet::generate).collect();
    let md = lightlab::io::worksheet::markdown(&sheets, true);
    let html = lightlab::io::worksheet::html(&sheets, true);
    let gift = lightlab::io::worksheet::gift(&sheets);
    let blank = lightlab::io::worksheet::markdown(&sheets, false);
    for sheet in &sheets {
        for g in &sheet.given {
            assert!(md.contains(g.as_str()), "{g}");
        }
        for step in &sheet.steps {
            let key = step.answer.text(step.id);
            assert!(md.contains(&format!("**{} = {key}**", step.id.symbol())));
            assert!(html.contains(&format!("<b>{} = {key}</b>", step.id.symbol())));
            assert!(!blank.contains(&format!("**{} = {key}**", step.id.symbol())));
        }
    }
    assert!(!blank.contains("Answer key"));
    // Every table row of the Markdown has its three cells (a |P − S| in
    // a prompt would have split the row).
    for line in md
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| #"))
    {
        let cells = line.replace("\\|", "").matches('|').count();
        assert_eq!(cells, 4, "{line}");
    }
    for tag in ["section", "table", "ol", "ul", "li", "tr"] {
        assert_eq!(
            html.matches(&format!("<{tag}>")).count() + html.matches(&format!("<{tag} ")).count(),
            html.matches(&format!("</{tag}>")).count(),
            "<{tag}> balanced"
        );
    }
    // GIFT: one item per number (3 per vector step), each with the key, a
    // wrong-answer feedback where a mistake applies, and balanced braces.
    let items = gift.matches("::Light Lab worksheet").count();
    assert_eq!(items, sheets.len() * (5 * 3 + 7));
    assert!(gift.matches("=%0%").count() >= sheets.len() * 15);
    assert!(gift.contains("#L points from the light to S\\:"));
    for item in gift.split("\n\n").filter(|i| i.starts_with("::")) {
        let open = item.matches('{').count() - item.matches("\\{").count();
        let close = item.matches('}').count() - item.matches("\\}").count();
        assert_eq!((open, close), (1, 1), "{item}");
    }
    // The command line writes the same text.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args([
            "worksheet",
            "export",
            "--format",
            "markdown",
            "--seed",
            "7",
            "--count",
            "3",
        ])
        .output()
        .expect("runs");
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim_end(),
        md.trim_end()
    );
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args(["worksheet", "export", "--format", "pdf"])
        .output()
        .expect("runs");
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("use markdown, html or gift"));
}
