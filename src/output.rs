//! Files the program writes, beside the pipeline: each is replaced whole or not at all. The new
//! contents go to a hidden file in the same folder, then a rename puts it in place, so a reader
//! (or a crash) sees either the old file or the new one, never half of either. Recordings stream
//! for a whole run and are written in place instead (`record`).

use std::io;
use std::path::{Path, PathBuf};

/// Writes `contents` to `path`, replacing what was there in one step.
pub fn replace(path: &Path, contents: impl AsRef<[u8]>) -> io::Result<()> {
    let partial = partial_path(path);
    let written = std::fs::write(&partial, contents).and_then(|()| std::fs::rename(&partial, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written
}

/// `dir/.name.<pid>.partial`: in the same folder, so the rename never crosses file systems.
fn partial_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or("output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.partial", std::process::id()))
}

/// Whether `a` and `b` name the same existing file (the same file by identity: through links,
/// `./`, `..` and hard links alike).
pub fn same_file(a: &Path, b: &Path) -> bool {
    same_file::is_same_file(a, b).unwrap_or(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("shovel-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    /// The old contents are replaced by the new, and nothing else is left in the folder.
    #[test]
    fn a_file_is_replaced_whole_and_leaves_nothing_beside_it() {
        let dir = temp_dir("replace");
        let path = dir.join("plan.csv");
        std::fs::write(&path, "old").expect("write");
        replace(&path, "new").expect("replace");
        assert_eq!(std::fs::read_to_string(&path).expect("read"), "new");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .expect("dir")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names, ["plan.csv"]);
    }

    /// A write that cannot happen leaves the old file as it was and no partial file.
    #[test]
    fn a_failed_replacement_keeps_the_old_file() {
        let dir = temp_dir("fail");
        let path = dir.join("plan.csv");
        std::fs::create_dir_all(&path).expect("a folder where the file would go");
        assert!(replace(&path, "new").is_err());
        assert!(path.is_dir());
        assert_eq!(std::fs::read_dir(&dir).expect("dir").count(), 1);
    }

    /// The same file through another spelling or a hard link is the same; a missing one is not.
    #[test]
    fn the_same_file_is_known_by_identity() {
        let dir = temp_dir("same");
        let path = dir.join("a.dig");
        std::fs::write(&path, "routine r {}").expect("write");
        let link = dir.join("b.dig");
        std::fs::hard_link(&path, &link).expect("hard link");
        assert!(same_file(&path, &dir.join(".").join("a.dig")));
        assert!(same_file(&path, &link));
        assert!(!same_file(&path, &dir.join("missing.dig")));
    }
}
