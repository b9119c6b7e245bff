//! The server side: `weld-app raytrace-server --listen ADDR`.

use std::io::{BufReader, BufWriter};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use super::TraceService;
use super::protocol::{Message, ProtocolError, read_message, write_message};

/// Serves one connection until the client closes it. Garbage gets an error
/// message back and ends the connection; a failed trace gets an error message
/// and the connection stays open.
pub fn handle_connection(stream: TcpStream, service: &dyn TraceService) -> Result<(), ProtocolError> {
    stream.set_nodelay(true)?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut writer = BufWriter::new(stream);
    loop {
        let msg = match read_message(&mut reader) {
            Ok(Some(m)) => m,
            Ok(None) => return Ok(()),
            Err(e) => {
                let _ = write_message(&mut writer, &Message::Error(e.to_string()));
                return Err(e);
            }
        };
        let answer = match msg {
            Message::Request(req) => match service.trace(&req) {
                Ok(reply) => Message::Reply(reply),
                Err(m) => Message::Error(m),
            },
            _ => Message::Error("expected a trace request".into()),
        };
        write_message(&mut writer, &answer)?;
    }
}

/// Accepts connections on `listener` until `stop` is set, each on its own
/// thread. Returns after `stop` is seen (polled every 20 ms).
pub fn serve(listener: TcpListener, service: Arc<dyn TraceService>, stop: Arc<AtomicBool>) -> std::io::Result<()> {
    listener.set_nonblocking(true)?;
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, peer)) => {
                stream.set_nonblocking(false)?;
                let service = service.clone();
                std::thread::spawn(move || {
                    if let Err(e) = handle_connection(stream, service.as_ref()) {
                        eprintln!("raytrace-server: connection from {peer}: {e}");
                    }
                });
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => return Err(e),
        }
    }
    Ok(())
}
