//! The ray tracer as a separate process over TCP, as in the paper (the SPH code
//! and the ray tracer exchange the capillary mesh and the absorbed power over a
//! TCP/IP connection).
//!
//! * [`protocol`] — the binary message format (documented there, versioned).
//! * [`client::RemoteTracer`] — what the weld loop uses for
//!   `raytracer = "tcp://HOST:PORT"`.
//! * [`server::serve`] — the loop behind `weld-app raytrace-server --listen ADDR`;
//!   it answers requests with any [`TraceService`].
//!
//! The service is a trait so that the protocol is tested without the optics
//! crate and any tracer (ours, or a user's) can sit behind the server.

pub mod client;
pub mod protocol;
pub mod server;

pub use protocol::{ProtocolError, TraceReply, TraceRequest};

/// Something that traces a request (the in-process tracer behind the server).
pub trait TraceService: Send + Sync {
    /// Traces one request. An `Err` is sent back to the client as an error
    /// message (the connection stays open).
    fn trace(&self, request: &TraceRequest) -> Result<TraceReply, String>;
}

impl<F> TraceService for F
where
    F: Fn(&TraceRequest) -> Result<TraceReply, String> + Send + Sync,
{
    fn trace(&self, request: &TraceRequest) -> Result<TraceReply, String> {
        self(request)
    }
}
