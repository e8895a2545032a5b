//! `--foxglove`: the run served live to Foxglove through the Foxglove SDK's WebSocket server,
//! the data topics (JSON) and the scene (protobuf) on the channels of an MCAP recording. It
//! runs detached ([`Detached`], dropping steps when it falls behind), so a slow or silent
//! client never holds the solver; nothing is encoded for a channel nobody subscribes to.

use super::detached::{Detached, WhenFull};
use super::mcap_sink::log_time;
use super::scene::{self, Scene};
use super::topics::Encoding;
use super::{Due, Sink, StepRecord};
use crate::case::Case;
use foxglove::{Context, PartialMetadata, RawChannel, Schema, WebSocketServerHandle};
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

/// The WebSocket server and its channels, in the order of [`Scene::channels`].
pub struct FoxgloveLive {
    /// The context the server and the channels live in: dropped, it closes the channels.
    _context: Arc<Context>,
    server: Option<WebSocketServerHandle>,
    channels: Vec<Arc<RawChannel>>,
    scene: Scene,
}

impl FoxgloveLive {
    /// Starts the server on `addr` (port 0: any free port) and advertises every channel.
    pub fn start(addr: SocketAddr, case: &Case) -> anyhow::Result<Self> {
        let ctx = Context::new();
        let server = ctx
            .websocket_server()
            .name(format!("undulate {}", case.name))
            .bind(addr.ip().to_string(), addr.port())
            .start_blocking()
            .map_err(|e| anyhow::anyhow!("--foxglove {addr}: {e}"))?;
        let scene = Scene::new(case.speed());
        let data = scene::data_schemas(Encoding::Json);
        let channels = scene
            .channels(&data, Encoding::Json)
            .iter()
            .map(|c| {
                ctx.channel_builder(c.topic)
                    .message_encoding(c.message_encoding)
                    .schema(Schema::new(
                        c.schema_name,
                        c.schema_encoding,
                        c.schema.to_vec(),
                    ))
                    .build_raw()
            })
            .collect::<Result<Vec<_>, _>>()?;
        eprintln!(
            "Foxglove: serving on ws://{}:{} (Open connection... in Foxglove)",
            addr.ip(),
            server.port()
        );
        Ok(FoxgloveLive {
            _context: ctx,
            server: Some(server),
            channels,
            scene,
        })
    }
}

impl Sink for FoxgloveLive {
    fn record(&mut self, step: &StepRecord, due: &Due) -> anyhow::Result<()> {
        let channels = &self.channels;
        let meta = || PartialMetadata::with_log_time(log_time(step.t()));
        for (i, data) in self
            .scene
            .messages(step, due, Encoding::Json, |i| channels[i].has_sinks())?
        {
            channels[i].log_with_meta(&data, meta());
        }
        Ok(())
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        if let Some(server) = self.server.take() {
            server.stop().wait_blocking();
        }
        Ok(())
    }
}

/// The live Foxglove sink asked for by `--foxglove ADDR`, on a thread of its own.
pub fn sink(addr: Option<SocketAddr>, case: &Case) -> anyhow::Result<Option<Box<dyn Sink>>> {
    let Some(addr) = addr else {
        return Ok(None);
    };
    let live = FoxgloveLive::start(addr, case)?;
    Ok(Some(Box::new(Detached::new(
        "the Foxglove server",
        Box::new(live),
        WhenFull::Drop,
        Duration::from_secs(8),
    )?)))
}
