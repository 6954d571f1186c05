//! Running a [`Service`] from a program without an async runtime (the CLI): build the runtime,
//! bind, say where, serve until SIGINT or SIGTERM, then shut down with the deadline.

use std::net::SocketAddr;
use std::time::Duration;

use crate::{ServeError, Service};

impl Service {
    /// Binds the configured address, calls `on_listening` with the bound address (only then is
    /// the service reachable), and serves until SIGINT or SIGTERM ([`Service::run`]'s graceful
    /// shutdown with its deadline).
    pub fn run_until_signalled(self, on_listening: impl FnOnce(SocketAddr)) -> Result<(), ServeError> {
        let listen = self.config.listen;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .enable_all()
            .build()
            .map_err(ServeError::Runtime)?;
        runtime.block_on(async move {
            let listener = tokio::net::TcpListener::bind(listen)
                .await
                .map_err(|error| ServeError::Io { addr: listen, error })?;
            on_listening(listener.local_addr().unwrap_or(listen));
            self.run(listener, shutdown_signal()).await
        })?;
        // Blocked decodes must not hold the exit (they are bounded, but need not be waited for).
        runtime.shutdown_timeout(Duration::from_millis(100));
        Ok(())
    }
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
    eprintln!("shutting down: answering the requests in flight (up to --shutdown-timeout)");
}
