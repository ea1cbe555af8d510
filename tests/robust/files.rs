//! Every file a student can be sent is read safely (issue 28).
//!
//! * Not a file: `/dev/zero`, a named pipe (FIFO) and a directory, given as
//!   a scene, as a lesson's scene, as a scene's `obj`, or to `check`, are
//!   refused at once, saying what they are. The binary runs under a
//!   deadline (and a memory ceiling), so a regression fails the test
//!   instead of hanging the suite or filling the memory.
//! * Too large: a sparse 9 MiB scene, and a `/proc` file whose reported
//!   length (0) lies, are refused with the limit in the message.
//! * PNG: the scene chunk is found after the picture data; a bad checksum,
//!   a cut-off file and a compressed scene that inflates past
//!   `MAX_EMBEDDED_SCENE_BYTES` (a "zip bomb") are refused, fast; a PNG's
//!   scene naming `/dev/zero` is refused; `render` on a PNG says to open it.
//! * Text: a byte order mark is dropped (scenes and OBJ files); invalid
//!   UTF-8 is located; an OBJ of only `l` and `p` lines has no faces.
//! * `check DIR` ends on a symbolic link cycle, and says so when a folder
//!   holds no `.toml` file; `render -o DIR` and `-o /dev/full` say why they
//!   cannot write.

use crate::util::{TempFile, root, temp_path};
use lightlab::io::png_scene;
use lightlab::io::read::{
    MAX_EMBEDDED_SCENE_BYTES, MAX_SCENE_BYTES, MIB, PNG_SIGNATURE, read_bytes, read_text,
};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How long one run of the binary may take before the test fails.
const DEADLINE: Duration = Duration::from_secs(30);

/// What one run of the binary did.
pub(super) struct Run {
    pub(super) code: Option<i32>,
    pub(super) stdout: String,
    pub(super) stderr: String,
    pub(super) took: Duration,
}

/// Runs `lightlab ARGS` from the crate root under [`DEADLINE`] and a 2 GiB
/// address-space ceiling (`ulimit -v`): a read that never ends is killed
/// and fails the test rather than hanging it or eating the machine's memory.
pub(super) fn lightlab(args: &[&str]) -> Run {
    let start = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 2097152 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_lightlab"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the lightlab binary starts");
    let drain = |r: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut s = String::new();
            if let Some(mut r) = r {
                let _ = r.read_to_string(&mut s);
            }
            s
        })
    };
    let out = drain(
        child
            .stdout
            .take()
            .map(|r| Box::new(r) as Box<dyn Read + Send>),
    );
    let err = drain(
        child
            .stderr
            .take()
            .map(|r| Box::new(r) as Box<dyn Read + Send>),
    );
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait for lightlab") {
            break s;
        }
        if start.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            panic!("lightlab {args:?} did not finish within {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Run {
        code: status.code(),
        stdout: out.join().expect("stdout"),
        stderr: err.join().expect("stderr"),
        took: start.elapsed(),
    }
}

/// A failure with exit code `code`, no panic, and `expect` on stderr.
#[track_caller]
pub(super) fn assert_fails(r: &Run, code: i32, expect: &str) {
    assert!(
        !r.stderr.contains("panicked"),
        "the binary panicked:\n{}",
        r.stderr
    );
    assert_eq!(
        r.code,
        Some(code),
        "exit code; stdout:\n{}\nstderr:\n{}",
        r.stdout,
        r.stderr
    );
    assert!(
        r.stderr.contains(expect),
        "stderr should contain {expect:?}:\n{}",
        r.stderr
    );
}

/// A fresh directory in the temporary directory, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let p = temp_path(tag, "d");
        std::fs::create_dir_all(&p).expect("create a temporary directory");
        Self(p)
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        // Does not follow symbolic links, so a link cycle inside is fine.
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temporary path")
}

fn text_of(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).expect("a file of the repository")
}

/// `assets/scenes/obj-mesh.toml` with its `obj` replaced by `obj`.
fn scene_with_obj(obj: &str) -> String {
    let text = text_of("assets/scenes/obj-mesh.toml");
    assert!(text.contains("../models/icosahedron.obj"));
    text.replace("../models/icosahedron.obj", obj)
}

// --- PNG chunks written by hand ---------------------------------------------

/// One PNG chunk: length, type, data and the CRC-32 of type and data.
fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut h = crc32fast::Hasher::new();
    h.update(kind);
    h.update(data);
    let mut out = u32::try_from(data.len())
        .expect("a small chunk")
        .to_be_bytes()
        .to_vec();
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    out.extend_from_slice(&h.finalize().to_be_bytes());
    out
}

/// The data of an `iTXt` chunk with Light Lab's keyword: `text` as is, or
/// zlib-compressed `text` when `compressed`.
fn scene_itxt(text: &[u8], compressed: bool) -> Vec<u8> {
    let mut data = png_scene::KEYWORD.as_bytes().to_vec();
    data.extend_from_slice(&[0, u8::from(compressed), 0, 0, 0]);
    if compressed {
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
        z.write_all(text).expect("compress");
        data.extend(z.finish().expect("compress"));
    } else {
        data.extend_from_slice(text);
    }
    data
}

/// The chunks of a PNG file (after the signature), as (type, whole chunk).
fn chunks(png: &[u8]) -> Vec<([u8; 4], Vec<u8>)> {
    assert!(png.starts_with(&PNG_SIGNATURE));
    let mut rest = &png[8..];
    let mut out = Vec::new();
    while !rest.is_empty() {
        let len = u32::from_be_bytes(rest[..4].try_into().expect("4 bytes")) as usize;
        let kind: [u8; 4] = rest[4..8].try_into().expect("4 bytes");
        out.push((kind, rest[..12 + len].to_vec()));
        rest = &rest[12 + len..];
    }
    out
}

/// A 4x4 PNG without a scene, with `extra` chunks inserted before the
/// chunk of type `before` (e.g. after the picture data: before `IEND`).
fn png_with(extra: &[Vec<u8>], before: &[u8; 4]) -> Vec<u8> {
    let plain = TempFile(temp_path("plain", "png"));
    lightlab::io::write_png(&plain.0, 4, 4, &[200u8; 64]).expect("write a PNG");
    let bytes = std::fs::read(&plain.0).expect("read it back");
    let mut out = PNG_SIGNATURE.to_vec();
    for (kind, whole) in chunks(&bytes) {
        if &kind == before {
            for e in extra {
                out.extend_from_slice(e);
            }
        }
        out.extend_from_slice(&whole);
    }
    out
}

fn write_temp(tag: &str, ext: &str, bytes: &[u8]) -> TempFile {
    let f = TempFile(temp_path(tag, ext));
    std::fs::write(&f.0, bytes).expect("write a temporary file");
    f
}

// --- Not a file ---------------------------------------------------------------

#[test]
fn dev_zero_as_a_scene_is_refused_at_once() {
    let out = TempFile(temp_path("zero", "png"));
    let r = lightlab(&["render", "/dev/zero", "-o", s(&out.0), "--size", "8x8"]);
    assert_fails(&r, 1, "/dev/zero:1:1: error: cannot read the file");
    assert!(
        r.stderr.contains("is a device or pipe, not a file"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("hint: "), "{}", r.stderr);
    assert!(!out.0.exists(), "nothing is written");
    let r = lightlab(&["check", "/dev/zero"]);
    assert_fails(
        &r,
        1,
        "is a device or pipe, not a file (a character device)",
    );
    // The library says the same, without opening it.
    let e = read_text(Path::new("/dev/zero"), MAX_SCENE_BYTES, "scene file").expect_err("a device");
    assert!(e.to_string().contains("device or pipe"), "{e}");
}

#[test]
fn dev_zero_as_a_lessons_scene_is_refused() {
    let dir = TempDir::new("lesson-zero");
    let lesson = text_of("lessons/01-illumination-model.toml");
    assert!(lesson.contains("scene = \"default\""));
    let lesson = dir.join("lesson.toml");
    std::fs::write(
        &lesson,
        text_of("lessons/01-illumination-model.toml").replacen(
            "scene = \"default\"",
            "scene = \"/dev/zero\"",
            1,
        ),
    )
    .expect("write the lesson");
    let r = lightlab(&["check", s(&lesson)]);
    assert_fails(&r, 1, "device or pipe, not a file");
    assert!(r.stderr.contains("lesson.toml:"), "located: {}", r.stderr);
}

#[test]
fn dev_zero_as_a_scenes_obj_is_refused_at_its_place() {
    let f = write_temp("obj-zero", "toml", scene_with_obj("/dev/zero").as_bytes());
    let r = lightlab(&["check", s(&f.0)]);
    assert_fails(
        &r,
        1,
        "cannot read \"/dev/zero\": it is a device or pipe, not a file",
    );
    // At the `obj` value's line.
    let line = scene_with_obj("/dev/zero")
        .lines()
        .position(|l| l.contains("/dev/zero"))
        .expect("the obj line")
        + 1;
    assert!(
        r.stderr.contains(&format!("{}:{line}:", f.0.display())),
        "at line {line}: {}",
        r.stderr
    );
}

#[test]
fn a_fifo_as_a_scene_is_refused_without_waiting_for_a_writer() {
    let dir = TempDir::new("fifo");
    let fifo = dir.join("scene.toml");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success(), "mkfifo");
    let out = dir.join("out.png");
    let r = lightlab(&["render", s(&fifo), "-o", s(&out), "--size", "8x8"]);
    assert_fails(&r, 1, "is a device or pipe, not a file (a named pipe)");
    assert!(r.took < Duration::from_secs(10), "took {:?}", r.took);
    // Found in a folder by `check`, too.
    let r = lightlab(&["check", s(&dir.0)]);
    assert_fails(&r, 1, "a named pipe");
    // And as a scene's OBJ.
    let obj = dir.join("model.obj");
    Command::new("mkfifo")
        .arg(&obj)
        .status()
        .expect("mkfifo runs");
    let scene = dir.join("mesh.toml");
    std::fs::write(&scene, scene_with_obj("model.obj")).expect("write");
    let r = lightlab(&["check", s(&scene)]);
    assert_fails(&r, 1, "a named pipe");
}

#[test]
fn a_directory_as_a_scene_is_refused() {
    let dir = TempDir::new("dir-scene");
    let out = TempFile(temp_path("dir-scene", "png"));
    let r = lightlab(&["render", s(&dir.0), "-o", s(&out.0), "--size", "8x8"]);
    assert_fails(&r, 1, "cannot read the file: it is a directory");
    let e = lightlab::io::load_scene(&dir.0).expect_err("a directory");
    assert!(
        e.to_string()
            .contains("hint: give the path of a scene file inside it"),
        "{e}"
    );
}

// --- Too large ----------------------------------------------------------------

#[test]
fn an_oversized_scene_is_refused_with_the_limit() {
    let f = TempFile(temp_path("huge", "toml"));
    // Sparse: 9 MiB long, no disk space used.
    std::fs::File::create(&f.0)
        .and_then(|file| file.set_len(9 * MIB))
        .expect("a sparse file");
    let e = lightlab::io::load_scene(&f.0).expect_err("too large");
    let msg = e.to_string();
    assert!(
        msg.contains(
            "the file is 9.0 MiB; Light Lab reads scene files up to 8 MiB (docs/limits.md)"
        ),
        "{msg}"
    );
    let r = lightlab(&["check", s(&f.0)]);
    assert_fails(&r, 1, "up to 8 MiB");
    // Exactly at the limit is not "over it" (and 8 MiB of zero bytes are
    // read, then found not to be a scene).
    std::fs::File::create(&f.0)
        .and_then(|file| file.set_len(MAX_SCENE_BYTES))
        .expect("a sparse file");
    let e = lightlab::io::load_scene(&f.0).expect_err("not a scene");
    assert!(!e.to_string().contains("up to 8 MiB"), "{e}");
}

#[cfg(target_os = "linux")]
#[test]
fn a_length_that_lies_is_caught_by_the_bounded_read() {
    // /proc files report a length of 0 but have content: the read itself
    // stops one byte past the limit.
    let p = Path::new("/proc/self/status");
    let meta = std::fs::metadata(p).expect("/proc is mounted");
    assert_eq!(meta.len(), 0);
    let e = read_bytes(p, 16, "status file").expect_err("more than 16 bytes");
    assert!(
        e.to_string().contains(
            "the file is more than 16 bytes; Light Lab reads status files up to 16 bytes"
        ),
        "{e}"
    );
    assert!(read_bytes(p, MIB, "status file").is_ok_and(|b| b.len() > 16));
}

// --- PNG ----------------------------------------------------------------------

#[test]
fn a_png_whose_scene_comes_after_the_picture_data_loads() {
    let scene = text_of("assets/scenes/default.toml");
    let png = png_with(
        &[chunk(b"iTXt", &scene_itxt(scene.as_bytes(), false))],
        b"IEND",
    );
    // The scene chunk really is after IDAT.
    let order: Vec<[u8; 4]> = chunks(&png).into_iter().map(|c| c.0).collect();
    let idat = order.iter().position(|k| k == b"IDAT").expect("IDAT");
    let itxt = order.iter().position(|k| k == b"iTXt").expect("iTXt");
    assert!(itxt > idat, "{order:?}");
    let f = write_temp("after-idat", "png", &png);
    let text = png_scene::read(&f.0).expect("readable").expect("a scene");
    assert_eq!(text, scene);
    let r = lightlab(&["check", s(&f.0)]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stdout.contains(": ok"), "{}", r.stdout);
    // Compressed, it loads too.
    let png = png_with(
        &[chunk(b"iTXt", &scene_itxt(scene.as_bytes(), true))],
        b"IDAT",
    );
    let f = write_temp("compressed", "png", &png);
    assert_eq!(
        png_scene::read(&f.0).expect("readable").as_ref(),
        Some(&scene)
    );
}

#[test]
fn a_png_written_by_light_lab_round_trips() {
    let f = TempFile(temp_path("roundtrip", "png"));
    let scene = text_of("assets/scenes/default.toml");
    png_scene::write(&f.0, 4, 4, &[9u8; 64], &scene).expect("write");
    assert_eq!(png_scene::read(&f.0).expect("read"), Some(scene));
    // One without a scene: none, and no error.
    lightlab::io::write_png(&f.0, 4, 4, &[9u8; 64]).expect("write");
    assert_eq!(png_scene::read(&f.0).expect("read"), None);
}

#[test]
fn a_png_with_a_bad_scene_checksum_is_damaged() {
    let scene = text_of("assets/scenes/default.toml");
    let mut c = chunk(b"iTXt", &scene_itxt(scene.as_bytes(), false));
    // One letter of the scene changed after the CRC was computed.
    let at = c.len() - 40;
    c[at] ^= 0x01;
    let f = write_temp("bad-crc", "png", &png_with(&[c], b"IDAT"));
    let e = png_scene::read(&f.0).expect_err("damaged").to_string();
    assert!(
        e.contains("the embedded scene is damaged (its checksum does not match)"),
        "{e}"
    );
    assert!(e.starts_with(&f.0.display().to_string()), "{e}");
}

#[test]
fn a_png_with_a_scene_that_is_not_utf8_is_damaged() {
    let c = chunk(b"iTXt", &scene_itxt(b"[camera]\n\xff\xfe", false));
    let f = write_temp("not-utf8", "png", &png_with(&[c], b"IEND"));
    let e = png_scene::read(&f.0).expect_err("damaged").to_string();
    assert!(
        e.contains("the embedded scene is damaged (it is not UTF-8 text"),
        "{e}"
    );
}

#[test]
fn a_cut_off_png_is_damaged() {
    let scene = text_of("assets/scenes/default.toml");
    let png = png_with(
        &[chunk(b"iTXt", &scene_itxt(scene.as_bytes(), false))],
        b"IEND",
    );
    // Cut in the middle of the scene chunk (after IDAT).
    let f = write_temp("cut", "png", &png[..png.len() - 100]);
    let e = png_scene::read(&f.0).expect_err("cut short").to_string();
    assert!(
        e.contains("damaged PNG: chunk iTXt runs past the end of the file"),
        "{e}"
    );
    // A PNG without a scene cut between two chunks: no IEND. (A scene
    // found before the cut is still returned: its checksum proves it whole.)
    let plain = png_with(&[], b"IEND");
    let f = write_temp("cut", "png", &plain[..plain.len() - 12]);
    let e = png_scene::read(&f.0).expect_err("no IEND").to_string();
    assert!(e.contains("damaged PNG"), "{e}");
    // Not a PNG at all.
    let f = write_temp("not-png", "png", b"[camera]\n");
    let e = png_scene::read(&f.0).expect_err("not a PNG").to_string();
    assert!(e.contains("not a PNG file"), "{e}");
}

#[test]
fn a_png_whose_scene_inflates_past_the_bound_is_refused_fast() {
    // 20 MB of spaces deflate to about 20 KB: a small "zip bomb".
    let spaces = vec![b' '; 20_000_000];
    let data = scene_itxt(&spaces, true);
    assert!(data.len() < 200_000, "{}", data.len());
    assert!(spaces.len() as u64 > MAX_EMBEDDED_SCENE_BYTES);
    let f = write_temp("bomb", "png", &png_with(&[chunk(b"iTXt", &data)], b"IDAT"));
    let start = Instant::now();
    let e = png_scene::read(&f.0)
        .expect_err("over the bound")
        .to_string();
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
    assert!(
        e.contains(
            "the embedded scene is more than 8 MiB when unpacked; \
             Light Lab reads embedded scenes up to 8 MiB"
        ),
        "{e}"
    );
    // The binary says the same, and stops.
    let r = lightlab(&["check", s(&f.0)]);
    assert_fails(&r, 1, "more than 8 MiB when unpacked");
}

#[test]
fn a_pngs_scene_naming_dev_zero_is_refused() {
    let dir = TempDir::new("png-zero");
    let png = png_with(
        &[chunk(
            b"iTXt",
            &scene_itxt(scene_with_obj("/dev/zero").as_bytes(), false),
        )],
        b"IDAT",
    );
    let f = dir.join("picture.png");
    std::fs::write(&f, png).expect("write");
    let r = lightlab(&["check", s(&f)]);
    assert_fails(&r, 1, "cannot read \"/dev/zero\": it is a device or pipe");
    assert!(r.stderr.contains("picture.png:"), "{}", r.stderr);
}

#[test]
fn render_of_a_png_says_to_open_it() {
    let f = TempFile(temp_path("render-png", "png"));
    png_scene::write(
        &f.0,
        4,
        4,
        &[9u8; 64],
        &text_of("assets/scenes/default.toml"),
    )
    .expect("write");
    let out = TempFile(temp_path("render-png-out", "png"));
    let r = lightlab(&["render", s(&f.0), "-o", s(&out.0), "--size", "8x8"]);
    assert_fails(
        &r,
        1,
        &format!(
            "this is a PNG picture; open it with `lightlab open {}`",
            f.0.display()
        ),
    );
    assert!(!r.stderr.contains("text file"), "{}", r.stderr);
    // `check` checks the scene it carries.
    let r = lightlab(&["check", s(&f.0)]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    // A PNG without a scene: said so.
    lightlab::io::write_png(&f.0, 4, 4, &[9u8; 64]).expect("write");
    let r = lightlab(&["check", s(&f.0)]);
    assert_fails(&r, 1, "this PNG carries no scene");
}

// --- Text -----------------------------------------------------------------------

#[test]
fn an_obj_with_a_byte_order_mark_loads() {
    let obj = text_of("assets/models/icosahedron.obj");
    let plain = lightlab::io::obj::parse_obj(&obj).expect("the model");
    let with_bom = lightlab::io::obj::parse_obj(&format!("\u{feff}{obj}")).expect("with a BOM");
    assert_eq!(with_bom, plain);
    assert_eq!(plain.1.len(), 20);
    // From a file a scene names.
    let dir = TempDir::new("obj-bom");
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend_from_slice(obj.as_bytes());
    std::fs::write(dir.join("model.obj"), bytes).expect("write");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, scene_with_obj("model.obj")).expect("write");
    lightlab::io::load_scene(&scene).unwrap_or_else(|e| panic!("loads:\n{e}"));
}

#[test]
fn an_obj_of_only_lines_and_points_has_no_faces() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\nl 1 2\np 1 2 3\np 1\n";
    let e = lightlab::io::obj::parse_obj(text).expect_err("no faces");
    assert_eq!(e.to_string(), "the file has no faces (f lines)");
    // A face among them is kept, alone.
    let (_, t) = lightlab::io::obj::parse_obj(&format!("{text}f 1 2 3\n")).expect("one face");
    assert_eq!(t, vec![[0, 1, 2]]);
    // Named by a scene: refused at the obj value.
    let dir = TempDir::new("obj-lines");
    std::fs::write(dir.join("lines.obj"), text).expect("write");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, scene_with_obj("lines.obj")).expect("write");
    let e = lightlab::io::load_scene(&scene).expect_err("no faces");
    assert!(
        e.to_string().contains("lines.obj: the file has no faces"),
        "{e}"
    );
}

#[test]
fn a_scene_with_a_byte_order_mark_loads_and_bad_utf8_is_located() {
    let text = text_of("tests/fixtures/good.toml");
    let f = write_temp("bom", "toml", format!("\u{feff}{text}").as_bytes());
    lightlab::io::load_scene(&f.0).unwrap_or_else(|e| panic!("loads:\n{e}"));
    // A Latin-1 "é" on line 2, column 4.
    let f = write_temp("latin1", "toml", b"# a\n# c\xe9\n");
    let e = lightlab::io::load_scene(&f.0).expect_err("not UTF-8");
    let d = e.errors().next().expect("one error");
    assert_eq!((d.line, d.col), (2, 4), "{d}");
    assert!(
        d.message
            .contains("not UTF-8 text: byte 7 (counting from 0)"),
        "{d}"
    );
}

// --- check DIR and render -o -----------------------------------------------------

#[cfg(unix)]
#[test]
fn check_of_a_folder_with_a_symlink_cycle_ends() {
    let dir = TempDir::new("cycle");
    std::fs::copy(root().join("tests/fixtures/good.toml"), dir.join("a.toml")).expect("copy");
    std::fs::create_dir(dir.join("sub")).expect("mkdir");
    std::fs::copy(
        root().join("tests/fixtures/good.toml"),
        dir.join("sub/b.toml"),
    )
    .expect("copy");
    // Two links back to the folder, and one from inside up to it.
    std::os::unix::fs::symlink(".", dir.join("self1")).expect("symlink");
    std::os::unix::fs::symlink(&dir.0, dir.join("self2")).expect("symlink");
    std::os::unix::fs::symlink("..", dir.join("sub/up")).expect("symlink");
    let r = lightlab(&["check", s(&dir.0)]);
    assert_eq!(r.code, Some(0), "{}\n{}", r.stdout, r.stderr);
    assert_eq!(
        r.stdout.matches(": ok").count(),
        2,
        "each file once:\n{}",
        r.stdout
    );
}

#[test]
fn check_of_a_folder_without_scenes_says_so() {
    let dir = TempDir::new("empty");
    let r = lightlab(&["check", s(&dir.0)]);
    assert_fails(&r, 2, "no scene or lesson files (.toml) in");
    assert!(r.stderr.contains("hint: "), "{}", r.stderr);
    std::fs::write(dir.join("notes.txt"), "not a scene").expect("write");
    let r = lightlab(&["check", s(&dir.0)]);
    assert_fails(&r, 2, "no scene or lesson files");
}

#[test]
fn render_to_a_directory_says_to_give_a_file_name() {
    let dir = TempDir::new("out-dir");
    let r = lightlab(&[
        "render",
        "assets/scenes/default.toml",
        "-o",
        s(&dir.0),
        "--size",
        "8x8",
    ]);
    assert_fails(&r, 2, "is a directory: give a file name ending in .png");
    assert!(
        !r.stderr.contains("format could not be determined"),
        "{}",
        r.stderr
    );
}

#[cfg(target_os = "linux")]
#[test]
fn render_to_a_full_disk_says_so() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let r = lightlab(&[
        "render",
        "assets/scenes/default.toml",
        "-o",
        "/dev/full",
        "--size",
        "64x64",
    ]);
    assert_fails(
        &r,
        1,
        "/dev/full: cannot write PNG: No space left on device",
    );
    assert!(
        !r.stderr.contains("format could not be determined"),
        "{}",
        r.stderr
    );
}
