//! The TCP ray-trace protocol on loopback: round trip, server errors, garbage,
//! missing server, time-out.

use std::io::Write;
use std::net::TcpListener;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use weld_app::raytrace_tcp::client::RemoteTracer;
use weld_app::raytrace_tcp::protocol::{ProtocolError, TraceReply, TraceRequest};
use weld_app::raytrace_tcp::{TraceService, server};

/// A deterministic stand-in tracer: each triangle absorbs seed-scaled power
/// proportional to its area.
fn area_service(req: &TraceRequest) -> Result<TraceReply, String> {
    if req.config_json.contains("fail") {
        return Err("material `Unobtainium` unknown".into());
    }
    let absorbed_w: Vec<f64> = req
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| req.vertices[i as usize]);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
            0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() * req.seed as f64
        })
        .collect();
    let total = absorbed_w.iter().sum();
    Ok(TraceReply { absorbed_w, power_in_w: total, power_absorbed_w: total, ..Default::default() })
}

fn start(service: Arc<dyn TraceService>) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    std::thread::spawn(move || server::serve(listener, service, Arc::new(AtomicBool::new(false))));
    addr
}

fn request(seed: u64, config: &str) -> TraceRequest {
    TraceRequest {
        seed,
        config_json: config.into(),
        vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]],
        triangles: vec![[0, 1, 2], [0, 1, 3]],
        liquid: vec![0, 1],
    }
}

#[test]
fn remote_result_equals_in_process_result_over_several_calls() {
    let addr = start(Arc::new(area_service));
    let mut client = RemoteTracer::connect(&format!("tcp://{addr}"), Duration::from_secs(5)).unwrap();
    for seed in [1, 2, 3] {
        let req = request(seed, "{}");
        let remote = client.trace(&req).unwrap();
        let local = area_service(&req).unwrap();
        assert_eq!(remote, local);
    }
}

#[test]
fn server_side_errors_reach_the_client_and_the_connection_survives() {
    let addr = start(Arc::new(area_service));
    let mut client = RemoteTracer::connect(&addr, Duration::from_secs(5)).unwrap();
    let e = client.trace(&request(1, "fail")).unwrap_err();
    assert!(matches!(e, ProtocolError::Server(ref m) if m.contains("Unobtainium")), "{e}");
    assert!(client.trace(&request(1, "{}")).is_ok());
}

#[test]
fn missing_server_gives_a_clear_error() {
    // bind then drop to get a free port with nobody listening
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let e = RemoteTracer::connect(&format!("tcp://127.0.0.1:{port}"), Duration::from_secs(2)).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("cannot reach the ray-trace server") && msg.contains("weld-app raytrace-server --listen"), "{msg}");
}

#[test]
fn garbage_answer_is_reported() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    std::thread::spawn(move || {
        let (mut s, _) = listener.accept().unwrap();
        let mut buf = [0u8; 64];
        let _ = std::io::Read::read(&mut s, &mut buf);
        s.write_all(b"HTTP/1.1 400 Bad Request\r\n\r\n").unwrap();
    });
    let mut client = RemoteTracer::connect(&addr, Duration::from_secs(5)).unwrap();
    let e = client.trace(&request(1, "{}")).unwrap_err();
    assert!(matches!(e, ProtocolError::Garbage(ref m) if m.contains("bad magic")), "{e}");
}

#[test]
fn silent_server_times_out() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    std::thread::spawn(move || {
        let (_s, _) = listener.accept().unwrap();
        std::thread::sleep(Duration::from_secs(3));
    });
    let mut client = RemoteTracer::connect(&addr, Duration::from_millis(300)).unwrap();
    let e = client.trace(&request(1, "{}")).unwrap_err();
    assert!(matches!(e, ProtocolError::Timeout { .. }), "{e}");
}
