//! Clean-up on the signals that can be caught.
//!
//! Output files are written to a temporary file and renamed at the end
//! ([`crate::csvout::Sink`]). A temporary file is registered here while it
//! exists; on SIGINT (Ctrl-C), SIGTERM, SIGHUP or SIGQUIT a watcher thread
//! removes every registered file and then ends the process the way the
//! signal would have (the shell sees "killed by SIGINT", exit status 130).
//! SIGKILL cannot be caught: after `kill -9` a `.eca-*.tmp` file can remain
//! next to the destination.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, Once};

static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn temps() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the lock leaves the list intact: keep using it.
    TEMPS.lock().unwrap_or_else(|e| e.into_inner())
}

/// A registered temporary file; dropping it unregisters the path (drop it
/// after the file is removed or renamed).
#[derive(Debug)]
pub struct Tracked(PathBuf);

impl Drop for Tracked {
    fn drop(&mut self) {
        let mut t = temps();
        if let Some(i) = t.iter().position(|p| *p == self.0) {
            t.swap_remove(i);
        }
    }
}

/// Registers `path` to be removed if the process is ended by a signal, and
/// installs the watcher on first use.
pub fn track(path: &Path) -> Tracked {
    install();
    temps().push(path.to_path_buf());
    Tracked(path.to_path_buf())
}

/// The paths registered now (for tests).
pub fn tracked() -> Vec<PathBuf> {
    temps().clone()
}

fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
        // Without the watcher a signal still ends the process; only the
        // clean-up is lost, so a failure to install it is not an error.
        let Ok(mut signals) =
            signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP, SIGQUIT])
        else {
            return;
        };
        let spawned = std::thread::Builder::new()
            .name("eca-signals".into())
            .spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    // Hold the lock to the end: nothing registers or renames
                    // behind our back.
                    let t = temps();
                    for p in t.iter() {
                        let _ = std::fs::remove_file(p);
                    }
                    let _ = signal_hook::low_level::emulate_default_handler(sig);
                    std::process::exit(128 + sig);
                }
            });
        drop(spawned);
    });
}
