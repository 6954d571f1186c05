//! `vidloc serve`: a long-running relocalization service over HTTP. This file parses arguments;
//! `vidloc_app::serve::serve` checks the settings and loads the model *before* binding (a bad
//! `--window`, `--lag` or run is one error line, exit 2, and no port is ever opened), then
//! serves until SIGINT/SIGTERM.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use vidloc_app::predict::StreamOptions;
use vidloc_app::serve::{Limits, ServeConfig, Served, Timeouts, read_token, seconds, serve};

use super::device::DeviceArgs;
use super::forest::{LocalizeArgs, TemporalArgs};

/// Serve a trained run or a SCoRe Forest over HTTP: sessions of camera frames in, poses out.
#[derive(Args)]
pub struct ServeArgs {
    /// Run directory written by `vidloc train`.
    #[arg(
        long,
        value_name = "DIR",
        required_unless_present = "model",
        conflicts_with = "model"
    )]
    run: Option<PathBuf>,
    /// A SCoRe Forest model file written by `vidloc forest train` instead of a run: frames are
    /// RGB-D (multipart/form-data with the parts color and depth).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Address to listen on; a non-loopback address needs --token-file.
    #[arg(long, default_value = "127.0.0.1:7878")]
    listen: SocketAddr,
    /// File holding the bearer token clients must send (`Authorization: Bearer TOKEN`).
    #[arg(long, value_name = "FILE")]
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
    /// VidLoc (and --model --temporal): each answer is the pose of the frame L frames back (0:
    /// causal).
    #[arg(long, default_value_t = 0)]
    lag: usize,
    /// VidLoc: frames the BiLSTM reads (default: the run's clip length).
    #[arg(long, conflicts_with = "model")]
    window: Option<usize>,
    /// Seed of the per-frame pixel and RANSAC draws (--model).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    device: DeviceArgs,
    #[command(flatten, next_help_heading = "SCoRe Forest (--model)")]
    localize: LocalizeArgs,
    #[command(flatten, next_help_heading = "SCoRe Forest + temporal (--model --temporal)")]
    temporal: TemporalArgs,
}

/// Run `vidloc serve`.
pub fn run(args: ServeArgs) -> anyhow::Result<ExitCode> {
    let config = ServeConfig {
        listen: args.listen,
        token: args.token_file.as_deref().map(read_token).transpose()?,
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
    let served = match (&args.run, &args.model) {
        (Some(dir), _) => Served::Run {
            dir: dir.clone(),
            device: args.device.select()?.device,
        },
        (None, Some(path)) => Served::Forest {
            path: path.clone(),
            localize: args.localize.config()?,
            temporal: args.temporal.config(Some(args.lag))?,
            seed: args.seed,
        },
        (None, None) => anyhow::bail!("--run or --model is required"),
    };
    let name = served.path().display().to_string();
    serve(served, config, |addr| {
        eprintln!("serving {name} on http://{addr}")
    })?;
    eprintln!("stopped");
    Ok(ExitCode::SUCCESS)
}
