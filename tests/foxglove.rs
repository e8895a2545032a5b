//! The Foxglove scene beside the data topics (read with Foxglove's own libraries), the
//! timeline starting at the first step, and `--foxglove` serving a run live.

mod common;

use common::undulate;
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket, stream::MaybeTlsStream};

/// A short saithe-2d recording with the wake written every 4th step.
fn saithe(out: &Path) {
    let o = undulate(&[
        "run",
        "saithe-2d",
        "--set",
        "time.periods=1",
        "--set",
        "output.wake_every=4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Python `mcap` with Foxglove's protobuf decoder and schema classes lists the scene topics
/// with their `foxglove.*` schemas, decodes every message, finds each scene message equal to
/// the data it draws, on the schedule of that data; and the first message's time is the
/// first chunk's start.
#[test]
fn foxglove_libraries_read_the_scene() {
    let ok = common::python_has("mcap_protobuf") && common::python_has("foxglove_schemas_protobuf");
    if !common::required(ok, "mcap-protobuf-support and foxglove-schemas-protobuf") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.mcap");
    saithe(&out);
    let o = Command::new("python3")
        .args(["tests/python/read_foxglove.py", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for (topic, schema) in [
        ("/scene/body", "foxglove.SceneUpdate"),
        ("/scene/wake", "foxglove.PointCloud"),
        ("/scene/body_frame", "foxglove.FrameTransform"),
    ] {
        assert_eq!(r["schemas"][topic], schema, "{r}");
        assert_eq!(r["differ"][topic], 0, "{topic}: {r}");
    }
    assert_eq!(r["decoded"], r["statistics"], "every message decoded: {r}");
    let n = |t: &str| r["decoded"][t].as_u64().unwrap();
    assert_eq!(n("/scene/body"), n("/body"));
    assert_eq!(n("/scene/body_frame"), n("/body"));
    assert_eq!(n("/scene/wake"), n("/wake"));
    assert!(n("/wake") < n("/body") && n("/wake") > 1, "{r}");
    let first = r["first_message_time"].as_u64().unwrap();
    assert!(first > 0, "{r}");
    assert_eq!(r["first_chunk_start"], first, "{r}");
    assert_eq!(r["statistics_start"], first, "{r}");
    assert_eq!(r["chunk_starts_zero"], 0, "{r}");
}

/// The timeline starts at the first step: no chunk of the file (by the mcap crate's summary)
/// starts before the first message, which is step 1's.
#[test]
fn first_message_time_is_the_first_chunk_start() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.mcap");
    saithe(&out);
    let bytes = std::fs::read(&out).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let mut chunks = summary.chunk_indexes.clone();
    chunks.sort_by_key(|c| c.chunk_start_offset);
    let first = mcap::MessageStream::new(&bytes)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .log_time;
    let stats = summary.stats.expect("statistics");
    assert!(first > 0);
    assert_eq!(chunks[0].message_start_time, first);
    assert_eq!(stats.message_start_time, first);
    assert!(chunks.iter().all(|c| c.message_start_time >= first));
}

/// A run with `--foxglove 127.0.0.1:0`, its stderr drained in a thread; the port it serves.
fn serve(extra: &[&str]) -> (Child, u16) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args(["run", "saithe-2d", "--no-mcap", "--foxglove", "127.0.0.1:0"])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = mpsc::channel();
    let stderr = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(port) = line
                .split("ws://127.0.0.1:")
                .nth(1)
                .and_then(|p| p.split_whitespace().next()?.parse::<u16>().ok())
            {
                let _ = tx.send(port);
            }
        }
    });
    let port = rx
        .recv_timeout(Duration::from_secs(60))
        .expect("the run says where it serves");
    (child, port)
}

/// A Foxglove WebSocket client (protocol foxglove.sdk.v1) on `port`.
fn client(port: u16) -> WebSocket<MaybeTlsStream<TcpStream>> {
    let mut req = format!("ws://127.0.0.1:{port}")
        .into_client_request()
        .unwrap();
    req.headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    tungstenite::connect(req).expect("connects").0
}

/// Subscribes to every advertised channel (subscription id = channel id); returns the topic
/// of each channel id.
fn subscribe_all(
    ws: &mut WebSocket<MaybeTlsStream<TcpStream>>,
) -> std::collections::BTreeMap<u64, String> {
    loop {
        let Message::Text(text) = ws.read().unwrap() else {
            continue;
        };
        let m: serde_json::Value = serde_json::from_str(&text).unwrap();
        if m["op"] != "advertise" {
            continue;
        }
        let channels: std::collections::BTreeMap<u64, String> = m["channels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                (
                    c["id"].as_u64().unwrap(),
                    c["topic"].as_str().unwrap().into(),
                )
            })
            .collect();
        let subs: Vec<serde_json::Value> = channels
            .keys()
            .map(|id| serde_json::json!({"id": id, "channelId": id}))
            .collect();
        let sub = serde_json::json!({"op": "subscribe", "subscriptions": subs});
        ws.send(Message::Text(sub.to_string().into())).unwrap();
        return channels;
    }
}

/// Waits at most `limit` for the child to end; its exit status, or None (then killed).
fn wait_within(child: &mut Child, limit: Duration) -> Option<std::process::ExitStatus> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Some(status) = child.try_wait().unwrap() {
            return Some(status);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    None
}

/// A client connects, subscribes, and receives the scene (a SceneUpdate with the body's
/// midline, decoded with the SDK's own types) and the data topics (JSON) live.
#[test]
fn a_foxglove_client_receives_the_scene_live() {
    use foxglove::Decode;
    let (mut child, port) = serve(&["--set", "time.periods=20"]);
    let mut ws = client(port);
    let topics = subscribe_all(&mut ws);
    let (mut bodies, mut loads) = (0, 0);
    while bodies < 5 || loads < 5 {
        let Message::Binary(b) = ws.read().unwrap() else {
            continue;
        };
        // Message data: opcode 1, subscription id (u32), log time (u64), payload.
        assert_eq!(b[0], 1);
        let sub = u32::from_le_bytes(b[1..5].try_into().unwrap()) as u64;
        let time = u64::from_le_bytes(b[5..13].try_into().unwrap());
        let payload = &b[13..];
        match topics[&sub].as_str() {
            "/scene/body" => {
                let m = foxglove::messages::SceneUpdate::decode(payload).unwrap();
                assert_eq!(m.entities[0].id, "body");
                assert!(m.entities[0].lines[0].points.len() > 10);
                assert!(time > 0);
                bodies += 1;
            }
            "/loads" => {
                let m: serde_json::Value = serde_json::from_slice(payload).unwrap();
                assert_eq!((m["t"].as_f64().unwrap() * 1e9).round() as u64, time);
                loads += 1;
            }
            _ => {}
        }
    }
    drop(ws);
    let _ = child.kill();
    let _ = child.wait();
}

/// A client that subscribes to everything and then never reads does not hold the run: it
/// ends, successfully, in about the time of a run without `--foxglove` (the bound only
/// catches a run held up; timings are `undulate bench`'s).
#[test]
fn a_stalled_foxglove_client_does_not_hold_the_run() {
    let args = ["--set", "time.periods=2"];
    let start = Instant::now();
    let o = undulate(&[&["run", "saithe-2d", "--no-mcap"], &args[..]].concat());
    assert!(o.status.success());
    let alone = start.elapsed();
    let start = Instant::now();
    let (mut child, port) = serve(&args);
    let mut ws = client(port);
    subscribe_all(&mut ws);
    let status = wait_within(&mut child, 4 * alone + Duration::from_secs(20));
    assert!(
        status.is_some_and(|s| s.success()),
        "{status:?} after {:?} (alone: {alone:?})",
        start.elapsed()
    );
    drop(ws);
}

/// Nobody connected: the run ends as it would without `--foxglove`.
#[test]
fn a_run_served_to_nobody_ends() {
    let (mut child, _) = serve(&["--set", "time.periods=1"]);
    let status = wait_within(&mut child, Duration::from_secs(120));
    assert!(status.is_some_and(|s| s.success()), "{status:?}");
}
