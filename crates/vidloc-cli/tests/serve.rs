//! `vidloc serve` as a process: configuration errors are one line and exit 2 before anything
//! listens (`--window 0`, a lag that does not fit the window, a bad run directory); "serving … on
//! http://…" comes only once listening with a loaded model; SIGTERM with a partial request open
//! exits within `--shutdown-timeout`.

mod common;
use std::io::{BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{error_line, s, text, vidloc};

#[test]
fn configuration_errors_are_one_line_before_listening() {
    let dir = tempfile::tempdir().unwrap();
    let (run, _) = common::tiny_vidloc(dir.path());
    let missing = dir.path().join("no-such-run");
    let cases: [(&str, Vec<&str>, &str); 5] = [
        (
            "window 0",
            vec!["--run", s(&run), "--window", "0"],
            "--window must be at least 1",
        ),
        (
            "lag = window",
            vec!["--run", s(&run), "--lag", "8"],
            "lag 8 needs a window of more than 8",
        ),
        (
            "lag > window",
            vec!["--run", s(&run), "--lag", "3", "--window", "2"],
            "window is 2",
        ),
        ("no run", vec!["--run", s(&missing)], "no-such-run"),
        (
            "zero timeout",
            vec!["--run", s(&run), "--idle-timeout", "0"],
            "--idle-timeout must be a positive",
        ),
    ];
    for (what, args, message) in cases {
        let mut all = vec!["serve", "--listen", "127.0.0.1:0"];
        all.extend(args);
        let out = vidloc(&all);
        let line = error_line(&out);
        assert!(line.contains(message), "{what}: {line}");
        assert!(
            !text(&out.stderr).contains("serving"),
            "{what}: never said serving"
        );
    }
}

#[test]
fn sigterm_exits_within_the_deadline_with_a_partial_request_open() {
    let dir = tempfile::tempdir().unwrap();
    let (run, _) = common::tiny_vidloc(dir.path());
    let mut child = Command::new(env!("CARGO_BIN_EXE_vidloc"))
        .args([
            "serve",
            "--run",
            s(&run),
            "--listen",
            "127.0.0.1:0",
            "--lag",
            "2",
            "--header-timeout",
            "60",
            "--body-timeout",
            "60",
            "--idle-timeout",
            "60",
            "--shutdown-timeout",
            "1",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let addr = common::serving_addr(&mut stderr);
    // Listening and loaded: a session and a frame work at once.
    let mut health = TcpStream::connect(addr).unwrap();
    health
        .write_all(b"GET /healthz HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n")
        .unwrap();
    let mut reply = String::new();
    health.read_to_string(&mut reply).unwrap();
    assert!(reply.contains("200 OK") && reply.contains("\"ok\""), "{reply}");
    // A partial request (half its body), then SIGTERM.
    let mut partial = TcpStream::connect(addr).unwrap();
    partial
        .write_all(b"POST /v1/sessions/x/frames HTTP/1.1\r\nHost: t\r\nContent-Length: 100\r\n\r\n12345")
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let t = Instant::now();
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "still running 10 s after SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let took = t.elapsed();
    let mut rest = String::new();
    stderr.read_to_string(&mut rest).unwrap();
    eprintln!("exited {took:?} after SIGTERM with a partial request open");
    assert!(status.success(), "{rest}");
    assert!(
        took < Duration::from_secs(3),
        "deadline 1 s, took {took:?}: {rest}"
    );
    assert!(rest.contains("stopped"), "{rest}");
}
