//! Readers that verify and recover (issue 14): damaged, truncated, empty, foreign files give
//! every command the same one-line answer and exit code 1, never a hang, an abort or exit 0;
//! `undulate recover` keeps everything readable. Each test reproduces a defect of the earlier
//! reader (noted per test).

mod common;

use common::{python_has, undulate};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use undulate::record::reader::{ReadError, Recording};

/// A 200-step wagner recording in `dir`.
fn recording(dir: &Path) -> PathBuf {
    let out = dir.join("w.mcap");
    let o = undulate(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    out
}

/// (opcode, offset, length) of every top-level record.
fn records(bytes: &[u8]) -> Vec<(u8, usize, u64)> {
    let mut out = Vec::new();
    let mut p = 8;
    while p + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[p + 1..p + 9].try_into().unwrap());
        out.push((bytes[p], p, len));
        if bytes[p] == 0x02 {
            break;
        }
        p += 9 + len as usize;
    }
    out
}

/// The offset and length of the second chunk (messages only: the first holds the schemas and
/// channels too).
fn message_chunk(bytes: &[u8]) -> (usize, u64) {
    let chunks: Vec<_> = records(bytes).into_iter().filter(|r| r.0 == 0x06).collect();
    (chunks[1].1, chunks[1].2)
}

/// Runs the binary, killed (and the test failed) if it takes over 30 s.
fn undulate_within(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(30) {
            child.kill().unwrap();
            panic!("undulate {args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().unwrap()
}

/// Every reading command on `file`: exit code 1, and one and the same line on stderr from
/// all of them (returned); no partial .rrd left.
fn every_command_refuses(file: &Path) -> String {
    let f = file.to_str().unwrap();
    let dir = file.parent().unwrap();
    let rrd = dir.join("refused.rrd");
    let mut commands: Vec<Vec<&str>> = vec![
        vec!["inspect", f],
        vec!["export", f, "--fields", "t,cl"],
        vec!["field", f, "--grid", "-0.5:1.5:0.5,-0.5:0.5:0.5"],
    ];
    if cfg!(feature = "rerun") {
        commands.push(vec!["replay", f, "--rrd", rrd.to_str().unwrap()]);
    }
    let mut said: Option<String> = None;
    for args in commands {
        let o = undulate_within(&args);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?} wrote output");
        match &said {
            None => said = Some(err),
            Some(first) => assert_eq!(&err, first, "{args:?}"),
        }
    }
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains(".rrd"))
        .collect();
    assert!(left.is_empty(), "replay left {left:?}");
    said.unwrap()
}

/// `recover` into `fixed`: exit 0, and the copy opens clean with `counts` messages per topic
/// and the case metadata.
fn recovers(broken: &Path, fixed: &Path, counts: &[(&str, u64)]) {
    let o = undulate_within(&[
        "recover",
        broken.to_str().unwrap(),
        "--out",
        fixed.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    println!("{}", String::from_utf8_lossy(&o.stdout).trim());
    let rec = Recording::open(fixed).unwrap();
    let topics = rec.topics().unwrap();
    // The data topics; the Foxglove scene channels (`/scene/*`) are not the reader's.
    for (topic, n) in counts.iter().filter(|(t, _)| !t.starts_with("/scene/")) {
        assert_eq!(topics[*topic].count, *n, "{topic}");
    }
    let meta = rec.metadata().unwrap();
    assert!(meta["case"]["toml"].contains("name = \"wagner\""));
}

/// One flipped byte in a chunk's declared size: the earlier reader aborted allocating
/// 4.9e18 bytes (exit 134; the issue saw it spin). Now every command says the chunk's size
/// is damaged and that all 200 steps are readable; recover keeps them all.
#[test]
fn a_flipped_byte_in_a_chunk_size_neither_hangs_nor_aborts() {
    let dir = tempfile::tempdir().unwrap();
    let good = recording(dir.path());
    let bytes = std::fs::read(&good).unwrap();
    let (at, _) = message_chunk(&bytes);
    for (name, byte, bit) in [("small", 3, 0x01), ("huge", 6, 0x10)] {
        let mut bad = bytes.clone();
        bad[at + byte] ^= bit;
        let path = dir.path().join(format!("{name}.mcap"));
        std::fs::write(&path, &bad).unwrap();
        let err = every_command_refuses(&path);
        println!("{name}: {err}");
        assert!(
            err.contains(&format!("the chunk at byte {at} declares"))
                && err.contains("200 on /loads"),
            "{err}"
        );
        recovers(
            &path,
            &dir.path().join(format!("{name}.fixed.mcap")),
            &[("/loads", 200), ("/body", 200), ("/wake", 200)],
        );
    }
}

/// A corrupt chunk length that leaves no usable header: no abort (the earlier reader aborted
/// allocating 17.6 TB, exit 134), the damage named, the other chunks readable.
#[test]
fn a_corrupt_chunk_header_is_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let good = recording(dir.path());
    let mut bytes = std::fs::read(&good).unwrap();
    let (at, _) = message_chunk(&bytes);
    // The length and the compressed size both far beyond the file.
    bytes[at + 6] ^= 0x10;
    let name_len = u32::from_le_bytes(bytes[at + 9 + 28..at + 9 + 32].try_into().unwrap());
    bytes[at + 9 + 32 + name_len as usize + 5] ^= 0x10;
    let path = dir.path().join("header.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let err = every_command_refuses(&path);
    println!("{err}");
    assert!(err.contains(&format!("chunk at byte {at}")), "{err}");
    let scan = Recording::scan(&path).unwrap();
    let loads = scan.counts["/loads"];
    assert!((100..200).contains(&loads), "{loads}");
}

/// A flipped byte inside compressed chunk data: the earlier reader never checked CRCs, and
/// 12 of 60 random flips changed a value with exit 0. Now every flip is damage (CRC, corrupt
/// data or a wrong size), and the chunk's messages are not handed out.
#[test]
fn a_flipped_byte_inside_a_chunk_is_caught() {
    let dir = tempfile::tempdir().unwrap();
    let good = recording(dir.path());
    let bytes = std::fs::read(&good).unwrap();
    let (at, len) = message_chunk(&bytes);
    let data_start = at + 9 + 44;
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    for i in 0..60 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let offset = data_start + (state % (len - 60)) as usize;
        let mut bad = bytes.clone();
        bad[offset] ^= 1 << (state >> 61);
        let path = dir.path().join("flip.mcap");
        std::fs::write(&path, &bad).unwrap();
        let e = Recording::open(&path)
            .err()
            .unwrap_or_else(|| panic!("flip {i} at byte {offset} read as a good file"));
        let msg = e.to_string();
        assert!(
            e.downcast_ref::<ReadError>().is_some()
                && ["CRC", "corrupt compressed data", "decompresses to"]
                    .iter()
                    .any(|w| msg.contains(w)),
            "flip {i}: {msg}"
        );
        let scan = Recording::scan(&path).unwrap();
        assert!(scan.counts["/loads"] < 200, "flip {i}: {:?}", scan.counts);
    }
    let path = dir.path().join("flip.mcap");
    let err = every_command_refuses(&path);
    println!("{err}");
}

/// kill -9 in the middle of a run: the earlier inspect printed nothing, export printed the
/// rows and exited 2, replay exited 1 without saying why. Now the recording's path says
/// where the interrupted run left its file; every command reads that as damaged with the
/// readable counts; recover writes them all to a valid, indexed recording with the case.
#[test]
fn a_killed_run_is_recovered() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args(["run", "wagner", "--set", "time.t_end=1000", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(2000));
    child.kill().unwrap();
    child.wait().unwrap();
    let o = undulate(&["inspect", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains(".partial") && err.contains("undulate recover"),
        "{err}"
    );
    let partial = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().ends_with(".partial"))
        .unwrap();
    let err = every_command_refuses(&partial);
    println!("{err}");
    assert!(err.contains("its writer did not finish"), "{err}");
    let scan = Recording::scan(&partial).unwrap();
    let steps = scan.counts["/loads"];
    assert!(steps > 50, "{:?}", scan.counts);
    let counts: Vec<(&str, u64)> = scan.counts.iter().map(|(t, n)| (t.as_str(), *n)).collect();
    recovers(&partial, &out, &counts);
    if python_has("mcap") {
        // Python's indexed reader with CRC validation reads the recovered file.
        let o = Command::new("python3")
            .args([
                "-c",
                "import sys; from mcap.reader import make_reader; \
                 r = make_reader(open(sys.argv[1], 'rb'), validate_crcs=True); \
                 print(sum(1 for _ in r.iter_messages(topics=['/loads'])))",
            ])
            .arg(&out)
            .output()
            .unwrap();
        let n: u64 = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
        assert_eq!(n, steps);
    }
    if cfg!(feature = "rerun") {
        let rrd = dir.path().join("k.rrd");
        let o = undulate(&[
            "replay",
            out.to_str().unwrap(),
            "--rrd",
            rrd.to_str().unwrap(),
        ]);
        assert!(o.status.success());
        assert!(String::from_utf8_lossy(&o.stdout).contains(&format!(
            "replayed {} steps",
            counts.iter().map(|c| c.1).max().unwrap()
        )));
    }
}

/// A file missing its last 37 bytes (the footer and closing magic): the earlier reader gave
/// nothing. Now all 200 steps are readable and recovered.
#[test]
fn a_file_missing_its_footer_is_recovered_whole() {
    let dir = tempfile::tempdir().unwrap();
    let good = recording(dir.path());
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 37]).unwrap();
    let err = every_command_refuses(&cut);
    println!("{err}");
    assert!(
        err.contains("footer") && err.contains("200 on /loads"),
        "{err}"
    );
    recovers(
        &cut,
        &dir.path().join("fixed.mcap"),
        &[
            ("/loads", 200),
            ("/body", 200),
            ("/wake", 200),
            ("/recoil", 200),
        ],
    );
}

/// Empty, non-MCAP and foreign MCAP files: one clear line each, exit 1 (the earlier reader
/// said "failed to fill whole buffer" and, for a foreign MCAP, "expected value at line 1
/// column 1").
#[test]
fn empty_non_mcap_and_foreign_files_say_what_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.mcap");
    std::fs::write(&empty, b"").unwrap();
    let err = every_command_refuses(&empty);
    assert!(err.contains("empty"), "{err}");
    let text = dir.path().join("text.mcap");
    std::fs::write(&text, b"name = \"wagner\"\n").unwrap();
    let err = every_command_refuses(&text);
    assert!(err.contains("not an MCAP file"), "{err}");

    let foreign = dir.path().join("foreign.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&foreign).unwrap(),
    ))
    .unwrap();
    let schema = w
        .add_schema("pkg.Pose", "protobuf", b"\x0a\x05hello")
        .unwrap();
    let channel = w
        .add_channel(schema, "/pose", "protobuf", &Default::default())
        .unwrap();
    for i in 0..10u32 {
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: i,
            log_time: u64::from(i),
            publish_time: u64::from(i),
        };
        w.write_to_known_channel(&header, &[0x08, i as u8]).unwrap();
    }
    w.finish().unwrap();
    drop(w);
    let err = every_command_refuses(&foreign);
    println!("{err}");
    assert!(
        err.contains("not an undulate recording") && err.contains("/pose is protobuf"),
        "{err}"
    );
}

/// A replay that fails part way leaves no .rrd (the earlier code left a partial one): here
/// a JSON recording whose messages have no step.
#[cfg(feature = "rerun")]
#[test]
fn a_failed_replay_leaves_no_rrd() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nostep.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap(),
    ))
    .unwrap();
    let schema = w.add_schema("x", "jsonschema", b"{}").unwrap();
    let channel = w
        .add_channel(schema, "/loads", "json", &Default::default())
        .unwrap();
    let header = mcap::records::MessageHeader {
        channel_id: channel,
        sequence: 1,
        log_time: 1,
        publish_time: 1,
    };
    w.write_to_known_channel(&header, br#"{"cl": 1.0}"#)
        .unwrap();
    w.finish().unwrap();
    drop(w);
    let rrd = dir.path().join("out.rrd");
    let o = undulate(&[
        "replay",
        path.to_str().unwrap(),
        "--rrd",
        rrd.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("no step number"), "{err}");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .filter(|n| n.to_string_lossy().contains(".rrd"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// `recover BROKEN --out BROKEN` refuses (exit 2) and leaves the file as it was.
#[test]
fn recover_never_overwrites_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let good = recording(dir.path());
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 37]).unwrap();
    let c = cut.to_str().unwrap();
    let o = undulate(&["recover", c, "--out", c]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(&cut).unwrap(), &bytes[..bytes.len() - 37]);
    // A good file is copied whole.
    let copy = dir.path().join("copy.mcap");
    let o = undulate(&[
        "recover",
        good.to_str().unwrap(),
        "--out",
        copy.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("nothing was damaged"));
    assert_eq!(
        Recording::open(&copy).unwrap().topics().unwrap()["/loads"].count,
        200
    );
}
