//! `vidloc serve`: a long-running relocalization service over HTTP (see `vidloc_serve` for the
//! API). This file parses arguments, reads the token, binds and wires SIGINT/SIGTERM to a
//! graceful shutdown.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use vidloc_nn::predict::{StreamOptions, TrainedModel};
use vidloc_serve::{ServeConfig, serve};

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
    /// Largest accepted request body, bytes.
    #[arg(long, default_value_t = 8 << 20)]
    max_body: usize,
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
    if !args.session_ttl.is_finite() || args.session_ttl <= 0.0 {
        anyhow::bail!("--session-ttl must be a positive number of seconds");
    }
    let config = ServeConfig {
        listen: args.listen,
        token,
        session_ttl: Duration::from_secs_f64(args.session_ttl),
        max_body_bytes: args.max_body,
        queue_capacity: args.queue,
        max_sessions: args.max_sessions,
        stream: StreamOptions {
            lag: args.lag,
            window: args.window,
            ..StreamOptions::default()
        },
    };
    config.validate()?;
    let device = args.device.select()?.device;
    let run = args.run.clone();
    let load = Box::new(move || TrainedModel::load(&run, &device));
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(config.listen)
            .await
            .with_context(|| format!("listening on {}", config.listen))?;
        eprintln!("serving {} on http://{}", args.run.display(), config.listen);
        serve(listener, config, load, shutdown_signal())
            .await
            .with_context(|| format!("serving {}", args.run.display()))
    })?;
    eprintln!("stopped");
    Ok(ExitCode::SUCCESS)
}

/// Completes on SIGINT or SIGTERM.
async fn shutdown_signal() {
    let interrupt = tokio::signal::ctrl_c();
    #[cfg(unix)]
    {
        let mut term = match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(s) => s,
            Err(_) => {
                let _ = interrupt.await;
                return;
            }
        };
        tokio::select! {
            _ = interrupt => {}
            _ = term.recv() => {}
        }
    }
    #[cfg(not(unix))]
    {
        let _ = interrupt.await;
    }
    eprintln!("shutting down: answering the requests in flight");
}
