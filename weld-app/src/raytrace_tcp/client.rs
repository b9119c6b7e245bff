//! The client side: the weld loop's handle on a remote ray tracer.

use std::io::{self, BufReader, BufWriter};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

use super::protocol::{Message, ProtocolError, TraceReply, TraceRequest, read_message, write_message};

/// A connection to `weld-app raytrace-server`.
#[derive(Debug)]
pub struct RemoteTracer {
    addr: String,
    timeout: Duration,
    reader: BufReader<TcpStream>,
    writer: BufWriter<TcpStream>,
}

/// Parses `tcp://HOST:PORT` (or plain `HOST:PORT`) into `HOST:PORT`.
///
/// ```
/// use weld_app::raytrace_tcp::client::parse_tcp_url;
/// assert_eq!(parse_tcp_url("tcp://127.0.0.1:7000").unwrap(), "127.0.0.1:7000");
/// assert!(parse_tcp_url("http://x:1").is_err());
/// ```
pub fn parse_tcp_url(url: &str) -> Result<String, String> {
    let rest = match url.split_once("://") {
        Some(("tcp", rest)) => rest,
        Some((scheme, _)) => return Err(format!("`{url}`: only tcp://HOST:PORT is supported, not {scheme}://")),
        None => url,
    };
    match rest.rsplit_once(':') {
        Some((host, port)) if !host.is_empty() && port.parse::<u16>().is_ok() => Ok(rest.to_string()),
        _ => Err(format!("`{url}` is not of the form tcp://HOST:PORT")),
    }
}

fn is_timeout(e: &io::Error) -> bool {
    matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut)
}

impl RemoteTracer {
    /// Connects to `addr` (`HOST:PORT` or `tcp://HOST:PORT`); `timeout` bounds the
    /// connection attempt and every reply.
    pub fn connect(addr: &str, timeout: Duration) -> Result<Self, ProtocolError> {
        let addr = parse_tcp_url(addr).map_err(|m| ProtocolError::Connect { addr: addr.to_string(), source: io::Error::other(m) })?;
        let connect_err = |source| ProtocolError::Connect { addr: addr.clone(), source };
        let sock = addr.to_socket_addrs().map_err(connect_err)?.next().ok_or_else(|| connect_err(io::Error::other("no address")))?;
        let stream = TcpStream::connect_timeout(&sock, timeout).map_err(connect_err)?;
        stream.set_read_timeout(Some(timeout)).map_err(connect_err)?;
        stream.set_write_timeout(Some(timeout)).map_err(connect_err)?;
        stream.set_nodelay(true).map_err(connect_err)?;
        let reader = BufReader::new(stream.try_clone().map_err(connect_err)?);
        Ok(RemoteTracer { addr, timeout, reader, writer: BufWriter::new(stream) })
    }

    /// Sends one request and waits for its reply.
    pub fn trace(&mut self, request: &TraceRequest) -> Result<TraceReply, ProtocolError> {
        let timeout = |e: ProtocolError| match e {
            ProtocolError::Io(ref io) if is_timeout(io) => {
                ProtocolError::Timeout { addr: self.addr.clone(), seconds: self.timeout.as_secs_f64() }
            }
            other => other,
        };
        write_message(&mut self.writer, &Message::Request(request.clone())).map_err(|e| timeout(ProtocolError::Io(e)))?;
        match read_message(&mut self.reader).map_err(timeout)? {
            Some(Message::Reply(r)) => {
                if r.absorbed_w.len() != request.triangles.len() {
                    return Err(ProtocolError::Garbage(format!(
                        "reply has {} triangle powers for {} triangles",
                        r.absorbed_w.len(),
                        request.triangles.len()
                    )));
                }
                Ok(r)
            }
            Some(Message::Error(m)) => Err(ProtocolError::Server(m)),
            Some(Message::Request(_)) => Err(ProtocolError::Garbage("the server sent a request".into())),
            None => Err(ProtocolError::Io(io::Error::new(io::ErrorKind::UnexpectedEof, "the server closed the connection"))),
        }
    }
}
