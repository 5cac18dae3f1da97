//! Mutation fuzzing of the three loaders that read a user's files: the RON project
//! (`project::Project::from_ron_str`), the glTF/GLB avatar (`body_capsules::Avatar::from_slice`)
//! and the print image import (`pattern::render_print_in` on a PNG or JPEG).
//!
//! Each target starts from real seeds (the RON fixtures in `tests/fixtures` and the default
//! project, the committed avatars in `assets/avatars`, a small PNG and JPEG made here) and applies
//! a few proptest-chosen mutations: bit flips, byte sets, truncations, deletions, duplications,
//! insertions and splices from another seed. A loader must return `Ok` or an error within
//! [`HANG`]; a panic or a hang fails the test with the smallest input proptest shrank it to,
//! written under `target/fuzz-failures/` so it can become a regression test below.
//!
//! `cargo test --test fuzz_loaders` runs a fixed number of cases a target (quick, for CI);
//! `HULA_FUZZ_CASES=20000 cargo test --release --test fuzz_loaders` runs longer (docs/testing.md).

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// Longest a loader may take on one input before it counts as a hang.
const HANG: Duration = Duration::from_secs(20);

/// One edit of a seed's bytes; positions are fractions of the current length.
#[derive(Clone, Debug)]
enum Mutation {
    /// Flip one bit.
    Flip(Index, u8),
    /// Set one byte.
    Set(Index, u8),
    /// Cut the input short.
    Truncate(Index),
    /// Remove up to 64 bytes.
    Delete(Index, u8),
    /// Repeat up to 64 bytes in place.
    Duplicate(Index, u8),
    /// Insert bytes, often the structural characters of the format.
    Insert(Index, Vec<u8>),
    /// Put up to 256 bytes of another seed in place of as many here.
    Splice(Index, Index, Index, u8),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let tokens = prop_oneof![
        Just(b"(".to_vec()),
        Just(b")".to_vec()),
        Just(b"[".to_vec()),
        Just(b"]".to_vec()),
        Just(b"{".to_vec()),
        Just(b"}".to_vec()),
        Just(b",".to_vec()),
        Just(b":".to_vec()),
        Just(b"\"".to_vec()),
        Just(b"1e308".to_vec()),
        Just(b"-1".to_vec()),
        Just(b"4294967295".to_vec()),
        Just(b"NaN".to_vec()),
        Just(b"inf".to_vec()),
        Just(vec![0xff, 0xff, 0xff, 0x7f]),
        proptest::collection::vec(any::<u8>(), 1..8),
    ];
    prop_oneof![
        (any::<Index>(), 0u8..8).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
        any::<Index>().prop_map(Mutation::Truncate),
        (any::<Index>(), 1u8..64).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<Index>(), 1u8..64).prop_map(|(i, n)| Mutation::Duplicate(i, n)),
        (any::<Index>(), tokens).prop_map(|(i, t)| Mutation::Insert(i, t)),
        (any::<Index>(), any::<Index>(), any::<Index>(), any::<u8>())
            .prop_map(|(s, from, to, n)| Mutation::Splice(s, from, to, n)),
    ]
}

/// The byte at `i` of `len`: half the time in the first 4 KiB, where the headers, the glTF JSON
/// chunk and the image headers live (a GLB is mostly vertex data).
fn at(i: &Index, len: usize) -> usize {
    if len == 0 {
        return 0;
    }
    let head = len.min(4096);
    let k = i.index(2 * len);
    if k.is_multiple_of(2) {
        (k / 2) % head
    } else {
        k / 2
    }
}

fn apply(seeds: &[Vec<u8>], seed: &Index, mutations: &[Mutation]) -> Vec<u8> {
    let mut b = seeds[seed.index(seeds.len())].clone();
    for m in mutations {
        let len = b.len();
        match m {
            Mutation::Flip(i, bit) if len > 0 => b[at(i, len)] ^= 1 << bit,
            Mutation::Set(i, v) if len > 0 => b[at(i, len)] = *v,
            Mutation::Truncate(i) => b.truncate(at(i, len + 1)),
            Mutation::Delete(i, n) if len > 0 => {
                let s = at(i, len);
                b.drain(s..(s + *n as usize).min(len));
            }
            Mutation::Duplicate(i, n) if len > 0 => {
                let s = at(i, len);
                let piece = b[s..(s + *n as usize).min(len)].to_vec();
                b.splice(s..s, piece);
            }
            Mutation::Insert(i, t) => {
                let s = at(i, len + 1);
                b.splice(s..s, t.iter().copied());
            }
            Mutation::Splice(other, from, to, n) => {
                let src = &seeds[other.index(seeds.len())];
                if src.is_empty() {
                    continue;
                }
                let f = at(from, src.len());
                let piece = &src[f..(f + *n as usize + 1).min(src.len())];
                let t = at(to, len + 1);
                let end = (t + piece.len()).min(len);
                b.splice(t..end, piece.iter().copied());
            }
            _ => {}
        }
    }
    b
}

/// Cases a target: `HULA_FUZZ_CASES`, else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("HULA_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `load` on mutated seeds; fails on a panic or a hang with the smallest input found.
fn fuzz(name: &str, seeds: Vec<Vec<u8>>, default_cases: u32, load: fn(&[u8]) -> bool) {
    assert!(!seeds.is_empty());
    let config = Config {
        cases: cases(default_cases),
        failure_persistence: None,
        max_shrink_iters: 256,
        ..Config::default()
    };
    // A fixed seed: CI runs the same inputs every time; HULA_FUZZ_SEED explores others.
    let rng_seed: u64 = std::env::var("HULA_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x4855_4c41);
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&rng_seed.to_le_bytes());
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &key);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let strategy = (any::<Index>(), proptest::collection::vec(mutation(), 1..6));
    let (runs, loaded) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let result = runner.run(&strategy, |(seed, mutations)| {
        let input = apply(&seeds, &seed, &mutations);
        runs.fetch_add(1, Ordering::Relaxed);
        let ok = check(&input, load)?;
        loaded.fetch_add(ok as usize, Ordering::Relaxed);
        Ok(())
    });
    println!(
        "{name}: {} inputs, {} of them loaded, the rest refused with an error",
        runs.into_inner(),
        loaded.into_inner()
    );
    if let Err(e) = result {
        let dir = repo().join("target/fuzz-failures");
        std::fs::create_dir_all(&dir).unwrap();
        let file = match &e {
            proptest::test_runner::TestError::Fail(_, (seed, mutations)) => {
                let input = apply(&seeds, seed, mutations);
                let file = dir.join(format!("{name}-{}.bin", input.len()));
                std::fs::write(&file, &input).unwrap();
                file.display().to_string()
            }
            _ => "(none)".into(),
        };
        panic!("{name}: {e}\nsmallest input written to {file}");
    }
}

/// Runs `load` on its own thread: a panic or running past [`HANG`] fails the case.
fn check(input: &[u8], load: fn(&[u8]) -> bool) -> Result<bool, TestCaseError> {
    let (tx, rx) = mpsc::channel();
    let owned = input.to_vec();
    std::thread::spawn(move || {
        let _ = tx.send(std::panic::catch_unwind(|| load(&owned)).ok());
    });
    match rx.recv_timeout(HANG) {
        Ok(Some(loaded)) => Ok(loaded),
        Ok(None) => Err(TestCaseError::fail("the loader panicked")),
        Err(_) => Err(TestCaseError::fail(format!(
            "the loader ran for more than {HANG:?}"
        ))),
    }
}

fn load_project(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(bytes);
    project::Project::from_ron_str(&text, "fuzz.ron").is_ok()
}

fn load_avatar(bytes: &[u8]) -> bool {
    body_capsules::Avatar::from_slice(bytes, None, "fuzz.glb").is_ok()
}

fn load_image(bytes: &[u8]) -> bool {
    // a file of its own a call, removed when `file` drops
    let mut file = tempfile::Builder::new().suffix(".img").tempfile().unwrap();
    file.write_all(bytes).unwrap();
    let spec = pattern::PrintSpec::image(file.path(), [12.0, 12.0]);
    pattern::render_print_in(&spec, 2.0, Path::new(".")).is_ok()
}

fn project_seeds() -> Vec<Vec<u8>> {
    let mut seeds: Vec<Vec<u8>> = std::fs::read_dir(repo().join("tests/fixtures"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    let default = project::Project::default().to_ron_string().unwrap();
    seeds.push(default.into_bytes());
    seeds
}

fn avatar_seeds() -> Vec<Vec<u8>> {
    ["child", "slim"]
        .iter()
        .map(|n| std::fs::read(repo().join(format!("assets/avatars/{n}.glb"))).unwrap())
        .collect()
}

fn image_seeds() -> Vec<Vec<u8>> {
    let img = image::RgbImage::from_fn(16, 12, |x, y| image::Rgb([x as u8 * 16, y as u8 * 20, 90]));
    let mut seeds = Vec::new();
    for format in [image::ImageFormat::Png, image::ImageFormat::Jpeg] {
        let mut bytes = std::io::Cursor::new(Vec::new());
        img.write_to(&mut bytes, format).unwrap();
        seeds.push(bytes.into_inner());
    }
    seeds
}

#[test]
fn the_project_loader_survives_mutated_projects() {
    let seeds = project_seeds();
    for s in &seeds {
        // The seeds themselves load: the mutations start from valid files.
        project::Project::from_ron_str(std::str::from_utf8(s).unwrap(), "seed").unwrap();
    }
    fuzz("project", seeds, 4000, load_project);
}

#[test]
fn the_avatar_loader_survives_mutated_glb() {
    let seeds = avatar_seeds();
    for s in &seeds {
        body_capsules::Avatar::from_slice(s, None, "seed").unwrap();
    }
    fuzz("avatar", seeds, 400, load_avatar);
}

#[test]
fn the_image_import_survives_mutated_png_and_jpeg() {
    let seeds = image_seeds();
    fuzz("image", seeds, 2000, load_image);
}
