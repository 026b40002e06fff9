//! Hang guards: a test whose point is that a hostile input *ends* (a zip bomb, a
//! billion laughs, a run too big for memory) bounds it by a generous limit and prints
//! how long it took. The limit is no speed target (a shared CI machine may be slow),
//! only what keeps a hang from stalling the suite.

use std::io::Read;
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// What a hang guard allows: minutes, for what takes milliseconds.
pub const HANG_LIMIT: Duration = Duration::from_secs(120);

/// Waits for `child` to end, killing it (by its process id) if it takes longer than
/// `limit`; the error names `what` and the limit.
pub fn wait_within(child: &mut Child, limit: Duration, what: &str) -> Result<ExitStatus, String> {
    let deadline = Instant::now() + limit;
    loop {
        match child.try_wait().map_err(|e| format!("{what}: {e}"))? {
            Some(status) => return Ok(status),
            None if Instant::now() > deadline => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("{what} did not end within {limit:?}: killed"));
            }
            None => std::thread::sleep(Duration::from_millis(20)),
        }
    }
}

/// `command.output()`, killed and a panic after [`HANG_LIMIT`]; prints the wall time.
pub fn output_guarded(command: &mut Command) -> Output {
    let what = format!("{command:?}");
    let started = Instant::now();
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {what}: {e}"));
    // read both pipes while it runs, so that a full pipe cannot block it
    let drain = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut pipe) = pipe {
                let _ = pipe.read_to_end(&mut bytes);
            }
            bytes
        })
    };
    let stdout = drain(child.stdout.take().map(|p| Box::new(p) as _));
    let stderr = drain(child.stderr.take().map(|p| Box::new(p) as _));
    let status = wait_within(&mut child, HANG_LIMIT, &what).unwrap_or_else(|e| panic!("{e}"));
    println!("{what}: ended in {:.3} s", started.elapsed().as_secs_f64());
    Output {
        status,
        stdout: stdout.join().expect("the stdout reader"),
        stderr: stderr.join().expect("the stderr reader"),
    }
}

/// `work()` on its own thread, a panic naming `what` if it has not returned after
/// [`HANG_LIMIT`] (the thread is left behind: the test process ends with the test
/// run); prints the wall time. A panic in `work` is passed on.
pub fn guarded<T: Send + 'static>(what: &str, work: impl FnOnce() -> T + Send + 'static) -> T {
    let started = Instant::now();
    let (send, receive) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        let _ = send.send(work());
    });
    match receive.recv_timeout(HANG_LIMIT) {
        Ok(value) => {
            println!("{what}: ended in {:.3} s", started.elapsed().as_secs_f64());
            value
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => match worker.join() {
            Err(panic) => std::panic::resume_unwind(panic),
            Ok(()) => unreachable!("the worker sends before it returns"),
        },
        Err(mpsc::RecvTimeoutError::Timeout) => {
            panic!("{what} did not end within {HANG_LIMIT:?}: it hangs")
        }
    }
}
