//! Services left half-created by a process that died creating them.
//!
//! iceoryx2 creates a service's static config file owner-read-write (0600), writes it, and
//! makes it read-only (0400) when the service is ready; an opener that finds it still 0600
//! waits `creation_timeout` and fails with `HangsInCreation`. A creator killed in between
//! (SIGKILL, or SIGSTOP and then ended by the start watch) leaves the file 0600 for good, and
//! with it the service: every later open and create of it fails. iceoryx2's own cleanup does
//! not remove it (it cannot read a static config that is not finalized), so this module does.
//!
//! A file is abandoned when it is still 0600 and no process holds it open for writing (the
//! creator keeps its descriptor, read-write, until it finalizes; openers hold it read-only).
//! That is a fact about live processes, not a guess from the file's age: a creator that is
//! merely slow or stopped still holds it. Removers take an exclusive `flock` on the services
//! directory, so two of them cannot remove a file another one has created meanwhile (a
//! creator needs the path free, which only a remover makes it).
//!
//! A creator killed later, after it finalized the static config (0400) but before it made
//! the service's dynamic config, leaves a service that exists statically and never
//! dynamically: openers wait for the dynamic config and fail the same way. Such a file is
//! named by the opener that found the service stuck (iceoryx2's details of it have no dynamic
//! part) and removed under the same rule: nobody holds it open for writing any more.

use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};

/// The mode of a static config file iceoryx2 has not finalized yet.
const CREATING_MODE: u32 = 0o600;

/// Removes the abandoned service files in `services` (the run's iceoryx2 service
/// directory): those still being created (0600), and `stuck` (a finalized file whose
/// service has no dynamic config), when no process holds them open for writing; returns
/// those removed.
pub fn remove_abandoned(services: &Path, stuck: Option<&Path>) -> std::io::Result<Vec<PathBuf>> {
    let dir = std::fs::File::open(services)?;
    let _lock = DirLock::exclusive(&dir)?;
    let mut removed = Vec::new();
    for entry in std::fs::read_dir(services)?.flatten() {
        let path = entry.path();
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        let creating = meta.permissions().mode() & 0o777 == CREATING_MODE;
        let candidate = meta.is_file() && (creating || stuck == Some(path.as_path()));
        if candidate && !held_for_writing(meta.dev(), meta.ino()) {
            std::fs::remove_file(&path)?;
            removed.push(path);
        }
    }
    Ok(removed)
}

/// True if a process this user can inspect holds the file (device, inode) open with write
/// access (`/proc/<pid>/fdinfo/<fd>`: the open flags).
fn held_for_writing(dev: u64, ino: u64) -> bool {
    let Ok(procs) = std::fs::read_dir("/proc") else {
        return true;
    };
    for p in procs.flatten() {
        let pid = p.file_name();
        if !pid.to_string_lossy().bytes().all(|b| b.is_ascii_digit()) {
            continue;
        }
        let Ok(fds) = std::fs::read_dir(p.path().join("fd")) else {
            continue;
        };
        for fd in fds.flatten() {
            let same = std::fs::metadata(fd.path()).is_ok_and(|m| m.dev() == dev && m.ino() == ino);
            if same && opened_for_writing(&p.path().join("fdinfo").join(fd.file_name())) {
                return true;
            }
        }
    }
    false
}

/// The `flags:` line of an fdinfo file has write access (`O_WRONLY` or `O_RDWR`); an
/// unreadable one counts as writing (the file is then kept).
fn opened_for_writing(fdinfo: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(fdinfo) else {
        return true;
    };
    text.lines()
        .find_map(|l| l.strip_prefix("flags:"))
        .and_then(|f| u32::from_str_radix(f.trim(), 8).ok())
        .is_none_or(|flags| flags & libc::O_ACCMODE as u32 != libc::O_RDONLY as u32)
}

/// An exclusive `flock` on a directory, released when dropped.
struct DirLock<'a>(&'a std::fs::File);

impl<'a> DirLock<'a> {
    fn exclusive(dir: &'a std::fs::File) -> std::io::Result<Self> {
        use std::os::fd::AsRawFd;
        // SAFETY: flock on a descriptor this function borrows for the lock's lifetime.
        if unsafe { libc::flock(dir.as_raw_fd(), libc::LOCK_EX) } != 0 {
            return Err(std::io::Error::last_os_error());
        }
        Ok(Self(dir))
    }
}

impl Drop for DirLock<'_> {
    fn drop(&mut self) {
        use std::os::fd::AsRawFd;
        // SAFETY: unlocking the descriptor locked in `exclusive`, still borrowed.
        unsafe { libc::flock(self.0.as_raw_fd(), libc::LOCK_UN) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::OpenOptionsExt;

    fn creating_file(dir: &Path, name: &str) -> (PathBuf, std::fs::File) {
        let path = dir.join(name);
        let f = std::fs::OpenOptions::new()
            .create_new(true)
            .read(true)
            .write(true)
            .mode(CREATING_MODE)
            .open(&path)
            .unwrap();
        f.set_permissions(std::fs::Permissions::from_mode(CREATING_MODE))
            .unwrap();
        (path, f)
    }

    #[test]
    fn a_file_whose_creator_is_gone_is_removed_and_one_still_held_or_final_is_kept() {
        let dir = std::env::temp_dir().join(format!("lockstep-abandoned-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (gone, f) = creating_file(&dir, "gone.service");
        drop(f);
        let (held, _writer) = creating_file(&dir, "held.service");
        let (read_only, f) = creating_file(&dir, "read.service");
        drop(f);
        let _reader = std::fs::File::open(&read_only).unwrap();
        let (final_file, f) = creating_file(&dir, "final.service");
        drop(f);
        std::fs::set_permissions(&final_file, std::fs::Permissions::from_mode(0o400)).unwrap();
        let (stuck, f) = creating_file(&dir, "stuck.service");
        drop(f);
        std::fs::set_permissions(&stuck, std::fs::Permissions::from_mode(0o400)).unwrap();
        let mut removed = remove_abandoned(&dir, Some(&stuck)).unwrap();
        removed.sort();
        let mut expected = vec![gone, read_only, stuck];
        expected.sort();
        assert_eq!(removed, expected);
        assert!(held.exists() && final_file.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
