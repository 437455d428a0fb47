//! A per-run iceoryx2 prefix and root path, so runs never see each other, and their removal.

use iceoryx2::prelude::*;
use std::fs;
use std::io;
use std::path::PathBuf;

/// Where one benchmark run keeps its iceoryx2 resources.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IoxIsolation {
    /// Prefix of every file iceoryx2 creates (shared memory in `/dev/shm` included).
    pub prefix: String,
    /// Root directory of iceoryx2's service and node files.
    pub root: PathBuf,
}

impl IoxIsolation {
    /// A prefix and root unique to this process: `rfb_<tag>_<pid>_`, `/tmp/refuel-bench/<prefix>/`.
    #[must_use]
    pub fn for_this_process(tag: &str) -> Self {
        let prefix = format!("rfb_{tag}_{}_", std::process::id());
        let root = PathBuf::from(format!("/tmp/refuel-bench/{prefix}/"));
        Self { prefix, root }
    }

    /// The global iceoryx2 config with this prefix and root path.
    pub fn config(&self) -> anyhow::Result<Config> {
        let mut config = Config::global_config().clone();
        config.global.prefix = FileName::new(self.prefix.as_bytes()).map_err(|e| {
            anyhow::anyhow!(
                "iceoryx2 prefix {:?} is not a valid file name: {e:?}",
                self.prefix
            )
        })?;
        let root = self.root.to_string_lossy();
        let root = if root.ends_with('/') {
            root.into_owned()
        } else {
            format!("{root}/")
        };
        config
            .global
            .set_root_path(&Path::new(root.as_bytes()).map_err(|e| {
                anyhow::anyhow!("iceoryx2 root path {root:?} is not a valid path: {e:?}")
            })?);
        Ok(config)
    }

    /// Removes `/dev/shm/<prefix>*` and the root directory; returns how many `/dev/shm` entries
    /// were removed. Call it after every node of the run is gone.
    pub fn remove_resources(&self) -> io::Result<usize> {
        let mut removed = 0;
        for entry in fs::read_dir("/dev/shm")? {
            let entry = entry?;
            if entry
                .file_name()
                .to_string_lossy()
                .starts_with(&self.prefix)
            {
                fs::remove_file(entry.path())?;
                removed += 1;
            }
        }
        match fs::remove_dir_all(&self.root) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
        Ok(removed)
    }

    /// Names of `/dev/shm` entries that still carry the prefix.
    pub fn leftovers(&self) -> io::Result<Vec<String>> {
        let mut left = Vec::new();
        for entry in fs::read_dir("/dev/shm")? {
            let name = entry?.file_name().to_string_lossy().into_owned();
            if name.starts_with(&self.prefix) {
                left.push(name);
            }
        }
        Ok(left)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_node_and_service_live_under_the_prefix_and_are_removed() {
        let iso = IoxIsolation::for_this_process("unittest");
        let config = iso.config().unwrap();
        assert_eq!(config.global.prefix.as_bytes(), iso.prefix.as_bytes());
        {
            let node = NodeBuilder::new()
                .config(&config)
                .create::<ipc::Service>()
                .unwrap();
            let service = node
                .service_builder(&ServiceName::new("iso-test").unwrap())
                .publish_subscribe::<u64>()
                .create()
                .unwrap();
            let publisher = service.publisher_builder().create().unwrap();
            assert!(
                !iso.leftovers().unwrap().is_empty(),
                "the publisher's shared memory should carry the prefix"
            );
            drop(publisher);
        }
        iso.remove_resources().unwrap();
        assert!(iso.leftovers().unwrap().is_empty());
        assert!(!iso.root.exists());
    }
}
