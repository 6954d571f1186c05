//! The service's protocol details and limits (issue #23): a JSON error body for every status
//! (405, 414, 431 too), the media type, timestamps, long ids, frames below the model input,
//! `Content-Length` refused before reading, a decompression bomb refused from its header, the
//! memory budget, the body/idle/header timeouts and the shutdown deadline.

mod common;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use common::{closed_within, create, grey_png, json, metric, png, raw, request, settled_metric, start};
use vidloc_serve::{Limits, ServeConfig, Timeouts};

/// A multipart/form-data body (boundary `x`) of the named parts.
fn form_data(parts: &[(&str, &[u8])]) -> Vec<u8> {
    let mut body = Vec::new();
    for (name, bytes) in parts {
        body.extend_from_slice(
            format!("--x\r\nContent-Disposition: form-data; name=\"{name}\"\r\n\r\n").as_bytes(),
        );
        body.extend_from_slice(bytes);
        body.extend_from_slice(b"\r\n");
    }
    body.extend_from_slice(b"--x--\r\n");
    body
}

/// Asserts a one-line JSON error with `status` whose message contains `message`.
fn assert_error(r: &common::Reply, status: u16, message: &str, what: &str) {
    assert_eq!(r.status, status, "{what}: {}", r.body);
    assert!(
        r.headers.contains("content-type: application/json"),
        "{what}: {}",
        r.headers
    );
    let error = json(r)["error"].as_str().unwrap_or_default().to_string();
    assert!(error.contains(message), "{what}: {error}");
    assert!(!r.body.trim().contains('\n'), "{what}: one line");
}

#[test]
fn every_error_status_has_a_json_body() {
    let server = start(ServeConfig::default());
    let addr = server.addr;
    let r = request(addr, "GET", "/v1/sessions", &[], b"");
    assert_error(&r, 405, "method not allowed", "GET on a POST route");
    assert!(r.headers.contains("allow: post"), "{}", r.headers);
    assert_error(
        &request(addr, "PUT", "/healthz", &[], b""),
        405,
        "method not allowed",
        "PUT /healthz",
    );
    let long = format!("/v1/sessions/{}/frames", "a".repeat(10_000));
    assert_error(
        &request(addr, "POST", &long, &[], b""),
        414,
        "request target",
        "10 kB path",
    );
    let big = "x".repeat(40_000);
    let r = request(addr, "GET", "/healthz", &[("X-Padding", &big)], b"");
    assert_error(&r, 431, "request headers", "40 kB header");
    let many: Vec<(String, String)> = (0..200).map(|k| (format!("X-H{k}"), "v".into())).collect();
    let many: Vec<(&str, &str)> = many.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    let r = request(addr, "GET", "/healthz", &many, b"");
    assert_eq!(r.status, 200, "200 small headers pass: {}", r.body);
    assert_eq!(
        request(addr, "GET", "/healthz", &[], b"").status,
        200,
        "still serving"
    );
    assert!(metric(addr, "vidloc_client_errors_total") >= 4.0);
}

/// What is sent (name, path, headers, body) and the expected status and message.
type Case<'a> = (&'a str, String, Vec<(&'a str, &'a str)>, Vec<u8>, u16, &'a str);

#[test]
fn frames_are_checked_before_they_reach_the_model() {
    let server = start(ServeConfig::default());
    let addr = server.addr;
    let id = create(addr, &[]);
    let frames = format!("/v1/sessions/{id}/frames");
    let good = png(40, 30, 1);
    for media in [
        "image/png",
        "image/jpeg",
        "application/octet-stream",
        "IMAGE/PNG; x=y",
    ] {
        let r = request(addr, "POST", &frames, &[("Content-Type", media)], &good);
        assert_eq!(r.status, 200, "{media}: {}", r.body);
    }
    // The colour image as the part `color` of a multipart body (how RGB-D frames come) works
    // for an RGB run too; a depth part it does not read is ignored.
    let r = request(
        addr,
        "POST",
        &frames,
        &[("Content-Type", "multipart/form-data; boundary=x")],
        &form_data(&[("color", &good), ("depth", b"not read")]),
    );
    assert_eq!(r.status, 200, "multipart: {}", r.body);
    let long_id = "f".repeat(4000);
    let cases: Vec<Case> = vec![
        (
            "text/plain",
            frames.clone(),
            vec![("Content-Type", "text/plain")],
            good.clone(),
            415,
            "not accepted",
        ),
        (
            "a PNG sent as a multipart body",
            frames.clone(),
            vec![("Content-Type", "multipart/form-data; boundary=x")],
            good.clone(),
            400,
            "bad multipart body",
        ),
        (
            "a multipart body with an unknown part",
            frames.clone(),
            vec![("Content-Type", "multipart/form-data; boundary=x")],
            form_data(&[("thumbnail", &good)]),
            400,
            "unknown part",
        ),
        (
            "a multipart body without a colour part",
            frames.clone(),
            vec![("Content-Type", "multipart/form-data; boundary=x")],
            form_data(&[]),
            422,
            "no colour image",
        ),
        (
            "negative timestamp",
            format!("{frames}?timestamp=-1"),
            vec![],
            good.clone(),
            400,
            "≥ 0",
        ),
        (
            "infinite timestamp",
            format!("{frames}?timestamp=1e400"),
            vec![],
            good.clone(),
            400,
            "finite",
        ),
        (
            "NaN timestamp",
            format!("{frames}?timestamp=NaN"),
            vec![],
            good.clone(),
            400,
            "finite",
        ),
        (
            "32x24 is the input",
            frames.clone(),
            vec![],
            png(31, 24, 0),
            422,
            "smaller than the model input 32x24",
        ),
        (
            "tiny frame",
            frames.clone(),
            vec![],
            png(16, 12, 0),
            422,
            "is 16x12, smaller",
        ),
        (
            "unknown long id",
            format!("/v1/sessions/{long_id}/frames"),
            vec![],
            good.clone(),
            404,
            "unknown session fff",
        ),
        (
            "bmp",
            frames.clone(),
            vec![],
            b"BM\x00\x00\x00\x00".to_vec(),
            400,
            "undecodable image",
        ),
    ];
    for (what, path, headers, body, status, message) in cases {
        let r = request(addr, "POST", &path, &headers, &body);
        assert_error(&r, status, message, what);
        assert!(
            r.body.len() < 300,
            "{what}: the id is not echoed whole ({} bytes)",
            r.body.len()
        );
        assert_eq!(
            request(addr, "POST", &frames, &[], &good).status,
            200,
            "after {what}"
        );
    }
    // Timestamps never decrease within a session; equal ones are fine; another session is free.
    let at = |t: &str| request(addr, "POST", &format!("{frames}?timestamp={t}"), &[], &good);
    assert_eq!(at("5").status, 200);
    assert_eq!(at("5").status, 200);
    assert_error(&at("4.5"), 400, "must not decrease", "decreasing timestamp");
    assert_eq!(at("6").status, 200, "the refused frame changed nothing");
    let other = create(addr, &[]);
    let r = request(
        addr,
        "POST",
        &format!("/v1/sessions/{other}/frames?timestamp=0"),
        &[],
        &good,
    );
    assert_eq!(r.status, 200, "{}", r.body);
    let r = request(addr, "POST", &frames, &[], &good);
    assert_eq!(r.status, 200, "no timestamp after 6 s: {}", r.body);
}

#[test]
fn oversized_bodies_and_images_are_refused_before_reading_or_decoding() {
    let server = start(ServeConfig {
        max_body_bytes: 1 << 20,
        ..ServeConfig::default()
    });
    let addr = server.addr;
    let id = create(addr, &[]);
    let head = format!(
        "POST /v1/sessions/{id}/frames HTTP/1.1\r\nHost: t\r\nContent-Type: image/png\r\nContent-Length: 99999999999\r\n\r\n"
    );
    let t = Instant::now();
    let r = raw(addr, head.as_bytes()).expect("an answer without the body");
    assert_error(&r, 413, "declared 99999999999 bytes", "declared length");
    assert!(r.headers.contains("connection: close"), "{}", r.headers);
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "answered without waiting for the body"
    );
    // A 20000×20000 PNG (a few hundred KB): refused from its header, nothing decoded.
    let bomb = grey_png(20_000, 20_000);
    assert!(bomb.len() < 1 << 20, "{} bytes", bomb.len());
    eprintln!("a 20000x20000 PNG of {} bytes", bomb.len());
    let r = request(addr, "POST", &format!("/v1/sessions/{id}/frames"), &[], &bomb);
    assert_error(
        &r,
        413,
        "20000x20000 = 400000000 pixels, over the limit of 40000000",
        "bomb",
    );
    let ok = request(
        addr,
        "POST",
        &format!("/v1/sessions/{id}/frames"),
        &[],
        &png(40, 30, 0),
    );
    assert_eq!(ok.status, 200, "{}", ok.body);
    assert_eq!(
        settled_metric(addr, "vidloc_memory_in_use_bytes", 0.0),
        0.0,
        "everything returned"
    );
    assert_eq!(metric(addr, "vidloc_memory_budget_bytes"), (256u64 << 20) as f64);
}

#[test]
fn a_smaller_pixel_limit_is_applied() {
    let server = start(ServeConfig {
        limits: Limits {
            max_pixels: 40 * 30 - 1,
            ..Limits::default()
        },
        ..ServeConfig::default()
    });
    let id = create(server.addr, &[]);
    let r = request(
        server.addr,
        "POST",
        &format!("/v1/sessions/{id}/frames"),
        &[],
        &png(40, 30, 0),
    );
    assert_error(
        &r,
        413,
        "over the limit of 1199 (--max-pixels)",
        "40x30 over 1199 px",
    );
}

#[test]
fn a_slow_body_gets_408_and_stalled_connections_are_closed() {
    let timeouts = Timeouts {
        header: Duration::from_millis(1500),
        body: Duration::from_millis(400),
        idle: Duration::from_millis(300),
        shutdown: Duration::from_secs(5),
    };
    let server = start(ServeConfig {
        timeouts,
        ..ServeConfig::default()
    });
    let addr = server.addr;
    let id = create(addr, &[]);
    // Half a body, then nothing: 408 at the body timeout, and the connection is closed.
    let mut slow = TcpStream::connect(addr).unwrap();
    let head = format!("POST /v1/sessions/{id}/frames HTTP/1.1\r\nHost: t\r\nContent-Length: 1000\r\n\r\n");
    slow.write_all(head.as_bytes()).unwrap();
    slow.write_all(&[0u8; 10]).unwrap();
    slow.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let mut out = Vec::new();
    let t = Instant::now();
    let _ = slow.read_to_end(&mut out);
    let r = common::parse_reply(&out).expect("a 408");
    assert_error(&r, 408, "--body-timeout", "slow body");
    assert!(t.elapsed() < Duration::from_secs(3), "{:?}", t.elapsed());
    // Half a head, then nothing: closed by the idle timeout.
    let mut stalled = TcpStream::connect(addr).unwrap();
    stalled.write_all(b"GET /healthz HTTP/1.1\r\nHost:").unwrap();
    assert!(
        closed_within(&mut stalled, Duration::from_secs(3)),
        "a stalled head is closed"
    );
    // A head trickled a byte at a time (never idle): closed by the header timeout.
    let mut trickle = TcpStream::connect(addr).unwrap();
    let t = Instant::now();
    let mut closed = false;
    for b in b"GET /healthz HTTP/1.1\r\nX-Slow: ".iter().cycle().take(100) {
        if trickle.write_all(&[*b]).is_err() || closed_within(&mut trickle, Duration::from_millis(100)) {
            closed = true;
            break;
        }
    }
    assert!(closed, "a trickled head is closed");
    assert!(
        t.elapsed() >= Duration::from_millis(1000),
        "by the header timeout: {:?}",
        t.elapsed()
    );
    // An idle keep-alive connection is closed after its answer.
    let mut idle = TcpStream::connect(addr).unwrap();
    idle.write_all(b"GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n")
        .unwrap();
    let mut buf = [0u8; 512];
    let n = idle.read(&mut buf).unwrap();
    assert!(String::from_utf8_lossy(&buf[..n]).contains("200 OK"));
    assert!(
        closed_within(&mut idle, Duration::from_secs(3)),
        "an idle connection is closed"
    );
    assert!(metric(addr, "vidloc_idle_closed_total") >= 2.0);
}

#[test]
fn shutdown_closes_a_partial_request_at_the_deadline() {
    let server = start(ServeConfig {
        timeouts: Timeouts {
            header: Duration::from_secs(60),
            body: Duration::from_secs(60),
            idle: Duration::from_secs(60),
            shutdown: Duration::from_millis(500),
        },
        ..ServeConfig::default()
    });
    let id = create(server.addr, &[]);
    let mut partial = TcpStream::connect(server.addr).unwrap();
    let head = format!("POST /v1/sessions/{id}/frames HTTP/1.1\r\nHost: t\r\nContent-Length: 1000\r\n\r\n");
    partial.write_all(head.as_bytes()).unwrap();
    partial.write_all(&[0u8; 10]).unwrap();
    let mut half = TcpStream::connect(server.addr).unwrap();
    half.write_all(b"GET /healthz HTTP/1.1\r\n").unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let took = server.stop();
    assert!(
        took < Duration::from_secs(3),
        "stopped in {took:?} with partial requests open"
    );
    assert!(closed_within(&mut partial, Duration::from_secs(1)));
    assert!(closed_within(&mut half, Duration::from_secs(1)));
}

#[test]
fn a_frame_larger_than_the_whole_memory_budget_is_413_not_503() {
    let server = start(ServeConfig {
        max_body_bytes: 32 << 10,
        limits: Limits {
            memory_budget_bytes: 64 << 10,
            ..Limits::default()
        },
        ..ServeConfig::default()
    });
    let id = create(server.addr, &[]);
    let frames = format!("/v1/sessions/{id}/frames");
    let r = request(server.addr, "POST", &frames, &[], &grey_png(200, 150));
    assert_error(&r, 413, "more than the whole memory budget", "200x150 in 64 KiB");
    assert_eq!(
        request(server.addr, "POST", &frames, &[], &png(40, 30, 0)).status,
        200
    );
}

#[test]
fn a_chunked_body_without_content_length_is_read_up_to_the_limit() {
    let server = start(ServeConfig {
        max_body_bytes: 64 << 10,
        ..ServeConfig::default()
    });
    let addr = server.addr;
    let id = create(addr, &[]);
    let chunked = |body: &[u8]| {
        let mut req = format!(
            "POST /v1/sessions/{id}/frames HTTP/1.1\r\nHost: t\r\nConnection: close\r\nTransfer-Encoding: chunked\r\n\r\n"
        )
        .into_bytes();
        for part in body.chunks(1000) {
            req.extend_from_slice(format!("{:x}\r\n", part.len()).as_bytes());
            req.extend_from_slice(part);
            req.extend_from_slice(b"\r\n");
        }
        req.extend_from_slice(b"0\r\n\r\n");
        raw(addr, &req).expect("an answer")
    };
    let r = chunked(&png(40, 30, 0));
    assert_eq!(r.status, 200, "{}", r.body);
    let r = chunked(&vec![7u8; 100 << 10]);
    assert_error(&r, 413, "more than declared or allowed", "chunked over the limit");
    assert_eq!(settled_metric(addr, "vidloc_memory_in_use_bytes", 0.0), 0.0);
}
