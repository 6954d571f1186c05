//! Load probes of issue #23, each in two sizes: a smoke form that runs with every `cargo test`
//! (seconds; it checks behaviour, not speed) and the full form, `#[ignore]`d, that
//! `scripts/serve-probe.sh` runs alone in its process and whose numbers (RSS, latencies, counts)
//! are reported:
//!
//! - **bodies**: N concurrent large bodies, half of them sent eagerly and half with
//!   `Expect: 100-continue`; every answer is 200 or 503 (the budget), the budget's peak stays
//!   within it, and the process's peak RSS under the bound;
//! - **slow connections**: N half-sent requests are all closed by the timeouts while a normal
//!   client's frames are answered throughout;
//! - **bombs**: four clients post 20000×20000 PNGs while a normal session streams frames; each
//!   bomb is refused, and the session's frames are answered throughout (latency quantiles
//!   printed).
//!
//! - **sessions**: the memory of 256 sessions at the default hidden size (256), empty and after
//!   a frame each (`#[ignore]` only: RSS deltas need a process of their own).
//!
//! The RSS is this test process's (client threads included: they share one copy of each body).

mod common;

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use common::{
    closed_within, create, grey_png, metric, model_with_hidden, noise_png, parse_reply, png, quantile,
    request, rss_kib, settled_metric, start, start_with,
};
use vidloc_serve::{Limits, ServeConfig, Timeouts};

/// Posts `body` as a frame of a fresh session; `expect` waits for `100 Continue` before sending
/// the body. The status, or `None` when the server closed the connection before an answer was
/// read (a refused body still being sent).
fn post_large(addr: SocketAddr, body: &[u8], expect: bool) -> Option<u16> {
    let id = create(addr, &[]);
    let mut stream = TcpStream::connect(addr).ok()?;
    stream.set_read_timeout(Some(Duration::from_secs(120))).ok()?;
    let head = format!(
        "POST /v1/sessions/{id}/frames HTTP/1.1\r\nHost: t\r\nConnection: close\r\nContent-Type: image/png\r\n\
         Content-Length: {}\r\n{}\r\n",
        body.len(),
        if expect { "Expect: 100-continue\r\n" } else { "" }
    );
    stream.write_all(head.as_bytes()).ok()?;
    let mut reader = stream.try_clone().ok()?;
    if expect {
        let mut buf = [0u8; 1024];
        let n = reader.read(&mut buf).ok()?;
        let first = String::from_utf8_lossy(&buf[..n]).into_owned();
        if !first.starts_with("HTTP/1.1 100") {
            return parse_reply(&buf[..n]).map(|r| r.status);
        }
    }
    // Read while writing: a refused body is answered before it is all sent.
    let read = std::thread::spawn(move || {
        let mut out = Vec::new();
        let _ = reader.read_to_end(&mut out);
        out
    });
    let _ = stream.write_all(body);
    let out = read.join().ok()?;
    let text = String::from_utf8_lossy(&out);
    let start = text.rfind("HTTP/1.1 ").unwrap_or(0);
    parse_reply(&out[start..]).map(|r| r.status)
}

/// N concurrent bodies of about `size` bytes under a budget of `budget` bytes.
fn bodies(n: usize, size: usize, budget: usize, rss_bound_mib: u64) {
    let side = ((size / 3) as f64).sqrt() as u32;
    let body = Arc::new(noise_png(side, side, 1));
    let config = ServeConfig {
        max_body_bytes: body.len().next_power_of_two(),
        max_sessions: n + 4,
        limits: Limits {
            memory_budget_bytes: budget,
            ..Limits::default()
        },
        ..ServeConfig::default()
    };
    let server = start(config);
    let addr = server.addr;
    let (rss_before, _) = rss_kib();
    let t = Instant::now();
    let clients: Vec<_> = (0..n)
        .map(|k| {
            let body = body.clone();
            std::thread::spawn(move || post_large(addr, &body, k % 2 == 1))
        })
        .collect();
    let answers: Vec<Option<u16>> = clients.into_iter().map(|c| c.join().unwrap()).collect();
    let seconds = t.elapsed().as_secs_f64();
    let (rss_after, peak) = rss_kib();
    let count = |s: Option<u16>| answers.iter().filter(|&&a| a == s).count();
    let (ok, busy, reset) = (count(Some(200)), count(Some(503)), count(None));
    let budget_peak = metric(addr, "vidloc_memory_peak_bytes");
    eprintln!(
        "bodies: {n} × {} bytes ({side}x{side} PNG) under a budget of {budget} bytes in {seconds:.1} s: \
         {ok} × 200, {busy} × 503, {reset} closed before an answer; budget peak {budget_peak} bytes; \
         RSS {} → {} MiB, peak {} MiB",
        body.len(),
        rss_before / 1024,
        rss_after / 1024,
        peak / 1024
    );
    assert_eq!(ok + busy + reset, n, "only 200 or 503: {answers:?}");
    assert!(ok > 0, "some bodies fit the budget");
    assert!(busy + reset > 0, "{n} bodies do not all fit {budget} bytes");
    assert!(budget_peak <= budget as f64, "{budget_peak} > {budget}");
    assert_eq!(
        settled_metric(addr, "vidloc_memory_in_use_bytes", 0.0),
        0.0,
        "all returned"
    );
    assert!(
        peak / 1024 <= rss_bound_mib,
        "peak RSS {} MiB over {rss_bound_mib} MiB",
        peak / 1024
    );
    let id = create(addr, &[]);
    let r = request(
        addr,
        "POST",
        &format!("/v1/sessions/{id}/frames"),
        &[],
        &png(40, 30, 0),
    );
    assert_eq!(r.status, 200, "still serving: {}", r.body);
}

#[test]
fn smoke_concurrent_bodies_stay_within_the_budget() {
    bodies(32, 256 << 10, 2 << 20, 4096);
}

#[test]
#[ignore = "full-size probe: scripts/serve-probe.sh"]
fn probe_150_concurrent_8_mib_bodies() {
    bodies(150, 8 << 20, Limits::default().memory_budget_bytes, 1024);
}

/// Streams frames of one session until `stop`; the round-trip latencies, ms.
fn stream_frames(addr: SocketAddr, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<Vec<f64>> {
    std::thread::spawn(move || {
        let id = create(addr, &[]);
        let frame = png(40, 30, 3);
        let mut latencies = Vec::new();
        while !stop.load(Ordering::Relaxed) {
            let t = Instant::now();
            let r = request(addr, "POST", &format!("/v1/sessions/{id}/frames"), &[], &frame);
            assert_eq!(r.status, 200, "the normal session is served: {}", r.body);
            latencies.push(t.elapsed().as_secs_f64() * 1e3);
        }
        latencies
    })
}

/// N half-sent requests (heads and bodies) against the timeouts, a normal client streaming.
fn slow_connections(n: usize, timeouts: Timeouts) {
    let server = start(ServeConfig {
        timeouts,
        ..ServeConfig::default()
    });
    let addr = server.addr;
    let stop = Arc::new(AtomicBool::new(false));
    let normal = stream_frames(addr, stop.clone());
    let id = create(addr, &[]);
    let t = Instant::now();
    let mut slow: Vec<TcpStream> = (0..n)
        .filter_map(|k| {
            let mut s = TcpStream::connect(addr).ok()?;
            let partial = if k % 2 == 0 {
                "GET /healthz HTTP/1.1\r\nHost: t\r\nX-Half".to_string()
            } else {
                format!(
                    "POST /v1/sessions/{id}/frames HTTP/1.1\r\nHost: t\r\nContent-Length: 5000\r\n\r\nPNG"
                )
            };
            s.write_all(partial.as_bytes()).ok()?;
            Some(s)
        })
        .collect();
    let opened = slow.len();
    let opened_in = t.elapsed().as_secs_f64();
    let bound = timeouts.idle.max(timeouts.body) + Duration::from_secs(2);
    let closed = slow
        .iter_mut()
        .map(|s| closed_within(s, bound))
        .filter(|&c| c)
        .count();
    let all_closed_in = t.elapsed().as_secs_f64();
    stop.store(true, Ordering::Relaxed);
    let mut latencies = normal.join().unwrap();
    eprintln!(
        "slow connections: {opened} of {n} opened in {opened_in:.1} s, {closed} closed by the timeouts \
         within {all_closed_in:.1} s; the normal session meanwhile: {} frames, p50 {:.1} ms, p99 {:.1} ms, \
         max {:.1} ms",
        latencies.len(),
        quantile(&mut latencies, 0.5),
        quantile(&mut latencies, 0.99),
        quantile(&mut latencies, 1.0),
    );
    assert_eq!(opened, n, "every connection accepted");
    assert_eq!(closed, n, "every slow connection closed");
    assert!(!latencies.is_empty(), "the normal client was served throughout");
}

#[test]
fn smoke_50_slow_connections_are_closed() {
    slow_connections(
        50,
        Timeouts {
            header: Duration::from_secs(2),
            body: Duration::from_millis(800),
            idle: Duration::from_millis(500),
            shutdown: Duration::from_secs(5),
        },
    );
}

#[test]
#[ignore = "full-size probe: scripts/serve-probe.sh (needs ulimit -n above 3000)"]
fn probe_3000_slow_connections() {
    slow_connections(3000, Timeouts::default());
}

/// `bombs` clients post `rounds` PNGs of `side × side` each while a normal session streams
/// (20000²: refused from the header; 6000²: accepted, decoded on the pool).
fn bombs(bombs: usize, rounds: usize, side: u32) {
    let bomb = Arc::new(grey_png(side, side));
    let expected = if u64::from(side).pow(2) > Limits::default().max_pixels {
        413
    } else {
        200
    };
    let server = start(ServeConfig::default());
    let addr = server.addr;
    let (rss_before, _) = rss_kib();
    let stop = Arc::new(AtomicBool::new(false));
    let normal = stream_frames(addr, stop.clone());
    std::thread::sleep(Duration::from_millis(300));
    let posters: Vec<_> = (0..bombs)
        .map(|_| {
            let bomb = bomb.clone();
            std::thread::spawn(move || {
                let id = create(addr, &[]);
                (0..rounds)
                    .map(|_| {
                        let t = Instant::now();
                        let r = request(addr, "POST", &format!("/v1/sessions/{id}/frames"), &[], &bomb);
                        // Large accepted frames may also find the budget spent (503).
                        assert!(r.status == expected || r.status == 503, "{}", r.body);
                        (r.status, t.elapsed().as_secs_f64() * 1e3)
                    })
                    .collect::<Vec<(u16, f64)>>()
            })
        })
        .collect();
    let answers: Vec<(u16, f64)> = posters.into_iter().flat_map(|p| p.join().unwrap()).collect();
    let answered = |status: u16| answers.iter().filter(|a| a.0 == status).count();
    let mut times: Vec<f64> = answers.iter().filter(|a| a.0 == expected).map(|a| a.1).collect();
    stop.store(true, Ordering::Relaxed);
    let mut latencies = normal.join().unwrap();
    let (rss_after, _) = rss_kib();
    eprintln!(
        "bombs: {} posts of a {}-byte {side}x{side} PNG, {} answered {expected} in p50 {:.1} ms, max {:.1} ms \
         ({} × 503: budget); RSS growth {} MiB; the normal session meanwhile: {} frames, p50 {:.1} ms, \
         p99 {:.1} ms",
        answers.len(),
        bomb.len(),
        answered(expected),
        quantile(&mut times, 0.5),
        quantile(&mut times, 1.0),
        answered(503),
        (rss_after.saturating_sub(rss_before)) / 1024,
        latencies.len(),
        quantile(&mut latencies, 0.5),
        quantile(&mut latencies, 0.99),
    );
    assert!(!latencies.is_empty());
}

#[test]
fn smoke_bombs_are_refused_while_a_session_streams() {
    bombs(2, 2, 20_000);
}

#[test]
#[ignore = "full-size probe: scripts/serve-probe.sh"]
fn probe_4_bombs_against_a_normal_session() {
    bombs(4, 25, 20_000);
}

#[test]
#[ignore = "full-size probe: scripts/serve-probe.sh"]
fn probe_4_large_frames_against_a_normal_session() {
    bombs(4, 5, 6_000);
}

#[test]
#[ignore = "full-size probe: scripts/serve-probe.sh"]
fn probe_memory_of_256_sessions() {
    let n = 256;
    let server = start_with(
        ServeConfig {
            max_sessions: n,
            ..ServeConfig::default()
        },
        || model_with_hidden(256),
    );
    let addr = server.addr;
    // One session and frame first, so that one-off allocations are not counted per session.
    let first = create(addr, &[]);
    let frame = png(40, 30, 0);
    assert_eq!(
        request(addr, "POST", &format!("/v1/sessions/{first}/frames"), &[], &frame).status,
        200
    );
    let (base, _) = rss_kib();
    let ids: Vec<String> = (1..n).map(|_| create(addr, &[])).collect();
    let (empty, _) = rss_kib();
    for id in &ids {
        let r = request(addr, "POST", &format!("/v1/sessions/{id}/frames"), &[], &frame);
        assert_eq!(r.status, 200, "{}", r.body);
    }
    let (fed, _) = rss_kib();
    let per = |kib: u64| kib.saturating_sub(base) as f64 / (n - 1) as f64;
    eprintln!(
        "sessions: {} more at hidden size 256: RSS +{} KiB empty ({:.1} KiB each), +{} KiB after a frame \
         each ({:.1} KiB each)",
        n - 1,
        empty.saturating_sub(base),
        per(empty),
        fed.saturating_sub(base),
        per(fed)
    );
    assert!(per(empty) < 100.0, "an empty session costs {:.1} KiB", per(empty));
}
