//! A controller in any language: a process exoloop starts, which gets one JSON object per control
//! step on a line of its stdin and answers with one line on its stdout.
//!
//! Request: `{"t_s": .., "q_rad": .., "qd_rad_per_s": .., "q_ref_rad": .., "qd_ref_rad_per_s": ..,
//! "qdd_ref_rad_per_s2": .., "muscle_moment_n_m": .., "flexor_tension_n": .., "extensor_tension_n": ..}`
//! (the measured values the built-in controllers see; numbers in shortest round-trip form, so a
//! controller that parses them as doubles sees exactly the loop's values). Answer:
//! `{"moment_n_m": ..}`. Every run starts a fresh process (at its first request), so a controller
//! with memory starts clean; the loop's initialisation asks at t = 0 before the first step too.
//! A crash, a malformed answer or none within the timeout stops the run with a clear error.

use crate::controller::{ControllerError, ControllerInput, DeviceCommand, DeviceController};
use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::Duration;

/// The process of a run.
struct Running {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<std::io::Result<String>>,
}

/// An external controller (its process is started at the first request of each run).
pub struct ExternalController {
    command: Vec<String>,
    dir: Option<std::path::PathBuf>,
    timeout: Duration,
    running: Option<Running>,
    buf: String,
    failed: Option<String>,
}

impl std::fmt::Debug for ExternalController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExternalController").field("command", &self.command).finish()
    }
}

fn number(x: f64) -> String {
    if x.is_finite() { format!("{x:?}") } else { "null".into() }
}

impl ExternalController {
    /// A controller that runs `command` (program and arguments; in `dir` if given) with a
    /// per-answer timeout; the process starts at the first request.
    pub fn new(command: &[String], dir: Option<&std::path::Path>, timeout_s: f64) -> Result<Self, ControllerError> {
        if command.is_empty() {
            return Err(ControllerError(
                "controller.command: expected a program and its arguments, found an empty list".into(),
            ));
        }
        if !(timeout_s > 0.0 && timeout_s.is_finite()) {
            return Err(ControllerError(format!("controller.timeout_s: expected a time > 0 s, found {timeout_s}")));
        }
        Ok(Self {
            command: command.to_vec(),
            dir: dir.map(|d| d.to_path_buf()),
            timeout: Duration::from_secs_f64(timeout_s),
            running: None,
            buf: String::with_capacity(512),
            failed: None,
        })
    }

    fn start(&self) -> Result<Running, ControllerError> {
        let (program, args) =
            self.command.split_first().ok_or_else(|| ControllerError("controller.command: empty".into()))?;
        let mut cmd = Command::new(program);
        cmd.args(args).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::inherit());
        if let Some(d) = &self.dir {
            cmd.current_dir(d);
        }
        let mut child = cmd.spawn().map_err(|e| {
            ControllerError(format!("controller.command: cannot start `{}`: {e}", self.command.join(" ")))
        })?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            return Err(ControllerError("controller.command: the process has no stdin/stdout".into()));
        };
        // answers are read on their own thread so that a silent process meets the timeout
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            loop {
                let mut line = String::new();
                let res = r.read_line(&mut line);
                let done = !matches!(res, Ok(n) if n > 0);
                if tx.send(res.map(|_| line)).is_err() || done {
                    break;
                }
            }
        });
        Ok(Running { child, stdin, lines: rx })
    }

    fn who(&self) -> String {
        format!("external controller `{}`", self.command.join(" "))
    }

    fn exchange(&mut self, request: &str) -> Result<String, ControllerError> {
        if let Some(e) = &self.failed {
            return Err(ControllerError(e.clone()));
        }
        if self.running.is_none() {
            match self.start() {
                Ok(r) => self.running = Some(r),
                Err(e) => {
                    self.failed = Some(e.0.clone());
                    return Err(e);
                }
            }
        }
        let who = self.who();
        let timeout = self.timeout;
        let Some(run) = self.running.as_mut() else { return Err(ControllerError(format!("{who}: not running"))) };
        let result = if let Err(e) = run.stdin.write_all(request.as_bytes()).and_then(|_| run.stdin.flush()) {
            let status = run.child.try_wait().ok().flatten().map_or(String::new(), |s| format!(" ({s})"));
            Err(format!("{who}: cannot send the request: {e}{status}"))
        } else {
            match run.lines.recv_timeout(timeout) {
                Ok(Ok(line)) if !line.is_empty() => Ok(line),
                Ok(Ok(_)) | Err(RecvTimeoutError::Disconnected) => {
                    let status = run.child.wait().map_or_else(|_| "no exit status".to_string(), |s| s.to_string());
                    Err(format!("{who} exited without answering ({status})"))
                }
                Ok(Err(e)) => Err(format!("{who}: reading its answer: {e}")),
                Err(RecvTimeoutError::Timeout) => {
                    let _ = run.child.kill();
                    Err(format!("{who} did not answer within {} s (controller.timeout_s)", timeout.as_secs_f64()))
                }
            }
        };
        result.map_err(|m| {
            self.failed = Some(m.clone());
            ControllerError(m)
        })
    }

    fn stop(&mut self) {
        if let Some(mut r) = self.running.take() {
            drop(r.stdin);
            let _ = r.child.kill();
            let _ = r.child.wait();
        }
    }
}

impl Drop for ExternalController {
    fn drop(&mut self) {
        self.stop();
    }
}

impl DeviceController for ExternalController {
    fn name(&self) -> &str {
        "external"
    }

    fn reset(&mut self) {
        // a run starts a fresh process at its first request
        self.stop();
        self.failed = None;
    }

    fn command(&mut self, input: &ControllerInput) -> DeviceCommand {
        self.try_command(input).unwrap_or(DeviceCommand { moment_n_m: f64::NAN })
    }

    fn try_command(&mut self, input: &ControllerInput) -> Result<DeviceCommand, ControllerError> {
        let mut req = std::mem::take(&mut self.buf);
        req.clear();
        use std::fmt::Write as _;
        let _ = writeln!(
            req,
            "{{\"t_s\": {}, \"q_rad\": {}, \"qd_rad_per_s\": {}, \"q_ref_rad\": {}, \"qd_ref_rad_per_s\": {}, \
             \"qdd_ref_rad_per_s2\": {}, \"muscle_moment_n_m\": {}, \"flexor_tension_n\": {}, \"extensor_tension_n\": {}}}",
            number(input.t_s),
            number(input.q_rad),
            number(input.qd_rad_per_s),
            number(input.q_ref_rad),
            number(input.qd_ref_rad_per_s),
            number(input.qdd_ref_rad_per_s2),
            number(input.muscle_moment_n_m),
            number(input.flexor_tension_n),
            number(input.extensor_tension_n),
        );
        let answer = self.exchange(&req);
        self.buf = req;
        let line = answer?;
        let who = self.who();
        let parsed: serde_json::Value = serde_json::from_str(line.trim()).map_err(|e| {
            let m = format!(
                "{who}: expected one JSON object such as {{\"moment_n_m\": 1.5}}, found `{}` ({e})",
                line.trim()
            );
            self.failed = Some(m.clone());
            ControllerError(m)
        })?;
        match parsed.get("moment_n_m").and_then(|v| v.as_f64()) {
            Some(m) if m.is_finite() => Ok(DeviceCommand { moment_n_m: m }),
            _ => {
                let m = format!("{who}: expected a finite number `moment_n_m` in its answer, found `{}`", line.trim());
                self.failed = Some(m.clone());
                Err(ControllerError(m))
            }
        }
    }
}
