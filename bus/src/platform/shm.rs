//! Named POSIX shared memory of a run (`/dev/shm/<prefix>...`): the segment of step words and
//! the per-topic mailboxes map their objects through [`map_named_shm`].

/// A shared-memory object could not be opened, sized or mapped.
#[derive(Debug, thiserror::Error)]
pub enum ShmError {
    /// The name holds a NUL byte.
    #[error("shared-memory name {0:?} holds a NUL byte")]
    BadName(String),
    /// `shm_open` failed.
    #[error("shm_open {name:?}: {source}")]
    Open {
        /// Object name.
        name: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// `ftruncate` failed.
    #[error("ftruncate {name:?}: {source}")]
    Truncate {
        /// Object name.
        name: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The object was made by a process speaking another layout version.
    #[error("{name:?} has layout version {found}; this build of the bus speaks version {ours} (is a library or binary of another build in the run?)")]
    Layout {
        /// Object name.
        name: String,
        /// Version found.
        found: u32,
        /// This build's version.
        ours: u32,
    },
    /// The object exists and is not this user's alone (another user made or opened it up).
    #[error("{name:?} is owned by uid {uid} with mode {mode:o}; the run's objects are its user's alone (0600)")]
    NotOurs {
        /// Object name.
        name: String,
        /// Its owner.
        uid: u32,
        /// Its mode.
        mode: u32,
    },
    /// `mmap` failed.
    #[error("mmap {name:?}: {source}")]
    Map {
        /// Object name.
        name: String,
        /// The OS error.
        source: std::io::Error,
    },
}

/// Opens (or creates, zero-filled) the POSIX shared-memory object `name` (`/<prefix>...`),
/// grows it to `size` bytes (idempotent: every opener does it) and maps it shared,
/// read-write, owner-only. The step segment and the per-topic mailboxes both use it. It is
/// created with `O_EXCL` (0600); one that exists already is used only if it is this user's
/// and owner-only ([`ShmError::NotOurs`]: nobody else planted or opened it up).
pub fn map_named_shm(name: &str, size: usize) -> Result<*mut u8, ShmError> {
    let fd = open_named_shm(name)?;
    let os = |f: fn(String, std::io::Error) -> ShmError| {
        f(name.to_string(), std::io::Error::last_os_error())
    };
    let fd = std::os::fd::IntoRawFd::into_raw_fd(fd);
    // SAFETY: plain POSIX shared memory calls on the object just opened; results are checked.
    unsafe {
        if libc::ftruncate(fd, size as libc::off_t) != 0 {
            let e = os(|name, source| ShmError::Truncate { name, source });
            libc::close(fd);
            return Err(e);
        }
        let p = libc::mmap(
            core::ptr::null_mut(),
            size,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_SHARED,
            fd,
            0,
        );
        libc::close(fd);
        if p == libc::MAP_FAILED {
            return Err(os(|name, source| ShmError::Map { name, source }));
        }
        Ok(p.cast())
    }
}

/// Opens (or creates, `O_EXCL` 0600) the POSIX shared-memory object `name` read-write; one
/// that exists already only if it is this user's and owner-only (see [`map_named_shm`]).
pub fn open_named_shm(name: &str) -> Result<std::os::fd::OwnedFd, ShmError> {
    let cname = std::ffi::CString::new(name).map_err(|_| ShmError::BadName(name.to_string()))?;
    // SAFETY: plain POSIX shared memory calls on a name of this run; results are checked.
    unsafe {
        let mut fd = libc::shm_open(
            cname.as_ptr(),
            libc::O_CREAT | libc::O_EXCL | libc::O_RDWR,
            0o600,
        );
        if fd < 0 && std::io::Error::last_os_error().raw_os_error() == Some(libc::EEXIST) {
            fd = libc::shm_open(cname.as_ptr(), libc::O_RDWR, 0);
            if fd >= 0 {
                let mut st: libc::stat = core::mem::zeroed();
                let theirs = libc::fstat(fd, &raw mut st) != 0
                    || st.st_uid != libc::geteuid()
                    || st.st_mode & 0o077 != 0;
                if theirs {
                    libc::close(fd);
                    return Err(ShmError::NotOurs {
                        name: name.to_string(),
                        uid: st.st_uid,
                        mode: st.st_mode & 0o7777,
                    });
                }
            }
        }
        if fd < 0 {
            return Err(ShmError::Open {
                name: name.to_string(),
                source: std::io::Error::last_os_error(),
            });
        }
        Ok(std::os::fd::FromRawFd::from_raw_fd(fd))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn an_object_opened_up_to_others_is_refused_naming_owner_and_mode() {
        let name = format!("/lsshmtest{}_x", std::process::id());
        assert!(!map_named_shm(&name, 4096).unwrap().is_null());
        let again = map_named_shm(&name, 4096).expect("our own, owner-only: opened again");
        assert!(!again.is_null());
        let file = format!("/dev/shm{name}");
        std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o666)).unwrap();
        let err = map_named_shm(&name, 4096).unwrap_err().to_string();
        assert!(err.contains("mode 666") && err.contains("0600"), "{err}");
        std::fs::remove_file(&file).unwrap();
    }
}
