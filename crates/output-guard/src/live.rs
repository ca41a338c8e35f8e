//! The partial outputs of this process that are live right now, and what SIGINT / SIGTERM do
//! with them: a watcher thread (signal-hook's iterator, so nothing runs inside the signal
//! handler itself) removes every live partial file and staging folder, prints one line to
//! stderr, and exits with 128 + the signal (130 for SIGINT, 143 for SIGTERM).
//!
//! Committing an output holds the same lock as the watcher, so a signal that arrives during a
//! rename waits for it: an output is either wholly in place or wholly gone, never half-moved.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, Once};

/// The live partial outputs: (id, path).
static LIVE: Mutex<Vec<(u64, PathBuf)>> = Mutex::new(Vec::new());
static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
static INSTALL: Once = Once::new();

/// The registry, even after a thread panicked while holding it.
pub(crate) fn lock() -> MutexGuard<'static, Vec<(u64, PathBuf)>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Records `path` as a live partial output and makes it with `make`, both under the lock (so a
/// signal either comes first, and the process exits before `make`, or finds `path` registered);
/// installs the signal watcher if it is not yet. The id unregisters it.
pub(crate) fn register<T>(
    path: PathBuf,
    make: impl FnOnce(&std::path::Path) -> std::io::Result<T>,
) -> std::io::Result<(u64, T)> {
    install();
    let id = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut live = lock();
    let made = make(&path)?;
    live.push((id, path));
    Ok((id, made))
}

/// Forgets the entry `id` in the locked registry `live`.
pub(crate) fn unregister(live: &mut Vec<(u64, PathBuf)>, id: u64) {
    live.retain(|(i, _)| *i != id);
}

/// Removes a partial file or a staging folder, retrying a folder a few times while other
/// threads of the run may still be creating files in it; and the scratch files a writer named
/// after it (`NAME.partial-PID-N.*` beside it: the names are this process's own).
pub(crate) fn remove(path: &std::path::Path) {
    remove_one(path);
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
        return;
    };
    let dir = if dir.as_os_str().is_empty() {
        std::path::Path::new(".")
    } else {
        dir
    };
    let mut prefix = name.to_os_string();
    prefix.push(".");
    let prefix = prefix.to_string_lossy().into_owned();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                remove_one(&e.path());
            }
        }
    }
}

fn remove_one(path: &std::path::Path) {
    for _ in 0..20 {
        let gone = match std::fs::symlink_metadata(path) {
            Err(_) => return,
            Ok(m) if m.is_dir() => std::fs::remove_dir_all(path),
            Ok(_) => std::fs::remove_file(path),
        };
        if gone.is_ok() {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// The program's name for the one-line message (the file name of `argv[0]`).
fn program() -> String {
    std::env::args_os()
        .next()
        .map(PathBuf::from)
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "program".into())
}

/// Installs the SIGINT / SIGTERM watcher (once per process; later calls do nothing). Every
/// partial output of this crate installs it when it is created; a binary calls this at the top
/// of `main` so that a signal before its first output also exits 130 / 143 with the message.
pub fn install() {
    INSTALL.call_once(|| {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
            return; // the default action (termination) stays in force
        };
        let spawned = std::thread::Builder::new()
            .name("output-guard-signals".into())
            .spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    on_signal(sig);
                }
            });
        drop(spawned);
    });
}

/// What the watcher does on `sig`: remove, say so in one line, exit 128 + sig.
fn on_signal(sig: i32) -> ! {
    let name = if sig == signal_hook::consts::SIGINT {
        "SIGINT"
    } else {
        "SIGTERM"
    };
    let live = lock();
    // A second pass a moment later: a thread that was creating a partial output's folder
    // (`create_dir_all`) when the first pass removed it may have made it again; it then waits
    // for this lock, so nothing comes back after the second pass.
    for pass in 0..2 {
        if pass > 0 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        for (_, p) in live.iter() {
            remove(p);
        }
    }
    let removed: Vec<String> = live.iter().map(|(_, p)| p.display().to_string()).collect();
    let what = if removed.is_empty() {
        String::new()
    } else {
        format!("; removed the partial output {}", removed.join(", "))
    };
    eprintln!("{}: interrupted by {name}{what}", program());
    // `_exit`, not `std::process::exit`: the other threads are still running, and the exit
    // handlers of the libraries they are inside (OpenBLAS's, under the designer's solver) crash
    // when they run beside them ("BLAS : Bad memory unallocation", then SIGSEGV: exit status 139
    // instead of 143, seen on `designer sweep-b` interrupted by SIGTERM). stderr is unbuffered, so
    // the message is out; the partial outputs are already removed.
    // SAFETY: `_exit` ends the process at once; it takes no pointer and touches no Rust state.
    unsafe { libc::_exit(128 + sig) }
}
