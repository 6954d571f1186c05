//! `vidloc serve --model FOREST --temporal`: RGB-D frames as multipart bodies (parts `color`
//! and `depth`) get, frame by frame and at the session's end, the poses `vidloc predict --model
//! --temporal` streams for the same frames with the same lag; a frame without depth is a 422,
//! a colour image sent as depth a 400, and the server keeps serving.

mod common;
use std::io::{BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::process::{Child, Command, Stdio};

use common::{s, text, vidloc};

const LOCALIZE: [&str; 4] = ["--pixels", "400", "--min-inlier-fraction", "0.05"];

/// Kills the server when the test ends, however it ends.
struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// One request on a fresh connection: the status and the JSON body.
fn request(
    addr: SocketAddr,
    method: &str,
    path: &str,
    content_type: &str,
    body: &[u8],
) -> (u16, serde_json::Value) {
    let mut stream = TcpStream::connect(addr).unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: t\r\nConnection: close\r\nContent-Type: {content_type}\r\n\
         Content-Length: {}\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes()).unwrap();
    stream.write_all(body).unwrap();
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).unwrap();
    let text = String::from_utf8_lossy(&raw).into_owned();
    let (head, body) = text.split_once("\r\n\r\n").unwrap();
    let status = head.split_whitespace().nth(1).unwrap().parse().unwrap();
    (
        status,
        serde_json::from_str(body).unwrap_or_else(|e| panic!("{e}: {body:?}")),
    )
}

const BOUNDARY: &str = "vidloc-test-boundary";

/// A multipart/form-data body of the named files.
fn multipart(parts: &[(&str, &Path)]) -> Vec<u8> {
    let mut body = Vec::new();
    for (name, path) in parts {
        body.extend_from_slice(
            format!(
                "--{BOUNDARY}\r\nContent-Disposition: form-data; name=\"{name}\"; filename=\"{name}.png\"\r\n\
                 Content-Type: image/png\r\n\r\n"
            )
            .as_bytes(),
        );
        body.extend_from_slice(&std::fs::read(path).unwrap());
        body.extend_from_slice(b"\r\n");
    }
    body.extend_from_slice(format!("--{BOUNDARY}--\r\n").as_bytes());
    body
}

#[test]
fn a_temporal_forest_serves_rgbd_frames_with_the_poses_predict_streams() {
    let dir = tempfile::tempdir().unwrap();
    let data = common::tiny_room(dir.path(), 7);
    let model = common::tiny_forest(dir.path(), &data);
    let dataset = vidloc_data::Dataset::open(&data).unwrap();
    let seq = dataset.sequences(vidloc_data::Split::Test).next().unwrap();
    let frames: Vec<_> = seq.frames.iter().take(30).collect();
    assert!(frames.iter().enumerate().all(|(i, f)| f.index == i));

    // The reference: predict streams the first 30 frames (a folder of them) with lag 2.
    let folder = dir.path().join("frames");
    std::fs::create_dir_all(&folder).unwrap();
    for f in &frames {
        for p in [&f.color, f.depth.as_ref().unwrap()] {
            std::fs::copy(p, folder.join(p.file_name().unwrap())).unwrap();
        }
    }
    let predicted = dir.path().join("predicted");
    let mut args = vec![
        "predict",
        "--model",
        s(&model),
        "--input",
        s(&folder),
        "--out",
        s(&predicted),
        "--temporal",
        "--lag",
        "2",
    ];
    args.extend_from_slice(&LOCALIZE);
    let out = vidloc(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let expected: Vec<serde_json::Value> = std::fs::read_to_string(predicted.join("frames.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(expected.len(), frames.len());

    let mut args = vec![
        "serve",
        "--model",
        s(&model),
        "--listen",
        "127.0.0.1:0",
        "--temporal",
        "--lag",
        "2",
    ];
    args.extend_from_slice(&LOCALIZE);
    let mut child = Command::new(env!("CARGO_BIN_EXE_vidloc"))
        .args(&args)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let _server = Server(child);
    let addr = common::serving_addr(&mut stderr);

    let (status, created) = request(addr, "POST", "/v1/sessions", "application/json", b"");
    assert_eq!(status, 201, "{created}");
    let id = created["session"].as_str().unwrap().to_string();
    let frames_path = format!("/v1/sessions/{id}/frames");
    let form = format!("multipart/form-data; boundary={BOUNDARY}");
    let mut got = Vec::new();
    for (i, f) in frames.iter().enumerate() {
        if i == 5 {
            // Colour alone: 422, naming what is missing; a colour PNG as depth: 400.
            let (status, body) = request(
                addr,
                "POST",
                &frames_path,
                "image/png",
                &std::fs::read(&f.color).unwrap(),
            );
            assert_eq!(status, 422, "{body}");
            assert!(body["error"].as_str().unwrap().contains("depth"), "{body}");
            let wrong = multipart(&[("color", &f.color), ("depth", &f.color)]);
            let (status, body) = request(addr, "POST", &frames_path, &form, &wrong);
            assert_eq!(status, 400, "{body}");
            assert!(body["error"].as_str().unwrap().contains("16-bit"), "{body}");
        }
        let body = multipart(&[("color", &f.color), ("depth", f.depth.as_ref().unwrap())]);
        let (status, reply) = request(
            addr,
            "POST",
            &format!("{frames_path}?timestamp={}", i as f64 / 30.0),
            &form,
            &body,
        );
        assert_eq!(status, 200, "frame {i}: {reply}");
        assert_eq!(reply["frame_index"], i, "{reply}");
        match i.checked_sub(2) {
            None => assert!(reply["estimate"].is_null(), "{reply}"),
            Some(due) => {
                assert_eq!(reply["estimate"]["frame"], due, "{reply}");
                got.push(reply["estimate"].clone());
            }
        }
    }
    let (status, closed) = request(
        addr,
        "DELETE",
        &format!("/v1/sessions/{id}"),
        "application/json",
        b"",
    );
    assert_eq!(status, 200, "{closed}");
    got.extend(closed["estimates"].as_array().unwrap().iter().cloned());
    assert_eq!(got.len(), frames.len());
    for (served, streamed) in got.iter().zip(&expected) {
        assert_eq!(served["pose"], streamed["pose"], "frame {}", served["frame"]);
        assert_eq!(
            served["uncertainty"], streamed["uncertainty"],
            "frame {}",
            served["frame"]
        );
    }
    assert!(
        got.iter().any(|e| !e["pose"].is_null()),
        "some frames are localized"
    );
}
