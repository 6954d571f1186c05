//! `vidloc serve`: a long-running relocalization service over HTTP (see `vidloc_serve` for the
//! API). This file parses arguments, reads the token, loads the model and checks the settings
//! against it *before* binding (a bad `--window`, `--lag` or run is one error line, exit 2,
//! and no port is ever opened), then serves until SIGINT/SIGTERM
//! ([`vidloc_serve::Service::run_until_signalled`]).

use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use vidloc_nn::predict::{StreamOptions, TrainedModel};
use vidloc_serve::{Limits, ServeConfig, Service, Timeouts};

use super::device::DeviceArgs;

/// Serve a trained run over HTTP: sessions of camera frames in, poses out.
#[derive(Args)]
pub struct ServeArgs {
    /// Run directory written by `vidloc train`.
    #[arg(long)]
    run: PathBuf,
    /// Address to listen on; a non-loopback address needs --token-file.
    #[arg(long, default_value = "127.0.0.1:7878")]
    listen: SocketAddr,
    /// File holding the bearer token clients must send (`Authorization: Bearer TOKEN`).
    #[arg(long)]
    token_file: Option<PathBuf>,
    /// Seconds after which an idle session is dropped.
    #[arg(long, default_value_t = 300.0)]
    session_ttl: f64,
    /// Largest accepted request body, bytes (refused from Content-Length before reading: 413).
    #[arg(long, default_value_t = 8 << 20)]
    max_body: usize,
    /// Bytes that request bodies and decoded frames may hold at once, all requests together
    /// (over it: 503 with Retry-After).
    #[arg(long, default_value_t = Limits::default().memory_budget_bytes)]
    memory_budget: usize,
    /// Largest accepted image, pixels (width × height from its header, before decoding: 413).
    #[arg(long, default_value_t = Limits::default().max_pixels)]
    max_pixels: u64,
    /// Images decoded at once (beside the inference worker, never on it).
    #[arg(long, default_value_t = Limits::default().decode_threads)]
    decode_threads: usize,
    /// Seconds a request head may take to arrive (the connection is closed after).
    #[arg(long, default_value_t = Timeouts::default().header.as_secs_f64())]
    header_timeout: f64,
    /// Seconds a request body may take to arrive after its head (408 after).
    #[arg(long, default_value_t = Timeouts::default().body.as_secs_f64())]
    body_timeout: f64,
    /// Seconds after which a connection with no request in flight and nothing received is closed.
    #[arg(long, default_value_t = Timeouts::default().idle.as_secs_f64())]
    idle_timeout: f64,
    /// Seconds the requests in flight get after SIGINT/SIGTERM; then the rest are closed.
    #[arg(long, default_value_t = Timeouts::default().shutdown.as_secs_f64())]
    shutdown_timeout: f64,
    /// Requests waiting for inference before new ones are refused with 503.
    #[arg(long, default_value_t = 64)]
    queue: usize,
    /// Live sessions before new ones are refused with 503.
    #[arg(long, default_value_t = 256)]
    max_sessions: usize,
    /// VidLoc: each answer is the pose of the frame L frames back (0: causal).
    #[arg(long, default_value_t = 0)]
    lag: usize,
    /// VidLoc: frames the BiLSTM reads (default: the run's clip length).
    #[arg(long)]
    window: Option<usize>,
    #[command(flatten)]
    device: DeviceArgs,
}

/// Run `vidloc serve`.
pub fn run(args: ServeArgs) -> anyhow::Result<ExitCode> {
    let token = match &args.token_file {
        None => None,
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading token file {}", path.display()))?;
            Some(text.trim().to_string())
        }
    };
    let config = ServeConfig {
        listen: args.listen,
        token,
        session_ttl: seconds("--session-ttl", args.session_ttl)?,
        max_body_bytes: args.max_body,
        queue_capacity: args.queue,
        max_sessions: args.max_sessions,
        stream: StreamOptions {
            lag: args.lag,
            window: args.window,
            ..StreamOptions::default()
        },
        limits: Limits {
            memory_budget_bytes: args.memory_budget,
            max_pixels: args.max_pixels,
            decode_threads: args.decode_threads,
            ..Limits::default()
        },
        timeouts: Timeouts {
            header: seconds("--header-timeout", args.header_timeout)?,
            body: seconds("--body-timeout", args.body_timeout)?,
            idle: seconds("--idle-timeout", args.idle_timeout)?,
            shutdown: seconds("--shutdown-timeout", args.shutdown_timeout)?,
        },
    };
    config.validate()?;
    let device = args.device.select()?.device;
    let run = args.run.clone();
    let load = Box::new(move || TrainedModel::load(&run, &device));
    let service =
        Service::start(config, load).with_context(|| format!("cannot serve {}", args.run.display()))?;
    service
        .run_until_signalled(|addr| eprintln!("serving {} on http://{addr}", args.run.display()))
        .with_context(|| format!("serving {}", args.run.display()))?;
    eprintln!("stopped");
    Ok(ExitCode::SUCCESS)
}

/// A positive, finite number of seconds given to `flag`.
fn seconds(flag: &str, value: f64) -> anyhow::Result<Duration> {
    if !value.is_finite() || value <= 0.0 {
        anyhow::bail!("{flag} must be a positive number of seconds (got {value})");
    }
    Ok(Duration::from_secs_f64(value))
}
