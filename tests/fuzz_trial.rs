//! Fuzzing of the C3D, TRC and CSV readers: seeded mutations of the shared files and the
//! committed fixtures; every mutated input must give `Ok` with a consistent trial or a typed
//! error, never a panic.
//!
//! * Always on (CI): a fixed budget of `DEFAULT_CASES` mutated inputs per seed file, from a fixed
//!   seed, so a run is reproducible and a failure names its case.
//! * Long run: `FUZZ_TRIAL_CASES=200000 cargo test -p dualeuler --release --test fuzz_trial`
//!   (`FUZZ_TRIAL_SEED` picks another seed).

use std::path::{Path, PathBuf};

use dualeuler::trial::{Trial, c3d::read_c3d, csv::read_csv, trc::read_trc};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::{RngCore, SeedableRng};

const DEFAULT_CASES: u64 = 150;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn seeds() -> Vec<PathBuf> {
    let shared = root().join("../shared/data");
    let mut files: Vec<PathBuf> = [
        "pyCGM/Movement_trial.c3d",
        "BTKData/FunctionalWalk.c3d",
        "c3d.org/Eb015pr.c3d",
        "ezc3d-testFiles/Qualisys.c3d",
        "ezc3d-testFiles/C3DRotationExample.c3d",
        "opensim-core/markers_walk.trc",
    ]
    .iter()
    .map(|f| shared.join(f))
    .collect();
    let fixtures = root().join("tests/data/markers");
    files.extend(["tiny.c3d", "tiny.trc", "tiny.csv"].map(|f| fixtures.join(f)));
    files
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// One to eight random edits: set a byte (often to 0, 0x7f, 0x80 or 0xff), overwrite a 16-bit
/// word, truncate, insert or delete a run, copy a run elsewhere. Most edits land in the
/// first `hot` bytes (a C3D's header and parameters, a text file's header).
fn mutate(rng: &mut Xoshiro256PlusPlus, bytes: &[u8], hot: usize) -> Vec<u8> {
    let mut b = bytes.to_vec();
    let edits = 1 + rng.next_u32() % 8;
    for _ in 0..edits {
        if b.is_empty() {
            break;
        }
        let span = if rng.next_u32().is_multiple_of(5) {
            b.len()
        } else {
            hot.min(b.len())
        };
        let at = (rng.next_u64() as usize) % span;
        match rng.next_u32() % 7 {
            0 => b[at] = [0x00, 0x7f, 0x80, 0xff][(rng.next_u32() % 4) as usize],
            1 => b[at] = rng.next_u32() as u8,
            2 => {
                let w = (rng.next_u32() as u16).to_le_bytes();
                b[at] = w[0];
                if at + 1 < b.len() {
                    b[at + 1] = w[1];
                }
            }
            3 => b.truncate(at),
            4 => {
                let n = 1 + (rng.next_u32() % 64) as usize;
                b.splice(at..at, std::iter::repeat_n(rng.next_u32() as u8, n));
            }
            5 => {
                let end = (at + 1 + (rng.next_u32() % 64) as usize).min(b.len());
                b.drain(at..end);
            }
            _ => {
                let from = (rng.next_u64() as usize) % b.len();
                let n = (1 + (rng.next_u32() % 32) as usize).min(b.len() - from.max(at));
                let run: Vec<u8> = b[from..from + n].to_vec();
                b[at..at + n].copy_from_slice(&run);
            }
        }
    }
    b
}

fn check(trial: &Trial) {
    let (frames, markers) = (trial.frames(), trial.labels.len());
    assert_eq!(trial.points.len(), frames * markers);
    assert_eq!(trial.subjects.len(), markers);
    assert!(trial.rate_hz.is_finite() && trial.rate_hz > 0.0);
}

#[test]
fn mutated_files_give_a_trial_or_a_typed_error() {
    let cases = env_u64("FUZZ_TRIAL_CASES", DEFAULT_CASES);
    let seed = env_u64("FUZZ_TRIAL_SEED", 1647);
    let mut outcomes = [0u64; 2];
    for (f, path) in seeds().iter().enumerate() {
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        // a C3D's header and parameter section end where its data start (header word 9)
        let hot = match ext {
            "c3d" => (usize::from(u16::from_le_bytes([bytes[16], bytes[17]])).max(2) - 1) * 512,
            _ => 1024,
        };
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ (f as u64) << 32);
        for case in 0..cases {
            let input = mutate(&mut rng, &bytes, hot);
            let result = std::panic::catch_unwind(|| match ext {
                "c3d" => read_c3d(&input),
                "trc" => read_trc(&input),
                _ => read_csv(&input, None).or_else(|_| read_csv(&input, Some(100.0))),
            });
            match result {
                Ok(Ok(trial)) => {
                    check(&trial);
                    outcomes[0] += 1;
                }
                Ok(Err(e)) => {
                    assert!(!e.to_string().is_empty());
                    outcomes[1] += 1;
                }
                Err(_) => panic!(
                    "{} case {case} (seed {seed}) panicked the reader",
                    path.display()
                ),
            }
        }
    }
    eprintln!(
        "fuzz_trial: {} read, {} typed errors",
        outcomes[0], outcomes[1]
    );
    assert_eq!(outcomes.iter().sum::<u64>(), cases * seeds().len() as u64);
    assert!(
        outcomes[1] > 0,
        "no mutation was refused: the mutator does nothing"
    );
}
