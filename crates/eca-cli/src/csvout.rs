//! Where the output of a command goes ([`Sink`]: stdout, or a file written
//! atomically, or a device written in place). Tables are written by
//! [`CsvOut`] (the `eca-io` crate's CSV writer, re-exported here).

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::error::{CliError, Result};

pub use eca_io::csv::CsvOut;

/// Where the output of a command goes.
///
/// What `-o PATH` does depends on what `PATH` is (docs/reliability.md):
///
/// * a regular file, or a name that does not exist yet: the output is written
///   to a temporary file in the same directory and renamed over the
///   destination by [`Sink::commit`]. A failed run drops the sink and with it
///   the temporary file, so it leaves no output file behind (and an existing
///   file of that name untouched). An existing file keeps its permissions.
/// * a symbolic link: it is followed (through every link of a chain); the file
///   it names is replaced as above and the link stays a link.
/// * anything else that exists — a character or block device (`/dev/null`,
///   `/dev/stdout`, a terminal), a FIFO, a socket: it is opened and written in
///   place, never replaced; a write error (`/dev/full`) ends the command with
///   exit code 1.
pub struct Sink {
    target: Target,
}

enum Target {
    Stdout(io::StdoutLock<'static>),
    File {
        // Declared before the guard: the file is removed, then untracked.
        tmp: NamedTempFile,
        _guard: crate::signals::Tracked,
        dest: PathBuf,
    },
    InPlace {
        file: fs::File,
        dest: PathBuf,
    },
}

/// Most links followed in a chain of symbolic links (as the kernel's limit).
const MAX_SYMLINKS: usize = 40;

/// Follows `p` through symbolic links to the path it finally names (which
/// need not exist: a dangling link names the file to create).
fn follow_links(p: &Path) -> Result<PathBuf> {
    let mut p = p.to_path_buf();
    for _ in 0..MAX_SYMLINKS {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = fs::read_link(&p).map_err(|e| {
                    CliError::input(format!("-o {}: cannot read the link ({e})", p.display()))
                })?;
                p = if to.is_absolute() {
                    to
                } else {
                    match p.parent() {
                        Some(d) => d.join(to),
                        None => to,
                    }
                };
            }
            _ => return Ok(p),
        }
    }
    Err(CliError::input(format!(
        "-o {}: more than {MAX_SYMLINKS} symbolic links in a chain; allowed: a file path",
        p.display()
    )))
}

impl Sink {
    /// Opens the output: stdout for `None` or `-`, else `path` (see the type's
    /// doc for what each kind of path gets).
    pub fn open(path: Option<&Path>) -> Result<Sink> {
        let target = match path {
            None => Target::Stdout(io::stdout().lock()),
            Some(p) if p.as_os_str() == "-" => Target::Stdout(io::stdout().lock()),
            Some(given) => {
                let p = follow_links(given)?;
                let meta = fs::metadata(&p).ok();
                if meta.as_ref().is_some_and(|m| m.is_dir()) {
                    return Err(CliError::input(format!(
                        "-o {}: is a directory; allowed: a file path in an existing directory",
                        given.display()
                    )));
                }
                if meta.as_ref().is_some_and(|m| !m.is_file()) {
                    // A device, FIFO or socket: written in place, never replaced.
                    let file = fs::OpenOptions::new().write(true).open(&p).map_err(|e| {
                        CliError::input(format!(
                            "-o {}: cannot open for writing ({e}); allowed: a writable file or \
                             device",
                            given.display()
                        ))
                    })?;
                    return Ok(Sink {
                        target: Target::InPlace {
                            file,
                            dest: given.to_path_buf(),
                        },
                    });
                }
                let dir = match p.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d,
                    _ => Path::new("."),
                };
                if !dir.is_dir() {
                    return Err(CliError::input(format!(
                        "-o {}: the directory `{}` does not exist; allowed: a file path in an \
                         existing, writable directory",
                        given.display(),
                        dir.display()
                    )));
                }
                let mut builder = tempfile::Builder::new();
                builder.prefix(".eca-").suffix(".tmp");
                #[cfg(unix)]
                {
                    // An existing file keeps its mode; a new one gets ordinary
                    // file permissions (subject to the umask), not the private
                    // 0600 of a temporary file.
                    use std::os::unix::fs::PermissionsExt;
                    let mode = meta
                        .as_ref()
                        .map_or(0o666, |m| m.permissions().mode() & 0o7777);
                    builder.permissions(fs::Permissions::from_mode(mode));
                }
                let tmp = builder.tempfile_in(dir).map_err(|e| {
                    CliError::input(format!(
                        "-o {}: cannot create a file in `{}` ({}); allowed: a file path in an \
                         existing, writable directory",
                        given.display(),
                        dir.display(),
                        // tempfile appends the random temporary path: drop it.
                        e.to_string().split(" at path ").next().unwrap_or_default()
                    ))
                })?;
                let _guard = crate::signals::track(tmp.path());
                Target::File {
                    tmp,
                    _guard,
                    dest: p,
                }
            }
        };
        Ok(Sink { target })
    }

    /// Whether the output is a terminal (stdout, or `-o` naming one).
    pub fn is_terminal(&self) -> bool {
        use std::io::IsTerminal;
        match &self.target {
            Target::Stdout(s) => s.is_terminal(),
            Target::File { .. } => false,
            Target::InPlace { file, .. } => file.is_terminal(),
        }
    }

    /// The writer to write the output to (unbuffered: wrap it in a buffer
    /// or give it to a [`CsvOut`]).
    pub fn writer(&mut self) -> Box<dyn Write + '_> {
        match &mut self.target {
            Target::Stdout(s) => Box::new(s),
            Target::File { tmp, .. } => Box::new(tmp.as_file_mut()),
            Target::InPlace { file, .. } => Box::new(file),
        }
    }

    /// Finishes the output: flushes stdout or the device, or moves the
    /// temporary file to its destination.
    pub fn commit(self) -> Result<()> {
        match self.target {
            Target::Stdout(mut s) => s.flush().map_err(|e| CliError::io("writing stdout", &e)),
            Target::InPlace { mut file, dest } => file
                .flush()
                .map_err(|e| CliError::io(format_args!("-o {}: writing", dest.display()), &e)),
            Target::File { tmp, dest, .. } => {
                tmp.persist(&dest).map_err(|e| {
                    CliError::failure(format!("-o {}: cannot write ({})", dest.display(), e.error))
                })?;
                Ok(())
            }
        }
    }
}
