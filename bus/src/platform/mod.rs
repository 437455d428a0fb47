//! Platform shims, the bottom layer: POSIX shared memory, CPU pinning, and facts about live
//! processes read from `/proc`. Nothing here knows of steps, roles or runs.
//!
//! - [`shm`]: a named POSIX shared-memory object mapped into this process.
//! - [`pin`]: pinning this process, or another by pid, to one CPU.
//! - [`procfs`]: whether a pid is alive or stopped, read from `/proc/<pid>/stat`.

pub mod pin;
pub mod procfs;
pub mod shm;
