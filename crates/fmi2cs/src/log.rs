//! Logging by category: the three categories the layer reports in, and the logger of one
//! instance (the importer's callback, its environment, which categories are on).

use crate::types::{ERROR, Logger, OK, Status, WARNING};
use std::ffi::{CString, c_char, c_void};

/// The debug-logging categories (declared in `LogCategories`, accepted by `fmi2SetDebugLogging`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogCategory {
    /// Mode changes, the resource location, and the model's own events.
    Events = 0,
    /// fmi2Warning messages.
    Warning = 1,
    /// fmi2Error messages: illegal call sequences, bad arguments, rejected values.
    Error = 2,
    /// The first failure of each condition of the certificate's envelope
    /// (`formation_law::envelope`), logged once per condition with its time and values.
    Envelope = 3,
}

impl LogCategory {
    pub const ALL: [LogCategory; 4] = [
        LogCategory::Events,
        LogCategory::Warning,
        LogCategory::Error,
        LogCategory::Envelope,
    ];

    /// The category's name in the model description.
    pub const fn name(self) -> &'static str {
        match self {
            LogCategory::Events => "logEvents",
            LogCategory::Warning => "logStatusWarning",
            LogCategory::Error => "logStatusError",
            LogCategory::Envelope => "logEnvelope",
        }
    }

    /// The category called `name`, if declared.
    pub fn by_name(name: &str) -> Option<LogCategory> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// FMI 3.0's `fmi3LogMessageCallback(instanceEnvironment, status, category, message)`: not
/// variadic, no instance name (FMI 3.0, section 2.3.5).
pub type LogMessage3 = Option<
    unsafe extern "C" fn(
        env: *mut c_void,
        status: Status,
        category: *const c_char,
        message: *const c_char,
    ),
>;

/// Where an instance's messages go: the importer's callback of the layer that instantiated it.
#[derive(Clone, Copy)]
enum Sink {
    /// `fmi2CallbackLogger`, called as `(env, name, status, category, "%s", message)`.
    Fmi2(Logger),
    /// `fmi3LogMessageCallback`.
    Fmi3(LogMessage3),
}

/// The logger of one instance: the importer's callback and environment, copied at
/// `fmi2Instantiate` / `fmi3InstantiateCoSimulation`, and which categories reach it.
pub struct Log {
    name: CString,
    sink: Sink,
    env: *mut c_void,
    /// Per [`LogCategory`]: whether its messages reach the logger.
    enabled: [bool; 4],
}

impl Log {
    /// The FMI 2.0 logger of instance `name` (categories all on if `logging_on`; warnings and
    /// errors are always on until `fmi2SetDebugLogging` turns them off).
    pub fn new(name: CString, logger: Logger, env: *mut c_void, logging_on: bool) -> Log {
        Log {
            name,
            sink: Sink::Fmi2(logger),
            env,
            enabled: [logging_on, true, true, logging_on],
        }
    }

    /// The FMI 3.0 logger of instance `name` (the same categories and defaults as [`Log::new`]).
    pub fn fmi3(name: CString, callback: LogMessage3, env: *mut c_void, logging_on: bool) -> Log {
        Log {
            name,
            sink: Sink::Fmi3(callback),
            env,
            enabled: [logging_on, true, true, logging_on],
        }
    }

    /// Sends `message` to the logger if `category` is enabled (FMI 2.0: through the `"%s"`
    /// format).
    pub fn log(&self, status: Status, category: LogCategory, message: &str) {
        if !self.enabled[category as usize] {
            return;
        }
        match self.sink {
            // SAFETY: logger and env are the importer's, copied together at fmi2Instantiate.
            Sink::Fmi2(logger) => unsafe {
                log_to(logger, self.env, &self.name, status, category, message)
            },
            // SAFETY: callback and env are the importer's, copied together at
            // fmi3InstantiateCoSimulation.
            Sink::Fmi3(callback) => unsafe {
                log_to3(callback, self.env, status, category, message)
            },
        }
    }

    /// Logs `message` as an error and returns fmi2Error.
    pub fn error(&self, message: &str) -> Status {
        self.log(ERROR, LogCategory::Error, message);
        ERROR
    }

    /// Logs `message` as a warning and returns fmi2Warning.
    pub fn warn(&self, message: &str) -> Status {
        self.log(WARNING, LogCategory::Warning, message);
        WARNING
    }

    /// Logs `message` in category logEvents.
    pub fn event(&self, message: &str) {
        self.log(OK, LogCategory::Events, message);
    }

    /// Logs `message` in category logEnvelope (status OK: leaving the envelope is a fact about
    /// the run, not an error of the call).
    pub fn envelope(&self, message: &str) {
        self.log(OK, LogCategory::Envelope, message);
    }

    /// Enables or disables categories (all when `names` is empty). Unknown names are rejected
    /// before anything changes.
    pub fn set_debug_logging(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        let mut picked = Vec::with_capacity(names.len());
        for name in names {
            match LogCategory::by_name(name) {
                Some(c) => picked.push(c),
                None => {
                    let declared: Vec<&str> = LogCategory::ALL.iter().map(|c| c.name()).collect();
                    return Err(format!(
                        "unknown log category `{name}`; declared: {}",
                        declared.join(", ")
                    ));
                }
            }
        }
        if picked.is_empty() {
            self.enabled = [on; 4];
        } else {
            for c in picked {
                self.enabled[c as usize] = on;
            }
        }
        Ok(())
    }
}

/// Calls `logger` (if any) as `logger(env, name, status, category, "%s", message)`.
///
/// # Safety
/// `logger` and `env` must be the pair the importer passed in its `fmi2CallbackFunctions`.
pub unsafe fn log_to(
    logger: Logger,
    env: *mut c_void,
    name: &CString,
    status: Status,
    category: LogCategory,
    message: &str,
) {
    let Some(logger) = logger else { return };
    let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
    let cat = CString::new(category.name()).unwrap_or_default();
    // SAFETY: the importer's logger takes the format and one C string for "%s".
    unsafe {
        logger(
            env,
            name.as_ptr(),
            status,
            cat.as_ptr(),
            c"%s".as_ptr(),
            text.as_ptr(),
        )
    };
}

/// Calls `callback` (if any) as `callback(env, status, category, message)`.
///
/// # Safety
/// `callback` and `env` must be the pair the importer passed to `fmi3InstantiateCoSimulation`.
pub unsafe fn log_to3(
    callback: LogMessage3,
    env: *mut c_void,
    status: Status,
    category: LogCategory,
    message: &str,
) {
    let Some(callback) = callback else { return };
    let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
    let cat = CString::new(category.name()).unwrap_or_default();
    // SAFETY: the importer's callback takes the environment, the status and two C strings that
    // live for the call.
    unsafe { callback(env, status, cat.as_ptr(), text.as_ptr()) };
}
