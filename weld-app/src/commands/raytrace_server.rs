//! `weld-app raytrace-server --listen HOST:PORT`: the ray tracer as a separate
//! process (the paper's set-up), answering the weld loop over TCP with the
//! protocol of [`crate::raytrace_tcp::protocol`]. A case uses it with
//! `[raytracing] tracer = "tcp://HOST:PORT"`; results are identical to the
//! in-process tracer for the same seed.

use std::io::Write;
use std::net::TcpListener;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;

use crate::error::AppError;
use crate::raytrace_tcp::server::serve;
use crate::weld::capillary_trace::serve_request;

/// Arguments of `weld-app raytrace-server`.
#[derive(Debug, Clone, Args)]
pub struct RaytraceServerArgs {
    /// Address to listen on, e.g. 127.0.0.1:7878 (port 0 picks a free port).
    #[arg(long, default_value = "127.0.0.1:7878")]
    pub listen: String,
}

/// Runs the server until Ctrl-C.
pub fn run(args: RaytraceServerArgs, out: &mut dyn Write) -> Result<(), AppError> {
    let addr = args.listen.strip_prefix("tcp://").unwrap_or(&args.listen);
    let listener = TcpListener::bind(addr).map_err(|e| AppError::Usage(format!("--listen {addr}: cannot listen: {e}")))?;
    let local = listener.local_addr().map_err(|e| AppError::Usage(format!("--listen {addr}: {e}")))?;
    writeln!(out, "raytrace-server listening on tcp://{local} (Ctrl-C to stop)").map_err(|e| AppError::io("<stdout>", e))?;
    out.flush().map_err(|e| AppError::io("<stdout>", e))?;
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    // A second handler (e.g. in tests) is not an error worth failing for.
    let _ = ctrlc::set_handler(move || s.store(true, Ordering::Relaxed));
    serve(listener, Arc::new(serve_request), stop).map_err(|e| AppError::Usage(format!("raytrace-server: {e}")))
}
