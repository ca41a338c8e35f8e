//! What an FMU said: its `fmi2CallbackLogger` messages, which the `fmi` crate forwards to the
//! `log` crate (module path `logger`, the instance's name as the target), kept per thread (the
//! FMU calls the logger on the thread that called it), the last [`KEPT`] of them, so that an FMI
//! call that fails can show the FMU's own reason (`fmi2Instantiate ...: Error instantiating
//! import; the FMU logged: leader [error]: GUID ... does not match`).

use std::cell::RefCell;
use std::collections::VecDeque;

/// How many of the latest messages a thread keeps.
pub const KEPT: usize = 16;

thread_local! {
    static MESSAGES: RefCell<VecDeque<String>> = const { RefCell::new(VecDeque::new()) };
}

/// The `log` sink: records the FMUs' messages and drops everything else.
struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }

    fn log(&self, record: &log::Record) {
        if record.module_path() != Some("logger") {
            return;
        }
        let line = format!(
            "{} [{}]: {}",
            record.target(),
            record.level().as_str().to_lowercase(),
            record.args()
        );
        MESSAGES.with(|m| {
            let mut m = m.borrow_mut();
            if m.len() == KEPT {
                m.pop_front();
            }
            m.push_back(line);
        });
    }

    fn flush(&self) {}
}

static CAPTURE: Capture = Capture;

/// Installs the capture as the process's `log` logger, once (if a program installed its own
/// logger first, the messages go there instead and errors show none).
pub fn install() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if log::set_logger(&CAPTURE).is_ok() {
            log::set_max_level(log::LevelFilter::Info);
        }
    });
}

/// Forgets this thread's messages (before a call whose messages are wanted alone).
pub fn clear() {
    MESSAGES.with(|m| m.borrow_mut().clear());
}

/// This thread's messages since the last [`take`] or [`clear`], oldest first, and forgets them.
pub fn take() -> Vec<String> {
    MESSAGES.with(|m| m.borrow_mut().drain(..).collect())
}

/// An FMI error with the messages the FMU logged before it (its `source()` is the error).
#[derive(Debug)]
pub struct Logged {
    error: formation_sim::error::Source,
    messages: Vec<String>,
}

impl Logged {
    /// `error` with this thread's messages ([`take`]).
    pub fn new(error: impl Into<formation_sim::error::Source>) -> Logged {
        Logged {
            error: error.into(),
            messages: take(),
        }
    }
}

impl std::fmt::Display for Logged {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.error)?;
        if !self.messages.is_empty() {
            write!(f, "; the FMU logged: {}", self.messages.join("; "))?;
        }
        Ok(())
    }
}

impl std::error::Error for Logged {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&*self.error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fmus_messages_are_kept_per_thread_and_shown_with_the_error() {
        install();
        clear();
        let record = |msg: &str| {
            log::logger().log(
                &log::Record::builder()
                    .args(format_args!("{msg}"))
                    .level(log::Level::Error)
                    .module_path(Some("logger"))
                    .target("leader")
                    .build(),
            )
        };
        record("GUID {x} does not match");
        // Another module's log lines are not the FMU's.
        log::logger().log(
            &log::Record::builder()
                .args(format_args!("trace"))
                .module_path(Some("fmi::fmi2"))
                .build(),
        );
        let e = Logged::new("Error instantiating import");
        assert_eq!(
            e.to_string(),
            "Error instantiating import; the FMU logged: leader [error]: GUID {x} does not match"
        );
        assert!(take().is_empty(), "taken");
        for i in 0..KEPT + 3 {
            record(&format!("m{i}"));
        }
        let kept = take();
        assert_eq!(kept.len(), KEPT);
        assert!(kept[0].ends_with(": m3"), "{kept:?}");
        assert!(
            std::thread::spawn(take).join().unwrap().is_empty(),
            "per thread"
        );
    }
}
