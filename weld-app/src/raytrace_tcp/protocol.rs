//! Binary protocol between the weld (client) and `weld-app raytrace-server`.
//!
//! Every message is one frame, all integers and floats little-endian:
//!
//! | bytes | field |
//! |---|---|
//! | 4 | magic `KHRT` |
//! | 2 | protocol version, u16 (= [`VERSION`]) |
//! | 2 | kind, u16: 1 trace request, 2 trace reply, 3 error |
//! | 8 | payload length in bytes, u64 (at most [`MAX_PAYLOAD_BYTES`]) |
//! | n | payload |
//!
//! **Trace request** payload: `seed` u64; `config_len` u32 and that many bytes of
//! UTF-8 JSON (the trace configuration: beam, scattering, material — its schema
//! belongs to the tracer); `n_vertices` u64 and 3 × f64 per vertex (m);
//! `n_triangles` u64 and 3 × u32 per triangle (vertex indices, counter-clockwise
//! seen from the vapour); then one u8 per triangle: 0 solid, 1 liquid.
//!
//! **Trace reply** payload: `n_triangles` u64 and one f64 per triangle (absorbed
//! power in W); then six f64: power in, absorbed on the walls, absorbed in the
//! vapour, escaped, truncated (all W), and the mean number of reflections per ray.
//!
//! **Error** payload: a UTF-8 message.
//!
//! A client sends requests and reads one reply (or error) per request, on one
//! connection, for as long as it likes.

use std::io::{self, Read, Write};

/// Frame magic.
pub const MAGIC: [u8; 4] = *b"KHRT";
/// Protocol version.
pub const VERSION: u16 = 1;
/// Largest payload accepted (1 GiB): anything larger is treated as garbage.
pub const MAX_PAYLOAD_BYTES: u64 = 1 << 30;

const KIND_REQUEST: u16 = 1;
const KIND_REPLY: u16 = 2;
const KIND_ERROR: u16 = 3;

/// A mesh to trace and how.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TraceRequest {
    /// Seed of the Monte-Carlo streams.
    pub seed: u64,
    /// Trace configuration as JSON text (schema defined by the tracer).
    pub config_json: String,
    /// Vertex positions in m.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Per-triangle state: 0 solid, 1 liquid.
    pub liquid: Vec<u8>,
}

/// The result of a trace.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TraceReply {
    /// Absorbed power per triangle in W.
    pub absorbed_w: Vec<f64>,
    /// Laser power sent in, W.
    pub power_in_w: f64,
    /// Absorbed by the walls (sum of `absorbed_w`), W.
    pub power_absorbed_w: f64,
    /// Absorbed in the vapour (volume scattering albedo < 1), W.
    pub power_vapour_w: f64,
    /// Left the capillary, W.
    pub power_escaped_w: f64,
    /// Lost to truncation (power cut-off, maximum reflections), W.
    pub power_truncated_w: f64,
    /// Mean reflections per ray.
    pub mean_reflections: f64,
}

/// A message on the wire.
#[derive(Clone, Debug, PartialEq)]
pub enum Message {
    /// Client → server.
    Request(TraceRequest),
    /// Server → client.
    Reply(TraceReply),
    /// Server → client: the request failed.
    Error(String),
}

/// What can go wrong on the connection.
#[derive(Debug, thiserror::Error)]
pub enum ProtocolError {
    /// No server listening, or the connection could not be made.
    #[error("cannot reach the ray-trace server at {addr}: {source}; start one with `weld-app raytrace-server --listen {addr}`")]
    Connect {
        /// Address tried.
        addr: String,
        /// OS error.
        source: io::Error,
    },
    /// No answer within the time-out.
    #[error("the ray-trace server at {addr} did not answer within {seconds} s")]
    Timeout {
        /// Address.
        addr: String,
        /// The time-out.
        seconds: f64,
    },
    /// The peer closed the connection or another I/O error occurred.
    #[error("ray-trace connection: {0}")]
    Io(#[from] io::Error),
    /// The bytes received are not a valid frame.
    #[error("ray-trace connection: received garbage: {0}")]
    Garbage(String),
    /// The server answered with an error message.
    #[error("the ray-trace server reported: {0}")]
    Server(String),
}

fn put_u64(b: &mut Vec<u8>, v: u64) {
    b.extend_from_slice(&v.to_le_bytes());
}

/// Serialises a message into one frame.
pub fn encode(msg: &Message) -> Vec<u8> {
    let mut p = Vec::new();
    let kind = match msg {
        Message::Request(r) => {
            put_u64(&mut p, r.seed);
            p.extend_from_slice(&(r.config_json.len() as u32).to_le_bytes());
            p.extend_from_slice(r.config_json.as_bytes());
            put_u64(&mut p, r.vertices.len() as u64);
            for v in &r.vertices {
                for c in v {
                    p.extend_from_slice(&c.to_le_bytes());
                }
            }
            put_u64(&mut p, r.triangles.len() as u64);
            for t in &r.triangles {
                for i in t {
                    p.extend_from_slice(&i.to_le_bytes());
                }
            }
            p.extend_from_slice(&r.liquid);
            KIND_REQUEST
        }
        Message::Reply(r) => {
            put_u64(&mut p, r.absorbed_w.len() as u64);
            for w in &r.absorbed_w {
                p.extend_from_slice(&w.to_le_bytes());
            }
            for v in [r.power_in_w, r.power_absorbed_w, r.power_vapour_w, r.power_escaped_w, r.power_truncated_w, r.mean_reflections] {
                p.extend_from_slice(&v.to_le_bytes());
            }
            KIND_REPLY
        }
        Message::Error(m) => {
            p.extend_from_slice(m.as_bytes());
            KIND_ERROR
        }
    };
    let mut frame = Vec::with_capacity(16 + p.len());
    frame.extend_from_slice(&MAGIC);
    frame.extend_from_slice(&VERSION.to_le_bytes());
    frame.extend_from_slice(&kind.to_le_bytes());
    put_u64(&mut frame, p.len() as u64);
    frame.extend_from_slice(&p);
    frame
}

/// Writes one message.
pub fn write_message(w: &mut impl Write, msg: &Message) -> io::Result<()> {
    w.write_all(&encode(msg))?;
    w.flush()
}

/// A cursor over a payload that reports truncation as garbage.
struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn take(&mut self, n: usize, what: &str) -> Result<&[u8], ProtocolError> {
        if self.b.len() - self.at < n {
            return Err(ProtocolError::Garbage(format!("payload ends inside {what}")));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u64(&mut self, what: &str) -> Result<u64, ProtocolError> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }
    fn u32(&mut self, what: &str) -> Result<u32, ProtocolError> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().expect("4 bytes")))
    }
    fn f64(&mut self, what: &str) -> Result<f64, ProtocolError> {
        Ok(f64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }
    /// A count whose items take `item_bytes` each and must fit in what is left.
    fn count(&mut self, item_bytes: usize, what: &str) -> Result<usize, ProtocolError> {
        let n = self.u64(what)?;
        let left = (self.b.len() - self.at) as u64;
        if n.checked_mul(item_bytes as u64).is_none_or(|bytes| bytes > left) {
            return Err(ProtocolError::Garbage(format!("{what} = {n} does not fit in the payload")));
        }
        Ok(n as usize)
    }
}

/// Decodes a payload of the given kind.
pub fn decode(kind: u16, payload: &[u8]) -> Result<Message, ProtocolError> {
    let mut c = Cursor { b: payload, at: 0 };
    let msg = match kind {
        KIND_REQUEST => {
            let seed = c.u64("seed")?;
            let n = c.u32("config length")? as usize;
            let config_json =
                String::from_utf8(c.take(n, "config")?.to_vec()).map_err(|_| ProtocolError::Garbage("config is not UTF-8".into()))?;
            let nv = c.count(24, "vertex count")?;
            let mut vertices = Vec::with_capacity(nv);
            for _ in 0..nv {
                vertices.push([c.f64("vertex")?, c.f64("vertex")?, c.f64("vertex")?]);
            }
            let nt = c.count(13, "triangle count")?;
            let mut triangles = Vec::with_capacity(nt);
            for _ in 0..nt {
                let t = [c.u32("triangle")?, c.u32("triangle")?, c.u32("triangle")?];
                if t.iter().any(|&i| i as usize >= nv) {
                    return Err(ProtocolError::Garbage(format!("triangle {t:?} refers to a vertex beyond {nv}")));
                }
                triangles.push(t);
            }
            let liquid = c.take(nt, "triangle states")?.to_vec();
            Message::Request(TraceRequest { seed, config_json, vertices, triangles, liquid })
        }
        KIND_REPLY => {
            let n = c.count(8, "triangle count")?;
            let mut absorbed_w = Vec::with_capacity(n);
            for _ in 0..n {
                absorbed_w.push(c.f64("absorbed power")?);
            }
            let mut t = [0.0; 6];
            for v in &mut t {
                *v = c.f64("totals")?;
            }
            Message::Reply(TraceReply {
                absorbed_w,
                power_in_w: t[0],
                power_absorbed_w: t[1],
                power_vapour_w: t[2],
                power_escaped_w: t[3],
                power_truncated_w: t[4],
                mean_reflections: t[5],
            })
        }
        KIND_ERROR => {
            c.at = payload.len();
            Message::Error(String::from_utf8_lossy(payload).into_owned())
        }
        k => return Err(ProtocolError::Garbage(format!("unknown message kind {k}"))),
    };
    if c.at != payload.len() {
        return Err(ProtocolError::Garbage(format!("{} bytes left over after the message", payload.len() - c.at)));
    }
    Ok(msg)
}

/// Reads one message; `Ok(None)` when the peer closed the connection cleanly
/// before a new frame.
pub fn read_message(r: &mut impl Read) -> Result<Option<Message>, ProtocolError> {
    let mut header = [0u8; 16];
    let mut got = 0;
    while got < header.len() {
        match r.read(&mut header[got..]) {
            Ok(0) if got == 0 => return Ok(None),
            Ok(0) => return Err(ProtocolError::Garbage("connection closed inside a frame header".into())),
            Ok(n) => got += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(ProtocolError::Io(e)),
        }
    }
    if header[0..4] != MAGIC {
        return Err(ProtocolError::Garbage(format!("bad magic {:?} (expected \"KHRT\")", String::from_utf8_lossy(&header[0..4]))));
    }
    let version = u16::from_le_bytes([header[4], header[5]]);
    if version != VERSION {
        return Err(ProtocolError::Garbage(format!("protocol version {version}, this build speaks {VERSION}")));
    }
    let kind = u16::from_le_bytes([header[6], header[7]]);
    let len = u64::from_le_bytes(header[8..16].try_into().expect("8 bytes"));
    if len > MAX_PAYLOAD_BYTES {
        return Err(ProtocolError::Garbage(format!("payload of {len} bytes exceeds the {MAX_PAYLOAD_BYTES}-byte limit")));
    }
    let mut payload = vec![0u8; len as usize];
    r.read_exact(&mut payload).map_err(|e| {
        if e.kind() == io::ErrorKind::UnexpectedEof {
            ProtocolError::Garbage("connection closed inside a payload".into())
        } else {
            ProtocolError::Io(e)
        }
    })?;
    decode(kind, &payload).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_request() -> TraceRequest {
        TraceRequest {
            seed: 42,
            config_json: r#"{"power_w": 1000.0}"#.into(),
            vertices: vec![[0.0, 0.0, 0.0], [1e-3, 0.0, 0.0], [0.0, 1e-3, -2e-4]],
            triangles: vec![[0, 1, 2]],
            liquid: vec![1],
        }
    }

    #[test]
    fn request_and_reply_round_trip_bit_exactly() {
        for msg in [
            Message::Request(sample_request()),
            Message::Reply(TraceReply { absorbed_w: vec![1.5, f64::MIN_POSITIVE], power_in_w: 1000.0, ..Default::default() }),
            Message::Error("no material".into()),
        ] {
            let bytes = encode(&msg);
            let back = read_message(&mut bytes.as_slice()).unwrap().unwrap();
            assert_eq!(back, msg);
        }
    }

    #[test]
    fn garbage_is_rejected_with_a_reason() {
        let good = encode(&Message::Request(sample_request()));
        let mut bad_magic = good.clone();
        bad_magic[0] = b'X';
        assert!(read_message(&mut bad_magic.as_slice()).unwrap_err().to_string().contains("bad magic"));
        let mut bad_version = good.clone();
        bad_version[4] = 9;
        assert!(read_message(&mut bad_version.as_slice()).unwrap_err().to_string().contains("version"));
        let truncated = &good[..good.len() - 3];
        assert!(matches!(read_message(&mut &truncated[..]).unwrap_err(), ProtocolError::Garbage(_)));
        let mut huge = good.clone();
        huge[8..16].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(read_message(&mut huge.as_slice()).unwrap_err().to_string().contains("limit"));
        // a triangle index beyond the vertices
        let mut r = sample_request();
        r.triangles[0][2] = 7;
        let e = read_message(&mut encode(&Message::Request(r)).as_slice()).unwrap_err();
        assert!(e.to_string().contains("beyond"), "{e}");
        // a count that lies about the payload size
        let mut lying = encode(&Message::Reply(TraceReply::default()));
        lying[16..24].copy_from_slice(&1_000_000u64.to_le_bytes());
        assert!(read_message(&mut lying.as_slice()).unwrap_err().to_string().contains("does not fit"));
    }

    #[test]
    fn clean_close_is_not_an_error() {
        assert!(read_message(&mut &[][..]).unwrap().is_none());
    }
}
