//! The one atomic file writer of vidloc: the bytes go to a temporary file in the destination's
//! directory (so the rename stays on one file system), which is flushed and `fsync`ed, renamed
//! over the destination, and the directory is `fsync`ed so the rename itself survives a crash.
//! A kill or a full disk never leaves a half-written file under the final name; a failed write
//! removes its temporary file.
//!
//! Inside a staging directory that is published as a whole (written under a temporary name and
//! renamed into place once complete, as `vidloc synth` does), the per-file temporary, `fsync` and
//! rename are redundant: [`Commit::Staged`] writes the file plainly and [`sync_staged`] makes all
//! of them durable with one call before the directory is published. Measured on the demo's
//! aliased scene (14 400 frames, three files each): the renderer's threads spent most of their
//! time blocked in the two `fsync`s per file (`strace -c`: 7 204 `fsync` calls for 1 200 frames,
//! 28 % of the system time; 17 s of CPU against 55 s wall for the whole scene).
//!
//! The functions return [`std::io::Error`] so that every crate wraps it in its own error type
//! with the path it concerns.

use std::io::Write;
use std::path::Path;

use crate::DataError;

fn parent(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A temporary-file builder in the destination's directory whose file gets the permissions an
/// ordinary `File::create` gives (0o666 less the umask), not `tempfile`'s private 0o600: the
/// artefacts are renamed into place and must stay readable by whoever could read a plain file.
fn builder<'a>() -> tempfile::Builder<'a, 'a> {
    let mut b = tempfile::Builder::new();
    b.prefix(".tmp-");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b
}

/// Make the last rename in `dir` durable (a no-op where directories cannot be opened).
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    std::fs::File::open(dir)?.sync_all()?;
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// How a file is committed to disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Commit {
    /// Temporary file, `fsync`, rename over the destination, `fsync` of the directory.
    Atomic,
    /// A plain write, for a file inside a staging directory that [`sync_staged`] syncs and the
    /// caller then publishes (renames into place) as a whole.
    Staged,
}

/// Writes `path` with whatever `fill` writes, committed as `commit` says; parent directories are
/// created.
pub fn write_committed(
    path: &Path,
    commit: Commit,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    match commit {
        Commit::Atomic => write_with(path, fill),
        Commit::Staged => {
            std::fs::create_dir_all(parent(path))?;
            let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
            fill(&mut w)?;
            w.flush()
        }
    }
}

/// Makes every file written under the staging directory `dir` durable, before it is published:
/// one `syncfs` of its file system on Linux, elsewhere an `fsync` of each file under `dir`.
pub fn sync_staged(dir: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        let handle = std::fs::File::open(dir)?;
        rustix::fs::syncfs(&handle).map_err(std::io::Error::from)
    }
    #[cfg(not(target_os = "linux"))]
    {
        for entry in std::fs::read_dir(dir)? {
            let entry = entry?;
            if entry.file_type()?.is_dir() {
                sync_staged(&entry.path())?;
            } else {
                std::fs::File::open(entry.path())?.sync_all()?;
            }
        }
        sync_dir(dir)
    }
}

/// Publishes the finished staging directory `staged` as `target`, the one way vidloc publishes a
/// directory (synthetic scenes, TUM exports, checkpoints): makes everything under it durable
/// ([`sync_staged`]); if `target` exists, moves it to `aside` first (a stale `aside` — left by a
/// kill after the next step — is removed before); renames `staged` to `target`; removes `aside`.
/// At every instant `target` or `aside` is a complete directory. Without `aside`, `target` must
/// not exist. If the final rename fails, the old directory is moved back.
pub fn publish_dir(staged: &Path, target: &Path, aside: Option<&Path>) -> std::io::Result<()> {
    sync_staged(staged)?;
    let moved_aside = match aside {
        Some(aside) if target.exists() => {
            if aside.exists() {
                std::fs::remove_dir_all(aside)?;
            }
            std::fs::rename(target, aside)?;
            Some(aside)
        }
        _ => None,
    };
    if let Err(e) = std::fs::rename(staged, target) {
        if let Some(aside) = moved_aside {
            let _ = std::fs::rename(aside, target);
        }
        return Err(e);
    }
    sync_dir(parent(target))?;
    if let Some(aside) = aside.filter(|a| a.exists()) {
        std::fs::remove_dir_all(aside)?;
    }
    Ok(())
}

/// Writes `path` atomically with whatever `fill` writes; parent directories are created.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = parent(path);
    std::fs::create_dir_all(dir)?;
    let mut tmp = builder().tempfile_in(dir)?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        fill(&mut w)?;
        w.flush()?;
    }
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    sync_dir(dir)
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_with(path, |w| w.write_all(bytes))
}

/// Writes `path` atomically through a library that wants a file name (an image encoder that
/// picks the format from the extension): `write` gets a temporary path in the same directory
/// with the same extension; when it succeeds the file is synced and renamed into place.
pub fn write_via_path<E>(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
    io_error: impl Fn(std::io::Error) -> E,
) -> Result<(), E> {
    let dir = parent(path);
    std::fs::create_dir_all(dir).map_err(&io_error)?;
    let suffix = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let tmp = builder().suffix(&suffix).tempfile_in(dir).map_err(&io_error)?;
    write(tmp.path())?;
    let finish = || -> std::io::Result<()> {
        std::fs::File::open(tmp.path())?.sync_all()?;
        tmp.persist(path).map_err(|e| e.error)?;
        sync_dir(dir)
    };
    finish().map_err(io_error)
}

/// [`write_with`] with the error as a [`DataError`] naming `path` (vidloc-data's own writers).
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), DataError> {
    write_with(path, fill).map_err(|e| DataError::io(path, e))
}

/// [`write_committed`] with the error as a [`DataError`] naming `path`.
pub fn write_committed_data(
    path: &Path,
    commit: Commit,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), DataError> {
    write_committed(path, commit, fill).map_err(|e| DataError::io(path, e))
}

/// [`write_bytes`] with the error as a [`DataError`] naming `path`.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), DataError> {
    write_bytes(path, bytes).map_err(|e| DataError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_staged_write_is_a_plain_file_and_the_sync_succeeds() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("seq").join("a.txt");
        write_committed(&path, Commit::Staged, |w| w.write_all(b"staged")).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"staged");
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap()).unwrap().collect();
        assert_eq!(names.len(), 1, "no temporary file beside it");
        sync_staged(dir.path()).unwrap();
        assert!(sync_staged(&dir.path().join("missing")).is_err());
    }

    #[test]
    fn replaces_the_file_and_leaves_no_temporary_behind() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("a.txt");
        write_bytes(&path, b"one").unwrap();
        write_bytes(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let failed = write_with(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn the_file_is_readable_like_a_plainly_created_one() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain");
        std::fs::write(&plain, b"x").unwrap();
        let atomic = dir.path().join("atomic");
        write_bytes(&atomic, b"x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&atomic), mode(&plain));
    }

    #[test]
    fn a_path_writer_keeps_the_extension_until_the_rename() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("plot.png");
        write_via_path(
            &path,
            |tmp| {
                assert_eq!(tmp.extension().unwrap(), "png");
                std::fs::write(tmp, b"png")
            },
            |e| e,
        )
        .unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"png");
    }

    #[test]
    fn a_published_directory_replaces_the_old_one_and_a_stale_aside_goes() {
        let root = tempfile::tempdir().unwrap();
        let (target, aside) = (root.path().join("out"), root.path().join("out.old"));
        let stage = |text: &str| {
            let dir = root.path().join("out.tmp");
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join("f"), text).unwrap();
            dir
        };
        publish_dir(&stage("one"), &target, Some(&aside)).unwrap();
        // A kill between the two renames of an earlier publish left a complete `aside`.
        std::fs::create_dir_all(&aside).unwrap();
        publish_dir(&stage("two"), &target, Some(&aside)).unwrap();
        assert_eq!(std::fs::read_to_string(target.join("f")).unwrap(), "two");
        let mut names: Vec<_> = std::fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        assert_eq!(names, ["out"]);
        // Without an aside the target must not exist.
        assert!(publish_dir(&stage("three"), &target, None).is_err());
        assert_eq!(std::fs::read_to_string(target.join("f")).unwrap(), "two");
    }
}
