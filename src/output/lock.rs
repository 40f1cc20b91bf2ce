//! An exclusive lock on an output folder, so two runs never write into one folder: the second
//! is refused before it reads or writes anything there. The lock is the operating system's
//! advisory file lock on `DIR/.bladesail.lock` (`flock` on Unix, `LockFileEx` on Windows), held
//! while the returned guard lives and released by the system when the process ends, killed or
//! not, so a stale lock never needs cleaning up.

use crate::error::{Error, Result};
use std::fs::{File, OpenOptions, TryLockError};
use std::path::Path;

/// The lock file's name inside the locked folder.
pub const LOCK_FILE: &str = ".bladesail.lock";

/// Further tries, 50 ms apart, before a held lock is taken as another run's.
const LOCK_ATTEMPTS: usize = 10;

/// Holds the lock on a folder until dropped.
#[derive(Debug)]
pub struct OutputLock {
    _file: File,
}

/// Creates `dir` if needed and checks that a file can be made in it, leaving nothing behind:
/// for a single run, so a bad `--out` fails before the simulation rather than after it.
pub fn check_writable(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
    let probe = dir.join(format!(".bladesail-probe-{}", std::process::id()));
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| Error::output(dir, format!("cannot write here: {e}")))?;
    std::fs::remove_file(&probe).map_err(|e| Error::output(&probe, e))
}

/// Whether a run holds `dir`'s lock now. Probing takes the lock for an instant, which is why
/// [`lock_output_dir`] tries a few times before it refuses.
pub fn is_locked(dir: &Path) -> bool {
    File::open(dir.join(LOCK_FILE))
        .is_ok_and(|file| matches!(file.try_lock_shared(), Err(TryLockError::WouldBlock)))
}

/// Creates `dir` if needed and locks it for this process; refuses when another holds it (for
/// longer than a probe's instant: `bladesail status` checks the locks of running shards).
pub fn lock_output_dir(dir: &Path) -> Result<OutputLock> {
    std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
    let path = dir.join(LOCK_FILE);
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| Error::output(&path, e))?;
    let mut attempt = file.try_lock();
    for _ in 0..LOCK_ATTEMPTS {
        if !matches!(attempt, Err(TryLockError::WouldBlock)) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
        attempt = file.try_lock();
    }
    match attempt {
        Ok(()) => Ok(OutputLock { _file: file }),
        Err(TryLockError::WouldBlock) => Err(Error::output(
            dir,
            "another bladesail run is writing to this folder; wait for it to finish or give \
             another --out",
        )),
        Err(TryLockError::Error(e)) => Err(Error::output(&path, format!("cannot lock: {e}"))),
    }
}
