//! `ridehold serve FILE`: the explorer. One page (HTML, CSS and JavaScript embedded in the
//! binary, nothing loaded from outside) and a JSON API (`serve/api.rs`) on axum and tokio.
//!
//! Every computation runs on tokio's blocking threads behind a semaphore of one permit per
//! core (the bounded pool), under a time limit: a request waits for a permit at most
//! [`TIME_LIMIT`], an optimisation stops at the limit through its interrupt (checked before
//! every evaluation), and an answer later than the limit is refused with 503. A body over
//! [`MAX_BODY`] gets 413, malformed JSON or a bad key 400, a result that cannot be certified 422,
//! each with a one-line JSON error `{"error": "..."}`; a panic in a computation is caught and
//! answered with 500, and the server goes on serving.

use std::cell::Cell;
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use ridehold_scenario::vehicle_file::{load, Overrides};
use ridehold_scenario::Scenario;
use serde_json::{json, Map, Value};
use tokio::sync::Semaphore;

use crate::ServeArgs;

mod api;

/// The largest request body \[bytes\].
pub(crate) const MAX_BODY: usize = 1 << 20;

/// The time limit of a request: waiting for the pool and computing.
pub(crate) const TIME_LIMIT: Duration = Duration::from_secs(30);

/// The page.
const PAGE: &str = include_str!("serve/page.html");

/// What every request shares: the file's scenario and the pool's permits.
struct App {
    scenario: Scenario,
    file: String,
    pool: Arc<Semaphore>,
}

thread_local! {
    /// The deadline of the request this thread computes, if any.
    static DEADLINE: Cell<Option<Instant>> = const { Cell::new(None) };
}

/// Whether the request this thread computes is past its deadline: the interrupt of its
/// optimisations.
pub(crate) fn past_deadline() -> bool {
    DEADLINE.with(|d| d.get().is_some_and(|t| Instant::now() >= t))
}

/// `ridehold serve FILE [--port N] [--host ADDR]`: prints `listening on http://HOST:PORT` and
/// serves until interrupted (Ctrl-C or SIGTERM), then stops cleanly.
pub(crate) fn serve_cmd(args: ServeArgs) -> Result<String, String> {
    let scenario = load(&args.file, &Overrides::default())?;
    let host: IpAddr = args
        .host
        .parse()
        .map_err(|e| format!("--host: {:?} is not an IP address: {e}", args.host))?;
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let app = Arc::new(App {
        scenario,
        file: args.file.display().to_string(),
        pool: Arc::new(Semaphore::new(threads)),
    });
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .max_blocking_threads(threads + 2)
        .enable_all()
        .build()
        .map_err(|e| format!("serve: cannot start the server: {e}"))?;
    runtime.block_on(run(app, SocketAddr::new(host, args.port)))?;
    Ok(String::new())
}

/// Binds `addr`, announces it and serves until a signal (whose handlers are in place before
/// the announcement, so that a Ctrl-C right after it stops the server cleanly).
async fn run(app: Arc<App>, addr: SocketAddr) -> Result<(), String> {
    let listener = tokio::net::TcpListener::bind(addr)
        .await
        .map_err(|e| format!("--port: cannot listen on {addr}: {e}"))?;
    let bound = listener
        .local_addr()
        .map_err(|e| format!("--port: cannot read the address: {e}"))?;
    let stop = signals()?;
    {
        use std::io::Write;
        // a closed stdout (the caller stopped reading) is no reason to stop serving
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "listening on http://{bound}");
        let _ = out.flush();
    }
    // no Nagle delay: a browser sends a POST's headers and body in two writes, and the delayed
    // acknowledgement of the first would hold the answer back by some 40 ms
    let listener = axum::serve::ListenerExt::tap_io(listener, |stream| {
        let _ = stream.set_nodelay(true);
    });
    axum::serve(listener, router(app))
        .with_graceful_shutdown(stop)
        .await
        .map_err(|e| format!("serve: {e}"))
}

/// Ctrl-C (SIGINT) or SIGTERM, their handlers installed now.
#[cfg(unix)]
fn signals() -> Result<impl std::future::Future<Output = ()>, String> {
    use tokio::signal::unix::{signal, SignalKind};
    let install = |kind| signal(kind).map_err(|e| format!("serve: cannot handle signals: {e}"));
    let (mut interrupt, mut terminate) = (
        install(SignalKind::interrupt())?,
        install(SignalKind::terminate())?,
    );
    Ok(async move {
        tokio::select! {
            _ = interrupt.recv() => {},
            _ = terminate.recv() => {},
        }
    })
}

/// Ctrl-C.
#[cfg(not(unix))]
fn signals() -> Result<impl std::future::Future<Output = ()>, String> {
    Ok(async {
        let _ = tokio::signal::ctrl_c().await;
    })
}

/// The routes.
fn router(app: Arc<App>) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/api/design", get(design))
        .route("/api/evaluate", post(|s, b| compute(s, b, api::evaluate)))
        .route("/api/spectrum", post(|s, b| compute(s, b, api::spectrum)))
        .route("/api/optimise", post(|s, b| compute(s, b, api::optimise)))
        .route("/api/pareto", post(|s, b| compute(s, b, api::pareto)))
        .route("/api/map", post(|s, b| compute(s, b, api::map)))
        .fallback(|| async { error(StatusCode::NOT_FOUND, "no such page or endpoint") })
        .method_not_allowed_fallback(|| async {
            error(
                StatusCode::METHOD_NOT_ALLOWED,
                "wrong method: the page and /api/design take GET, the other endpoints POST",
            )
        })
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .with_state(app)
}

async fn page() -> Response {
    ([(header::CONTENT_TYPE, "text/html; charset=utf-8")], PAGE).into_response()
}

async fn design(State(app): State<Arc<App>>) -> Response {
    answer(StatusCode::OK, &api::file_design(&app.scenario, &app.file))
}

/// A JSON answer.
fn answer(status: StatusCode, v: &Value) -> Response {
    let body = serde_json::to_string(v)
        .unwrap_or_else(|e| json!({"error": format!("cannot format the answer: {e}")}).to_string());
    (status, [(header::CONTENT_TYPE, "application/json")], body).into_response()
}

/// A one-line JSON error.
fn error(status: StatusCode, message: &str) -> Response {
    let line = message.replace('\n', " ");
    answer(status, &json!({"error": line}))
}

/// An endpoint: the body read and parsed, a permit of the pool, the computation `f` on a
/// blocking thread under the time limit, its answer or its refusal.
async fn compute(
    State(app): State<Arc<App>>,
    body: Result<Bytes, BytesRejection>,
    f: fn(&Scenario, &Map<String, Value>) -> Result<Value, api::Refusal>,
) -> Response {
    let bytes = match body {
        Ok(b) => b,
        Err(e) if e.status() == StatusCode::PAYLOAD_TOO_LARGE => {
            return error(
                e.status(),
                &format!("the body is larger than {MAX_BODY} bytes"),
            )
        }
        Err(e) => return error(e.status(), &e.body_text()),
    };
    let request = match ridehold_scenario::request::object(&bytes) {
        Ok(m) => m,
        Err(e) => return error(StatusCode::BAD_REQUEST, &e),
    };
    let started = Instant::now();
    let permit = match tokio::time::timeout(TIME_LIMIT, app.pool.clone().acquire_owned()).await {
        Ok(Ok(p)) => p,
        _ => {
            return error(
                StatusCode::SERVICE_UNAVAILABLE,
                "the server is busy: try again",
            )
        }
    };
    let deadline = started + TIME_LIMIT;
    let task = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        DEADLINE.with(|d| d.set(Some(deadline)));
        let result =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(&app.scenario, &request)));
        DEADLINE.with(|d| d.set(None));
        result
    });
    let waited = deadline.saturating_duration_since(Instant::now()) + Duration::from_secs(1);
    match tokio::time::timeout(waited, task).await {
        Ok(Ok(Ok(Ok(v)))) => answer(StatusCode::OK, &v),
        Ok(Ok(Ok(Err(r)))) => error(
            StatusCode::from_u16(r.status).unwrap_or(StatusCode::BAD_REQUEST),
            &r.message,
        ),
        Ok(Ok(Err(_))) | Ok(Err(_)) => error(
            StatusCode::INTERNAL_SERVER_ERROR,
            "the computation failed unexpectedly; the server goes on",
        ),
        Err(_) => error(
            StatusCode::SERVICE_UNAVAILABLE,
            &format!(
                "the request took longer than its limit of {} s",
                TIME_LIMIT.as_secs()
            ),
        ),
    }
}
