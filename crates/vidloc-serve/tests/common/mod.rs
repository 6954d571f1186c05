//! Helpers shared by the service's integration tests: a freshly initialised VidLoc (the protocol
//! does not depend on training), a server on an ephemeral loopback port, raw HTTP/1.1 requests
//! and test images. Each test file uses a subset, hence `dead_code` is allowed here.
#![allow(dead_code)]

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

use burn::prelude::Device;
use vidloc_data::PoseStats;
use vidloc_nn::config::{ModelKind, TrainConfig};
use vidloc_nn::inference::{StreamOptions, TrainedModel};
use vidloc_nn::model::{Network, PoseNormalizer};
use vidloc_serve::{ServeConfig, ServedModel, serve};

pub fn model() -> TrainedModel {
    model_with_hidden(16)
}

/// The test model with BiLSTM hidden size `hidden` per direction (the default config has 256).
pub fn model_with_hidden(hidden: usize) -> TrainedModel {
    let mut config = TrainConfig::default();
    config.model.kind = ModelKind::VidLoc;
    config.model.hidden_size = hidden;
    config.data.resize = 24;
    config.data.crop = [32, 24];
    config.clip.length = 8;
    let device = Device::flex();
    device.seed(5);
    let network = Network::new(&config.model, config.data.input.channels(), &device);
    let stats = PoseStats {
        mean: [0.0; 3],
        std: [1.0; 3],
    };
    TrainedModel::from_parts(network, PoseNormalizer { stats }, config, 1000.0, &device)
}

pub struct TestServer {
    pub addr: SocketAddr,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for TestServer {
    fn drop(&mut self) {
        if let (Some(stop), Some(thread)) = (self.stop.take(), self.thread.take()) {
            let _ = stop.send(());
            thread.join().unwrap();
        }
    }
}

pub fn start(config: ServeConfig) -> TestServer {
    start_with(config, model)
}

/// A server of the model `make` builds (on the worker thread).
pub fn start_with(config: ServeConfig, make: fn() -> TrainedModel) -> TestServer {
    let (addr_tx, addr_rx) = std::sync::mpsc::channel();
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    let thread = std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        rt.block_on(async move {
            let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
            addr_tx.send(listener.local_addr().unwrap()).unwrap();
            serve(
                listener,
                config,
                Box::new(move || Ok(ServedModel::Network(make()))),
                async move {
                    let _ = stop_rx.await;
                },
            )
            .await
            .unwrap();
        });
    });
    TestServer {
        addr: addr_rx.recv().unwrap(),
        stop: Some(stop_tx),
        thread: Some(thread),
    }
}

pub struct Reply {
    pub status: u16,
    pub headers: String,
    pub body: String,
}

/// One HTTP/1.1 request on a fresh connection.
pub fn request(addr: SocketAddr, method: &str, path: &str, headers: &[(&str, &str)], body: &[u8]) -> Reply {
    let mut stream = TcpStream::connect(addr).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let mut head = format!(
        "{method} {path} HTTP/1.1\r\nHost: test\r\nConnection: close\r\nContent-Length: {}\r\n",
        body.len()
    );
    for (k, v) in headers {
        head += &format!("{k}: {v}\r\n");
    }
    head += "\r\n";
    stream.write_all(head.as_bytes()).unwrap();
    // The server may answer (and stop reading) before a refused body is all sent.
    let _ = stream.write_all(body);
    let mut raw = Vec::new();
    let _ = stream.read_to_end(&mut raw);
    let text = String::from_utf8_lossy(&raw).into_owned();
    let (head, body) = text
        .split_once("\r\n\r\n")
        .unwrap_or_else(|| panic!("no response: {text:?}"));
    let status = head.split_whitespace().nth(1).unwrap().parse().unwrap();
    Reply {
        status,
        headers: head.to_ascii_lowercase(),
        body: body.to_string(),
    }
}

pub fn png(width: u32, height: u32, seed: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(width, height, |x, y| {
        let v = (x * 7 + y * 13 + seed * 31) % 256;
        image::Rgb([v as u8, (v * 3 % 256) as u8, (255 - v) as u8])
    });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

pub fn jpeg(width: u32, height: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(width, height, |x, y| image::Rgb([x as u8 * 5, y as u8 * 7, 90]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Jpeg).unwrap();
    out.into_inner()
}

pub fn json(reply: &Reply) -> serde_json::Value {
    serde_json::from_str(&reply.body).unwrap_or_else(|e| panic!("{e}: {:?}", reply.body))
}

pub fn create(addr: SocketAddr, auth: &[(&str, &str)]) -> String {
    let r = request(addr, "POST", "/v1/sessions", auth, b"");
    assert_eq!(r.status, 201, "{}", r.body);
    json(&r)["session"].as_str().unwrap().to_string()
}

pub fn lagged(lag: usize) -> ServeConfig {
    ServeConfig {
        stream: StreamOptions {
            lag,
            ..StreamOptions::default()
        },
        ..ServeConfig::default()
    }
}

impl TestServer {
    /// Stops the server (the shutdown signal) and waits for it; how long that took.
    pub fn stop(mut self) -> Duration {
        let t = Instant::now();
        let _ = self.stop.take().unwrap().send(());
        self.thread.take().unwrap().join().unwrap();
        t.elapsed()
    }
}

/// Parses a raw HTTP/1.1 response (`None` if there is none).
pub fn parse_reply(raw: &[u8]) -> Option<Reply> {
    let text = String::from_utf8_lossy(raw).into_owned();
    let (head, body) = text.split_once("\r\n\r\n")?;
    let status = head.split_whitespace().nth(1)?.parse().ok()?;
    Some(Reply {
        status,
        headers: head.to_ascii_lowercase(),
        body: body.to_string(),
    })
}

/// Sends `head` (raw request bytes) on a fresh connection and reads the answer to its end,
/// without sending anything more.
pub fn raw(addr: SocketAddr, head: &[u8]) -> Option<Reply> {
    let mut stream = TcpStream::connect(addr).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    stream.write_all(head).unwrap();
    let mut out = Vec::new();
    let _ = stream.read_to_end(&mut out);
    parse_reply(&out)
}

/// Whether the server closed `stream` (a read returns end of file or a reset) within `wait`.
pub fn closed_within(stream: &mut TcpStream, wait: Duration) -> bool {
    stream.set_read_timeout(Some(wait)).unwrap();
    let mut buf = [0u8; 4096];
    loop {
        match stream.read(&mut buf) {
            Ok(0) => return true,
            Ok(_) => continue,
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                return false;
            }
            Err(_) => return true,
        }
    }
}

/// A value of `/metrics`.
pub fn metric(addr: SocketAddr, name: &str) -> f64 {
    let body = request(addr, "GET", "/metrics", &[], b"").body;
    body.lines()
        .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.trim().parse().ok())
        .unwrap_or_else(|| panic!("no {name} in {body}"))
}

/// `name`'s value once it equals `expected`, or its last value after two seconds: the server
/// returns a request's memory when the request's task ends, which may be just after the client
/// has read the answer.
pub fn settled_metric(addr: SocketAddr, name: &str, expected: f64) -> f64 {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
    loop {
        let value = metric(addr, name);
        if value == expected || std::time::Instant::now() >= deadline {
            return value;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// A grey PNG of `width × height` written row by row (a decompression bomb when large: 20000²
/// is about 400 KB), never holding its pixels.
pub fn grey_png(width: u32, height: u32) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Grayscale);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::High);
        let mut writer = encoder.write_header().unwrap();
        let mut stream = writer.stream_writer().unwrap();
        let row = vec![128u8; width as usize];
        for _ in 0..height {
            stream.write_all(&row).unwrap();
        }
        stream.finish().unwrap();
        writer.finish().unwrap();
    }
    out
}

/// An RGB noise PNG of `width × height` (incompressible: about `3·w·h` bytes).
pub fn noise_png(width: u32, height: u32, seed: u32) -> Vec<u8> {
    let mut state = seed.wrapping_mul(2654435761).max(1);
    let img = image::RgbImage::from_fn(width, height, |_, _| {
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as u8
        };
        image::Rgb([next(), next(), next()])
    });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

/// This process's resident set and its peak, KiB (`VmRSS`, `VmHWM`).
pub fn rss_kib() -> (u64, u64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| {
                l.strip_prefix(name)?
                    .trim()
                    .strip_suffix("kB")?
                    .trim()
                    .parse()
                    .ok()
            })
            .unwrap_or(0)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// The `q` quantile of `values` (sorted in place), as the test reports print it.
pub fn quantile(values: &mut [f64], q: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    if values.is_empty() {
        return f64::NAN;
    }
    values[((q * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1]
}
