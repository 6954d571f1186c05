//! `vidloc serve` on loopback (127.0.0.1, ephemeral port), with a freshly initialised VidLoc
//! (the protocol does not depend on training): a session end to end, bad inputs answered with
//! their 4xx while the server keeps serving, the token check, idle expiry, and a bounded load
//! test (8 concurrent sessions × 200 frames) that must lose no frame.

mod common;

use std::time::{Duration, Instant};

use common::{create, jpeg, json, lagged, png, request, start};
use vidloc_serve::{ServeConfig, tokens_equal};

#[test]
fn a_session_runs_end_to_end() {
    let server = start(lagged(2));
    let addr = server.addr;
    let r = request(addr, "GET", "/healthz", &[], b"");
    assert_eq!((r.status, json(&r)["status"].as_str()), (200, Some("ok")));
    let r = request(addr, "POST", "/v1/sessions", &[], b"");
    assert_eq!(r.status, 201);
    let created = json(&r);
    assert_eq!(created["lag"], 2);
    let id = created["session"].as_str().unwrap().to_string();
    for k in 0..10u32 {
        let path = format!("/v1/sessions/{id}/frames?timestamp={}", k as f64 * 0.5);
        let r = request(
            addr,
            "POST",
            &path,
            &[("Content-Type", "image/png")],
            &png(40, 30, k),
        );
        assert_eq!(r.status, 200, "{}", r.body);
        assert!(!r.body.trim().contains('\n'), "one line of JSON");
        let v = json(&r);
        assert_eq!(v["frame_index"], k);
        assert!(v["latency_ms"].as_f64().unwrap() > 0.0);
        if k < 2 {
            assert!(v["estimate"].is_null(), "no pose during the first L frames");
        } else {
            let e = &v["estimate"];
            assert_eq!(e["frame"], k - 2, "the pose of frame t − L");
            assert_eq!(e["timestamp"].as_f64().unwrap(), (k - 2) as f64 * 0.5);
            assert_eq!(e["pose"]["t"].as_array().unwrap().len(), 3);
            assert_eq!(e["uncertainty"]["kind"], "none");
        }
    }
    let jpg = request(
        addr,
        "POST",
        &format!("/v1/sessions/{id}/frames"),
        &[],
        &jpeg(40, 30),
    );
    assert_eq!(jpg.status, 200, "JPEG bodies too: {}", jpg.body);
    let r = request(addr, "DELETE", &format!("/v1/sessions/{id}"), &[], b"");
    assert_eq!(r.status, 200, "{}", r.body);
    let frames: Vec<u64> = json(&r)["estimates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["frame"].as_u64().unwrap())
        .collect();
    assert_eq!(frames, [9, 10], "closing the session flushes the last L frames");
    let m = request(addr, "GET", "/metrics", &[], b"");
    assert_eq!(m.status, 200);
    assert!(m.body.contains("vidloc_frames_total 11"), "{}", m.body);
    assert!(
        m.body.contains("vidloc_frame_latency_seconds_count 11"),
        "{}",
        m.body
    );
    assert!(m.body.contains("vidloc_sessions 0"), "{}", m.body);
}

#[test]
fn bad_inputs_get_their_4xx_and_the_server_keeps_serving() {
    let server = start(ServeConfig {
        max_body_bytes: 1 << 20,
        ..lagged(0)
    });
    let addr = server.addr;
    let id = create(addr, &[]);
    let frames = format!("/v1/sessions/{id}/frames");
    let good = png(40, 30, 1);
    assert_eq!(request(addr, "POST", &frames, &[], &good).status, 200);
    let mut truncated = jpeg(40, 30);
    truncated.truncate(truncated.len() / 2);
    let ten_mb = vec![0xFFu8; 10 << 20];
    let cases: Vec<(&str, String, Vec<u8>, u16, &str)> = vec![
        ("empty body", frames.clone(), Vec::new(), 400, "empty body"),
        (
            "truncated JPEG",
            frames.clone(),
            truncated,
            400,
            "undecodable image",
        ),
        (
            "text body",
            frames.clone(),
            b"hello, server".to_vec(),
            400,
            "undecodable image",
        ),
        ("10 MB body", frames.clone(), ten_mb, 413, "size limit"),
        (
            "unknown session",
            "/v1/sessions/0123/frames".into(),
            good.clone(),
            404,
            "unknown session",
        ),
        (
            "other size",
            frames.clone(),
            png(48, 36, 2),
            422,
            "is 48x36 but the stream started with 40x30",
        ),
        (
            "bad timestamp",
            format!("{frames}?timestamp=soon"),
            good.clone(),
            400,
            "bad query",
        ),
        (
            "unknown route",
            "/v2/nothing".into(),
            Vec::new(),
            404,
            "no such route",
        ),
    ];
    for (what, path, body, status, message) in cases {
        let r = request(addr, "POST", &path, &[], &body);
        assert_eq!(r.status, status, "{what}: {}", r.body);
        assert!(
            r.headers.contains("content-type: application/json"),
            "{what}: {}",
            r.headers
        );
        let error = json(&r)["error"].as_str().unwrap_or_default().to_string();
        assert!(error.contains(message), "{what}: {error}");
        assert!(!r.body.trim().contains('\n'), "{what}: one line");
        // Still serving: the session goes on where it was.
        let ok = request(addr, "POST", &frames, &[], &good);
        assert_eq!(ok.status, 200, "after {what}: {}", ok.body);
    }
    let r = request(addr, "DELETE", "/v1/sessions/nope", &[], b"");
    assert_eq!(r.status, 404);
    let m = request(addr, "GET", "/metrics", &[], b"").body;
    assert!(m.contains("vidloc_client_errors_total 9"), "{m}");
}

#[test]
fn a_token_is_required_when_configured_and_non_loopback_needs_one() {
    let open = ServeConfig {
        listen: "0.0.0.0:7878".parse().unwrap(),
        ..ServeConfig::default()
    };
    let e = open.validate().unwrap_err().to_string();
    assert!(
        e.contains("not a loopback address") && e.contains("--token-file"),
        "{e}"
    );
    let guarded = ServeConfig {
        token: Some("s3cret-token".into()),
        ..open
    };
    guarded.validate().unwrap();

    // The same "requires token" configuration, bound to 127.0.0.1.
    let server = start(ServeConfig {
        token: Some("s3cret-token".into()),
        ..ServeConfig::default()
    });
    let addr = server.addr;
    assert_eq!(
        request(addr, "GET", "/healthz", &[], b"").status,
        200,
        "health needs no token"
    );
    for (what, headers) in [
        ("missing", vec![]),
        ("wrong", vec![("Authorization", "Bearer s3cret-tokex")]),
        ("shorter", vec![("Authorization", "Bearer s3cret")]),
        ("not bearer", vec![("Authorization", "Basic s3cret-token")]),
    ] {
        for (method, path) in [
            ("POST", "/v1/sessions"),
            ("GET", "/metrics"),
            ("DELETE", "/v1/sessions/x"),
        ] {
            let r = request(addr, method, path, &headers, b"");
            assert_eq!(r.status, 401, "{what} token on {path}");
            assert!(r.headers.contains("www-authenticate: bearer"), "{what}");
            assert!(json(&r)["error"].as_str().unwrap().contains("token"));
        }
    }
    let auth = [("Authorization", "Bearer s3cret-token")];
    let id = create(addr, &auth);
    let r = request(
        addr,
        "POST",
        &format!("/v1/sessions/{id}/frames"),
        &auth,
        &png(40, 30, 0),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    assert!(tokens_equal(b"abc", b"abc") && !tokens_equal(b"abc", b"abd") && !tokens_equal(b"abc", b"ab"));
}

#[test]
fn idle_sessions_expire() {
    let server = start(ServeConfig {
        session_ttl: Duration::from_millis(200),
        ..ServeConfig::default()
    });
    let id = create(server.addr, &[]);
    std::thread::sleep(Duration::from_millis(700));
    let r = request(
        server.addr,
        "POST",
        &format!("/v1/sessions/{id}/frames"),
        &[],
        &png(40, 30, 0),
    );
    assert_eq!(r.status, 404, "{}", r.body);
    assert!(
        request(server.addr, "GET", "/metrics", &[], b"")
            .body
            .contains("vidloc_sessions 0")
    );
}

#[test]
fn load_of_8_sessions_by_200_frames_loses_no_frame() {
    let (sessions, frames, lag) = (8, 200, 3);
    let server = start(ServeConfig {
        queue_capacity: 16,
        ..lagged(lag)
    });
    let addr = server.addr;
    let images: Vec<Vec<u8>> = (0..4).map(|k| png(40, 30, k)).collect();
    let start_all = Instant::now();
    let workers: Vec<_> = (0..sessions)
        .map(|_| {
            let images = images.clone();
            std::thread::spawn(move || {
                let id = create(addr, &[]);
                let mut latencies = Vec::with_capacity(frames);
                let mut poses = 0;
                for k in 0..frames {
                    let t = Instant::now();
                    let r = request(
                        addr,
                        "POST",
                        &format!("/v1/sessions/{id}/frames"),
                        &[],
                        &images[k % 4],
                    );
                    latencies.push(t.elapsed().as_secs_f64() * 1e3);
                    assert_eq!(r.status, 200, "frame {k}: {}", r.body);
                    let v = json(&r);
                    assert_eq!(v["frame_index"], k, "frames answered in order");
                    if let Some(f) = v["estimate"]["frame"].as_u64() {
                        assert_eq!(f as usize, poses, "estimates in order, none skipped");
                        poses += 1;
                    }
                }
                let r = request(addr, "DELETE", &format!("/v1/sessions/{id}"), &[], b"");
                poses += json(&r)["estimates"].as_array().unwrap().len();
                assert_eq!(poses, frames, "a pose for every frame");
                latencies
            })
        })
        .collect();
    let mut all: Vec<f64> = workers.into_iter().flat_map(|w| w.join().unwrap()).collect();
    let seconds = start_all.elapsed().as_secs_f64();
    all.sort_by(f64::total_cmp);
    let pct = |q: f64| all[((q * all.len() as f64).ceil() as usize).clamp(1, all.len()) - 1];
    eprintln!(
        "load test: {sessions} sessions × {frames} frames in {seconds:.2} s ({:.0} frames/s); \
         client round trip p50 {:.2} ms, p99 {:.2} ms",
        all.len() as f64 / seconds,
        pct(0.5),
        pct(0.99)
    );
    assert_eq!(all.len(), sessions * frames);
}
