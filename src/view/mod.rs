//! `sightline view`: the paper's viewer, in the browser. A local web server (127.0.0.1 only)
//! serves one page, embedded in the binary, that shows the clear scene in 3-D from the case
//! geometry and composites over it the exact line-of-sight smoke image that the job computes for
//! the current camera and time.
//!
//! Role: a thin front-end. Every τ, opacity, visibility distance, target and map number of a
//! still view comes from `sightline-job` ([`sightline_job::Job::set_camera`],
//! [`sightline_job::Job::frame_near`]), from a small pool of jobs. Frames while the camera
//! moves or time is scrubbed (`quality=moving`, and `/api/optical_depth`) come from `fast`: τ
//! only, a new camera traced and summed in one pass, a camera asked again given its kept ray
//! table, each frame's α kept in memory — the same τ as the job's to 1e-6. This module parses
//! requests, bounds the renders and encodes results.
//!
//! Invariants: the server listens on 127.0.0.1 only; every `/api/` request must carry the
//! per-run random token (`?token=`), otherwise 401; only the embedded assets and the API are
//! served (request paths never reach the file system); bad parameters get 400 with a message;
//! at most [`JOBS`] renders run at once and at most [`MAX_WAITING`] wait, the rest get 503.
//!
//! Frames and units: world coordinates in m, up = +z, times in s; images row 0 at the top,
//! column 0 at the left, as the command's arrays. A camera of the API keeps the scene's field of
//! view (its viewport), whatever the requested resolution.
mod api;
mod assets;
mod fast;
mod geometry;
mod pool;
mod setup;

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use thiserror::Error;

pub use setup::plan_for;

/// Jobs in the pool: renders that may run at once (one moving camera and one still camera
/// keep their tables side by side).
pub const JOBS: usize = 2;

/// Render requests that may wait for a job before the server answers 503.
pub const MAX_WAITING: usize = 6;

/// Threads answering requests (assets and API).
const WORKERS: usize = 16;

/// Why the viewer cannot start.
#[derive(Debug, Error)]
pub enum ViewError {
    /// The scene file.
    #[error(transparent)]
    Scene(#[from] crate::SceneError),
    /// The job: the case, the camera, the tables.
    #[error(transparent)]
    Job(#[from] sightline_job::JobError),
    /// The server could not listen.
    #[error("cannot listen on 127.0.0.1:{port}: {message}")]
    Listen {
        /// The port asked for.
        port: u16,
        /// Why.
        message: String,
    },
    /// Something else about the input.
    #[error("{0}")]
    Input(String),
}

/// How `sightline view` runs.
#[derive(Debug, Clone)]
pub struct ViewOptions {
    /// A scene file (`.toml`) or a case (FDS `.smv`, OpenFOAM folder, VTK file).
    pub input: PathBuf,
    /// Port on 127.0.0.1; 0 picks any free port.
    pub port: u16,
    /// Open the page in the system's browser.
    pub open_browser: bool,
}

/// A running viewer server.
pub struct Viewer {
    server: Arc<tiny_http::Server>,
    workers: Vec<std::thread::JoinHandle<()>>,
    stopping: Arc<AtomicBool>,
    port: u16,
    token: String,
}

impl std::fmt::Debug for Viewer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Viewer").field("port", &self.port).finish()
    }
}

impl Viewer {
    /// Opens the case of `plan`, builds the pool of jobs and starts serving on 127.0.0.1:`port`
    /// (0: any free port).
    pub fn start(plan: sightline_job::Plan, port: u16) -> Result<Viewer, ViewError> {
        let token = new_token()?;
        let state = api::State::new(plan, token.clone())?;
        let server = tiny_http::Server::http(("127.0.0.1", port)).map_err(|e| ViewError::Listen {
            port,
            message: e.to_string(),
        })?;
        let port = server.server_addr().to_ip().map(|a| a.port()).unwrap_or(port);
        let server = Arc::new(server);
        let state = Arc::new(state.with_port(port));
        let stopping = Arc::new(AtomicBool::new(false));
        {
            // The frames' α in memory for scrubbing; it ends on its own.
            let state = state.clone();
            std::thread::spawn(move || state.warm());
        }
        let workers = (0..WORKERS)
            .map(|_| {
                let (server, state, stopping) = (server.clone(), state.clone(), stopping.clone());
                std::thread::spawn(move || {
                    while !stopping.load(Ordering::SeqCst) {
                        match server.recv() {
                            Ok(request) => api::handle(&state, request),
                            Err(_) => break,
                        }
                    }
                })
            })
            .collect();
        Ok(Viewer {
            server,
            workers,
            stopping,
            port,
            token,
        })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// The per-run token every API request must carry.
    pub fn token(&self) -> &str {
        &self.token
    }

    /// The page's address, with the token.
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}/?token={}", self.port, self.token)
    }

    /// Stops serving: requests in flight finish, the workers end, the port is closed.
    pub fn stop(mut self) {
        self.shutdown();
        let port = self.port;
        drop(self);
        // The listener belongs to the server's accept thread, which ends just after the server
        // is dropped; wait (briefly) until the port refuses connections.
        let clock = std::time::Instant::now();
        while clock.elapsed() < std::time::Duration::from_secs(2)
            && std::net::TcpStream::connect_timeout(
                &std::net::SocketAddr::from(([127, 0, 0, 1], port)),
                std::time::Duration::from_millis(100),
            )
            .is_ok()
        {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }

    fn shutdown(&mut self) {
        self.stopping.store(true, Ordering::SeqCst);
        for _ in 0..self.workers.len() {
            self.server.unblock();
        }
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// `sightline view`: starts the server, prints `sightline view: URL` as the first line on
/// stdout, opens the browser unless told not to, and serves until SIGINT or SIGTERM.
pub fn run(options: &ViewOptions) -> Result<(), ViewError> {
    let plan = plan_for(&options.input)?;
    let viewer = Viewer::start(plan, options.port)?;
    {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "sightline view: {}", viewer.url());
        let _ = out.flush();
    }
    if options.open_browser {
        open_browser(&viewer.url());
    }
    eprintln!("sightline view: serving; press Ctrl-C to stop");
    wait_for_signal();
    eprintln!("sightline view: stopped");
    viewer.stop();
    Ok(())
}

/// Blocks until SIGINT or SIGTERM.
fn wait_for_signal() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    match signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
        Ok(mut signals) => {
            let _ = signals.forever().next();
        }
        Err(_) => loop {
            std::thread::park();
        },
    }
}

/// Opens `url` in the system's browser; failures are only reported.
fn open_browser(url: &str) {
    let (program, args): (&str, Vec<&str>) = if cfg!(target_os = "macos") {
        ("open", vec![url])
    } else if cfg!(windows) {
        ("cmd", vec!["/C", "start", "", url])
    } else {
        ("xdg-open", vec![url])
    };
    let spawned = std::process::Command::new(program)
        .args(&args)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    if let Err(e) = spawned {
        eprintln!("sightline view: could not open a browser ({program}: {e}); open the address above");
    }
}

/// 128 random bits as 32 hex digits.
fn new_token() -> Result<String, ViewError> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).map_err(|e| ViewError::Input(format!("no random numbers for the token: {e}")))?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}
