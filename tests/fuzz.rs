//! Fuzzing on stable Rust (issue 14): a mutation loop with a fixed seed over the MCAP reader
//! path and the case parser. No input may panic, hang or abort. CI runs a few seconds each;
//! the long runs are `--ignored`:
//!
//! ```text
//! UNDULATE_FUZZ_SECS=600 cargo test --release --test fuzz -- --ignored --nocapture
//! ```

mod common;

use std::path::Path;
use std::time::{Duration, Instant};
use undulate::case::{BUILTIN, Case};
use undulate::record::reader::{Item, Recording};

/// xorshift64*: the same inputs every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn budget(default_secs: u64) -> Duration {
    let secs = std::env::var("UNDULATE_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_secs);
    Duration::from_secs(secs)
}

/// A seed recording with many small chunks (20 steps of wagner rewritten with 2 kB
/// chunks), so mutations meet chunk heads, message indexes and the summary often.
fn seed(dir: &Path) -> Vec<u8> {
    let run = dir.join("run.mcap");
    let o = common::undulate(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=0.4",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let small = dir.join("seed.mcap");
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .chunk_size(Some(2048))
        .create(std::io::BufWriter::new(
            std::fs::File::create(&small).unwrap(),
        ))
        .unwrap();
    let mut ids = std::collections::BTreeMap::new();
    Recording::open(&run)
        .unwrap()
        .for_each(|item| {
            match item {
                Item::Metadata(name, map) => w.write_metadata(&mcap::records::Metadata {
                    name: name.into(),
                    metadata: map.clone(),
                })?,
                Item::Channel(c) => {
                    let s = c.schema.as_ref().unwrap();
                    let schema = w.add_schema(&s.name, &s.encoding, &s.data)?;
                    ids.insert(c.id, w.add_channel(schema, &c.topic, "json", &c.metadata)?);
                }
                Item::Message {
                    data,
                    channel,
                    sequence,
                    log_time,
                    publish_time,
                    ..
                } => w.write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: ids[&channel],
                        sequence,
                        log_time,
                        publish_time,
                    },
                    data,
                )?,
            }
            Ok(())
        })
        .unwrap();
    w.finish().unwrap();
    drop(w);
    std::fs::read(&small).unwrap()
}

/// One mutation of `data`: flipped bits, overwritten bytes (random or an interesting
/// length), a cut, a removed, repeated or moved span.
fn mutate(rng: &mut Rng, data: &mut Vec<u8>) {
    const INTERESTING: [u64; 8] = [0, 1, 0x7f, 0xff, 0xffff, 0xffff_ffff, u64::MAX, 1 << 40];
    for _ in 0..1 + rng.below(4) {
        if data.is_empty() {
            data.push(rng.next() as u8);
            continue;
        }
        let at = rng.below(data.len());
        match rng.below(7) {
            0 => data[at] ^= 1 << rng.below(8),
            1 => data[at] = rng.next() as u8,
            2 => {
                let v = INTERESTING[rng.below(INTERESTING.len())].to_le_bytes();
                let n = [1, 2, 4, 8][rng.below(4)];
                for (i, b) in v.iter().take(n).enumerate() {
                    if at + i < data.len() {
                        data[at + i] = *b;
                    }
                }
            }
            3 => data.truncate(at),
            4 => {
                let end = (at + rng.below(4096)).min(data.len());
                data.drain(at..end);
            }
            5 => {
                let end = (at + rng.below(4096)).min(data.len());
                let span: Vec<u8> = data[at..end].to_vec();
                let to = rng.below(data.len());
                data.splice(to..to, span);
            }
            _ => {
                let len = data.len();
                data[at..].rotate_left(rng.below(len - at));
            }
        }
    }
}

/// Every reading entry point on one file; panics are caught and returned.
fn read_all(path: &Path) -> Result<(), String> {
    std::panic::catch_unwind(|| {
        let _ = Recording::scan(path);
        if let Ok(rec) = Recording::open(path) {
            let _ = rec.topics();
            let _ = rec.metadata();
        }
        if let Ok(rec) = Recording::salvage(path) {
            let _ = rec.for_each_message(|_, _, _| Ok(()));
        }
    })
    .map_err(|e| {
        e.downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    })
}

fn fuzz_reader(budget: Duration) {
    let dir = tempfile::tempdir().unwrap();
    let seed = seed(dir.path());
    let path = dir.path().join("mutant.mcap");
    let mut rng = Rng(0x5EED_0F14);
    let started = Instant::now();
    let (mut runs, mut slowest) = (0u64, Duration::ZERO);
    while started.elapsed() < budget {
        let mut data = seed.clone();
        mutate(&mut rng, &mut data);
        std::fs::write(&path, &data).unwrap();
        let t = Instant::now();
        if let Err(msg) = read_all(&path) {
            let keep = dir.path().join("crash.mcap");
            std::fs::copy(&path, &keep).unwrap();
            let _ = dir.keep();
            panic!("input {runs} panicked ({msg}); kept in {}", keep.display());
        }
        let took = t.elapsed();
        slowest = slowest.max(took);
        assert!(took < Duration::from_secs(5), "input {runs} took {took:?}");
        runs += 1;
    }
    println!(
        "MCAP reader: {runs} inputs in {:.0} s, no panic; slowest {:.1} ms (seed {} bytes)",
        started.elapsed().as_secs_f64(),
        slowest.as_secs_f64() * 1e3,
        seed.len()
    );
}

/// Token-level mutations of a case's TOML: numbers replaced by extremes, lines dropped or
/// repeated, values swapped for arrays, strings or nothing; then a byte-level mutation now
/// and then.
fn mutate_case(rng: &mut Rng, text: &str) -> String {
    const VALUES: [&str; 16] = [
        "0",
        "-0.0",
        "1e308",
        "-1e308",
        "1e-300",
        "nan",
        "inf",
        "-inf",
        "18446744073709551615",
        "-1",
        "[1.0]",
        "[]",
        "\"x\"",
        "true",
        "{}",
        "0.15",
    ];
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for _ in 0..1 + rng.below(3) {
        if lines.is_empty() {
            break;
        }
        let i = rng.below(lines.len());
        match rng.below(4) {
            0 | 1 => {
                if let Some((k, _)) = lines[i].split_once('=') {
                    lines[i] = format!("{k}= {}", VALUES[rng.below(VALUES.len())]);
                }
            }
            2 => {
                lines.remove(i);
            }
            _ => {
                let l = lines[i].clone();
                lines.insert(rng.below(lines.len()), l);
            }
        }
    }
    let mut out = lines.join("\n").into_bytes();
    if rng.below(4) == 0 {
        mutate(rng, &mut out);
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn fuzz_cases(budget: Duration) {
    const KEYS: [&str; 10] = [
        "body.N",
        "motion.A",
        "motion.omega",
        "time.dt",
        "time.steps",
        "body.M_b",
        "motion.U",
        "boundary_layer.Re",
        "time.steps_per_period",
        "wake.k",
    ];
    const VALUES: [&str; 10] = [
        "0", "1e308", "1e-300", "nan", "-1", "[1.0]", "20000", "50000000", "0.15", "x",
    ];
    let mut rng = Rng(0xCA5E_0F14);
    let started = Instant::now();
    let (mut runs, mut accepted) = (0u64, 0u64);
    while started.elapsed() < budget {
        let (_, text) = BUILTIN[rng.below(BUILTIN.len())];
        let text = mutate_case(&mut rng, text);
        let sets: Vec<String> = (0..rng.below(3))
            .map(|_| {
                format!(
                    "{}={}",
                    KEYS[rng.below(KEYS.len())],
                    VALUES[rng.below(VALUES.len())]
                )
            })
            .collect();
        let t = Instant::now();
        let result = std::panic::catch_unwind(|| {
            Case::parse(&text, &sets).map(|c| {
                let _ = c.warnings();
                let _ = c.to_toml();
            })
        });
        match result {
            Ok(r) => accepted += u64::from(r.is_ok()),
            Err(_) => panic!("case input {runs} panicked:\n{text}\n--set {sets:?}"),
        }
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "case input {runs} took {:?}:\n{text}",
            t.elapsed()
        );
        runs += 1;
    }
    println!(
        "case parser: {runs} inputs in {:.0} s ({accepted} valid cases), no panic",
        started.elapsed().as_secs_f64()
    );
}

#[test]
fn mcap_reader_survives_mutations() {
    fuzz_reader(budget(3));
}

#[test]
fn case_parser_survives_mutations() {
    fuzz_cases(budget(3));
}

/// The long runs: UNDULATE_FUZZ_SECS each (default 600).
#[test]
#[ignore]
fn long_fuzz() {
    fuzz_reader(budget(600));
    fuzz_cases(budget(600));
}
