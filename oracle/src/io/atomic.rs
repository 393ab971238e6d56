//! Output files are written to a temporary file beside the target and renamed over it, so a
//! failed run never leaves a half-written or clobbered file; a command with several outputs
//! stages them all ([`Staged`]) and renames them only once the last one is written.
//!
//! The rules every command keeps: all outputs or none; an output that names an input is
//! refused before anything runs ([`crate::io::io_plan`]); a replaced file keeps its mode, an output
//! that is a symlink is written through to its target (a dangling one too, creating it), and one
//! that is a device or a FIFO is written into, never replaced; a folder output replaces only a folder the same command made
//! ([`MARKER`]) or an empty one; what is staged is removed on SIGINT or SIGTERM
//! ([`crate::io::cleanup`]); temporary files are named `.sans-tmp-*`, so a killed run's leftovers
//! are recognisable: the next write into that folder removes those older than an hour, and
//! `sans clean` removes them on request ([`clean`]).

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::Context;

/// The prefix of every temporary file the suite writes.
pub const TEMP_PREFIX: &str = ".sans-tmp-";

/// Outputs of one command, each written beside its target; [`Staged::commit`] renames them.
/// Dropped without a commit, every staged file is removed and every target left as it was.
/// An output that exists and is not a regular file (a device such as `/dev/null`, a FIFO,
/// `/dev/stdout`) is never replaced: it is staged in the system's temporary folder and
/// written into in place at the commit.
#[derive(Default)]
pub struct Staged {
    files: Vec<StagedFile>,
}

struct StagedFile {
    temp: tempfile::NamedTempFile,
    target: PathBuf,
    in_place: bool,
    _registered: crate::io::cleanup::Guard,
}

/// Whether `path` exists and is something other than a regular file or a folder (after
/// following symlinks): a device, a FIFO, a socket.
pub fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

impl Staged {
    pub fn new() -> Self {
        Staged::default()
    }

    /// Writes the future content of `path` through `write`.
    pub fn add(
        &mut self,
        path: &Path,
        write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> anyhow::Result<()> {
        let in_place = is_special(path);
        let target = if in_place { path.to_path_buf() } else { resolve_symlink(path) };
        anyhow::ensure!(
            in_place || !self.files.iter().any(|f| f.target == target),
            "{} is named twice as an output",
            path.display()
        );
        anyhow::ensure!(
            !target.is_dir(),
            "{} is a folder: expected a file to write",
            path.display()
        );
        let dir = match target.parent() {
            _ if in_place => std::env::temp_dir(),
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        remove_stale_temporaries(&dir);
        let (temp, registered) = crate::io::cleanup::made(
            || tempfile::Builder::new().prefix(TEMP_PREFIX).tempfile_in(&dir),
            |t| t.path(),
        )
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
        {
            let mut out = BufWriter::new(WrittenBack::new(temp.as_file()));
            write(&mut out).with_context(|| format!("cannot write {}", path.display()))?;
            out.flush().with_context(|| format!("cannot write {}", path.display()))?;
        }
        if let Some(meta) = std::fs::metadata(&target).ok().filter(|m| m.is_file()) {
            // A replaced file keeps its mode (a new one gets the temporary's 0600 otherwise).
            let _ = std::fs::set_permissions(temp.path(), meta.permissions());
        } else {
            set_default_mode(temp.path());
        }
        self.files.push(StagedFile { temp, target, in_place, _registered: registered });
        Ok(())
    }

    pub fn add_bytes(&mut self, path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
        self.add(path, |out| out.write_all(bytes))
    }

    /// Writes the outputs that are written in place (devices, FIFOs), then renames every
    /// other staged file over its target.
    pub fn commit(self) -> anyhow::Result<()> {
        let (special, files): (Vec<StagedFile>, Vec<StagedFile>) =
            self.files.into_iter().partition(|f| f.in_place);
        for f in special {
            let copy = || -> io::Result<()> {
                let mut from = std::fs::File::open(f.temp.path())?;
                let mut to = std::fs::OpenOptions::new().write(true).open(&f.target)?;
                io::copy(&mut from, &mut to)?;
                to.flush()
            };
            copy().with_context(|| format!("cannot write {}", f.target.display()))?;
        }
        for f in files {
            f.temp
                .persist(&f.target)
                .with_context(|| format!("cannot rename the output to {}", f.target.display()))?;
        }
        Ok(())
    }
}

/// How much of a staged file is written between two [`WrittenBack`] advices.
const ADVISE_BYTES: u64 = 1 << 20;

/// A staged file's writer that, every [`ADVISE_BYTES`], tells the kernel the text written
/// before is not needed in memory (`posix_fadvise(POSIX_FADV_DONTNEED)`, advice only): that
/// starts its writeback and drops the pages already written back. A long output then goes to
/// disk while it is written, not all at once at the rename (ext4 writes back a file renamed
/// over another first, `auto_da_alloc`, so that a crash leaves the old file or the new one),
/// and its written pages' memory is used again for the next ones instead of fresh memory,
/// which this suite's machine makes dear (docs/performance.md). The file's content is unchanged.
struct WrittenBack<'f> {
    file: &'f std::fs::File,
    written: u64,
    /// Where the last advice ended, and the one before it: each advice covers both last
    /// stretches, the earlier one's pages being written back by then.
    advised: (u64, u64),
}

impl<'f> WrittenBack<'f> {
    fn new(file: &'f std::fs::File) -> Self {
        WrittenBack { file, written: 0, advised: (0, 0) }
    }
}

impl Write for WrittenBack<'_> {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        let n = self.file.write(bytes)?;
        self.written += n as u64;
        let (before, last) = self.advised;
        if self.written - last >= ADVISE_BYTES {
            advise_written_back(self.file, before, self.written - before);
            self.advised = (last, self.written);
        }
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

#[cfg(any(target_os = "linux", target_os = "android", target_os = "freebsd"))]
fn advise_written_back(file: &std::fs::File, offset: u64, length: u64) {
    // Advice: a file system that takes none writes as before.
    let _ = rustix::fs::fadvise(
        file,
        offset,
        std::num::NonZeroU64::new(length),
        rustix::fs::Advice::DontNeed,
    );
}

#[cfg(not(any(target_os = "linux", target_os = "android", target_os = "freebsd")))]
fn advise_written_back(_: &std::fs::File, _: u64, _: u64) {}

#[cfg(unix)]
fn set_default_mode(path: &Path) {
    use std::os::unix::fs::PermissionsExt;
    // What a plain `create` gives under the usual umask 022.
    let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o644));
}

#[cfg(not(unix))]
fn set_default_mode(_: &Path) {}

/// The file a symlink leads to, link after link (so that writing replaces the file it points
/// to, not the link), also where that file does not exist yet: a dangling link is written
/// through too, creating its target. At most 40 links are followed, as the kernel does.
fn resolve_symlink(path: &Path) -> PathBuf {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        let is_link = std::fs::symlink_metadata(&current).is_ok_and(|m| m.file_type().is_symlink());
        let Some(next) = is_link.then(|| std::fs::read_link(&current).ok()).flatten() else {
            break;
        };
        current = match current.parent() {
            Some(dir) if next.is_relative() => dir.join(next),
            _ => next,
        };
    }
    current
}

/// How old a temporary must be before a later run takes it for a killed run's leftover: far
/// longer than any one command writes, so a concurrent run's files are never touched.
pub const STALE_AFTER: Duration = Duration::from_secs(3600);

/// Removes `.sans-tmp-*` files older than [`STALE_AFTER`] in `dir`: what a killed run left.
fn remove_stale_temporaries(dir: &Path) {
    let _ = remove_temporaries(dir, STALE_AFTER, &mut |_| {});
}

/// Removes the `.sans-tmp-*` entries in `dir` not modified for `min_age`, calling `removed`
/// with each one's path; returns the bytes freed.
fn remove_temporaries(
    dir: &Path,
    min_age: Duration,
    removed: &mut dyn FnMut(&Path),
) -> io::Result<u64> {
    let mut freed = 0;
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        if !entry.file_name().to_string_lossy().starts_with(TEMP_PREFIX) {
            continue;
        }
        let age = entry.metadata()?.modified()?.elapsed().unwrap_or_default();
        if age >= min_age {
            let path = entry.path();
            let size = size_of_tree(&path);
            if entry.file_type()?.is_dir() {
                std::fs::remove_dir_all(&path)?;
            } else {
                std::fs::remove_file(&path)?;
            }
            removed(&path);
            freed += size;
        }
    }
    Ok(freed)
}

fn size_of_tree(path: &Path) -> u64 {
    let Ok(meta) = std::fs::symlink_metadata(path) else { return 0 };
    if !meta.is_dir() {
        return meta.len();
    }
    std::fs::read_dir(path).into_iter().flatten().flatten().map(|e| size_of_tree(&e.path())).sum()
}

/// What `sans clean` found and removed.
#[derive(Debug, Default, PartialEq)]
pub struct Cleaned {
    pub removed: Vec<PathBuf>,
    pub bytes: u64,
}

/// `sans clean`: removes the `.sans-tmp-*` entries not modified for `min_age` in `root` and
/// its folders down to `max_depth` levels (symlinks and `.git` are not followed; a temporary
/// folder is removed whole, not searched).
pub fn clean(root: &Path, min_age: Duration, max_depth: usize) -> anyhow::Result<Cleaned> {
    let mut cleaned = Cleaned::default();
    let mut folders = vec![(root.to_path_buf(), 0)];
    while let Some((dir, depth)) = folders.pop() {
        let mut removed = |p: &Path| cleaned.removed.push(p.to_path_buf());
        cleaned.bytes += remove_temporaries(&dir, min_age, &mut removed)
            .with_context(|| format!("cannot clean {}", dir.display()))?;
        if depth == max_depth {
            continue;
        }
        for entry in std::fs::read_dir(&dir)
            .with_context(|| format!("cannot read {}", dir.display()))?
            .flatten()
        {
            if entry.file_type().is_ok_and(|t| t.is_dir()) && entry.file_name() != ".git" {
                folders.push((entry.path(), depth + 1));
            }
        }
    }
    cleaned.removed.sort();
    Ok(cleaned)
}

/// Writes `path` through `write`; on any error the target is left as it was.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> anyhow::Result<()> {
    let mut staged = Staged::new();
    staged.add(path, write)?;
    staged.commit()
}

/// Writes bytes atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_atomically(path, |out| out.write_all(bytes))
}

/// The file a folder output gets that says which command made it: the next run of that
/// command may replace the folder, nothing else may.
pub const MARKER: &str = ".sans-output";

/// Which existing folder an output folder may replace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Replaces {
    /// An empty folder, or one this command made before (its [`MARKER`] names the command,
    /// e.g. `check`).
    Made(&'static str),
    /// An empty folder, or, with `force`, an imported fixture (its `fixture.toml` has a
    /// `mapping`): `sans fixture add --force`.
    Fixture { force: bool },
}

fn marker_text(command: &str) -> String {
    format!("made by `sans {command}`: the next `sans {command}` that writes here replaces this folder as a whole\n")
}

/// Refuses, before anything is written, an output folder that must not be replaced: a file,
/// the current folder or one above it, or a folder with content this command did not make.
pub fn check_folder_target(flag: &str, target: &Path, replaces: Replaces) -> anyhow::Result<()> {
    let shown = target.display();
    anyhow::ensure!(target.file_name().is_some(), "{flag} {shown}: refusing to replace the current folder or one above it; expected a new or empty folder's name");
    if let (Ok(here), Ok(t)) =
        (std::env::current_dir().and_then(|d| d.canonicalize()), target.canonicalize())
    {
        anyhow::ensure!(
            !here.starts_with(&t),
            "{flag} {shown} is the current folder or one above it: refusing to replace it"
        );
    }
    let Ok(meta) = std::fs::symlink_metadata(target) else { return Ok(()) };
    anyhow::ensure!(
        meta.is_dir(),
        "{flag} {shown} exists and is not a folder: refusing to replace it with one"
    );
    let mut entries =
        std::fs::read_dir(target).with_context(|| format!("{flag}: cannot read {shown}"))?;
    if entries.next().is_none() {
        return Ok(());
    }
    match replaces {
        Replaces::Made(command) => {
            let made = std::fs::read_to_string(target.join(MARKER))
                .is_ok_and(|t| t == marker_text(command))
                || made_before_markers(target, command);
            anyhow::ensure!(made, "{flag} {shown} holds files `sans {command}` did not write (no {MARKER} of its own): refusing to replace them; name a new or empty folder");
        }
        Replaces::Fixture { force } => {
            let manifest = target.join("fixture.toml");
            let imported =
                crate::io::manifest::Manifest::read(&manifest).is_ok_and(|m| m.mapping.is_some());
            anyhow::ensure!(imported, "{shown} exists and is not a fixture `sans fixture add` made (no fixture.toml with a mapping): refusing to replace it");
            anyhow::ensure!(force, "{shown} already exists; pass --force to overwrite it");
        }
    }
    Ok(())
}

/// Whether `folder` is what `sans check` or `sans reproduce` wrote before folders were marked:
/// its own file at the top (`check.txt` and `check.json`, or `CLAIMS.md`) and nothing but
/// the report's kinds of file (svg, html, json, txt, md) in it.
fn made_before_markers(folder: &Path, command: &str) -> bool {
    let own: &[&str] = match command {
        "check" => &["check.txt", "check.json"],
        "reproduce" => &["CLAIMS.md"],
        _ => return false,
    };
    fn only_report_files(dir: &Path) -> bool {
        std::fs::read_dir(dir).into_iter().flatten().all(|e| {
            let Ok(e) = e else { return false };
            let path = e.path();
            match e.file_type() {
                Ok(t) if t.is_dir() => only_report_files(&path),
                Ok(t) if t.is_file() => path.extension().is_some_and(|x| {
                    ["svg", "html", "json", "txt", "md"].contains(&x.to_string_lossy().as_ref())
                }),
                _ => false,
            }
        })
    }
    own.iter().all(|f| folder.join(f).is_file()) && only_report_files(folder)
}

/// A folder built beside its target and swapped in as a whole by [`StagedDir::commit`];
/// dropped without a commit, it is removed and the target left as it was. It replaces only
/// what [`check_folder_target`] allows.
pub struct StagedDir {
    /// `None` once committed.
    staging: Option<tempfile::TempDir>,
    target: PathBuf,
    /// The folders above the target that making it created, deepest first: removed again
    /// (those left empty) when the folder is not committed, so a failed command leaves none.
    created: Vec<PathBuf>,
    _registered: crate::io::cleanup::Guard,
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        drop(self.staging.take());
        for folder in &self.created {
            // Only an empty folder goes: after a commit they hold the target.
            let _ = std::fs::remove_dir(folder);
        }
    }
}

impl StagedDir {
    pub fn new(target: &Path, replaces: Replaces) -> anyhow::Result<StagedDir> {
        check_folder_target("the output folder", target, replaces)?;
        let parent =
            target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let created: Vec<PathBuf> = parent
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
            .map(Path::to_path_buf)
            .collect();
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
        remove_stale_temporaries(parent);
        let (staging, registered) = crate::io::cleanup::made(
            || tempfile::Builder::new().prefix(TEMP_PREFIX).tempdir_in(parent),
            |t| t.path(),
        )
        .with_context(|| format!("cannot write in {}", parent.display()))?;
        set_default_dir_mode(staging.path());
        if let Replaces::Made(command) = replaces {
            write_bytes(&staging.path().join(MARKER), marker_text(command).as_bytes())?;
        }
        Ok(StagedDir {
            staging: Some(staging),
            target: target.to_path_buf(),
            created,
            _registered: registered,
        })
    }

    /// Where to write the folder's files.
    pub fn path(&self) -> &Path {
        self.staging.as_ref().expect("staged until committed").path()
    }

    /// Replaces the target folder (if any) with the staged one.
    pub fn commit(mut self) -> anyhow::Result<()> {
        let parent = self
            .target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        let staged = self.staging.take().expect("committed once").keep();
        let swap = || -> anyhow::Result<()> {
            if self.target.exists() {
                // Not registered for removal on a signal: until the second rename it holds
                // the only copy of the old folder.
                let old = tempfile::Builder::new().prefix(TEMP_PREFIX).tempdir_in(&parent)?.keep();
                if let Err(e) = std::fs::rename(&self.target, old.join("old")) {
                    // The old folder stays where it was; its would-be holder goes.
                    let _ = std::fs::remove_dir(&old);
                    return Err(e.into());
                }
                if let Err(e) = std::fs::rename(&staged, &self.target) {
                    let _ = std::fs::rename(old.join("old"), &self.target);
                    let _ = std::fs::remove_dir(&old);
                    return Err(e.into());
                }
                std::fs::remove_dir_all(&old)?;
            } else {
                std::fs::rename(&staged, &self.target)?;
            }
            Ok(())
        };
        let swapped = swap()
            .with_context(|| format!("cannot move the new folder into {}", self.target.display()));
        if swapped.is_err() {
            let _ = std::fs::remove_dir_all(&staged);
        }
        swapped
    }
}

#[cfg(unix)]
fn set_default_dir_mode(path: &Path) {
    use std::os::unix::fs::PermissionsExt;
    let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755));
}

#[cfg(not(unix))]
fn set_default_dir_mode(_: &Path) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn a_symlink_output_is_written_through_even_when_its_target_is_missing() {
        let dir = tempfile::tempdir().unwrap();
        let (link, target) = (dir.path().join("out.csv"), dir.path().join("sub/real.csv"));
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        std::os::unix::fs::symlink("sub/real.csv", &link).unwrap();
        write_bytes(&link, b"new\n").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "still a link");
        assert_eq!(std::fs::read(&target).unwrap(), b"new\n", "its target made");
        // A chain of two links to an existing file: the file is replaced, both links stay.
        let second = dir.path().join("again.csv");
        std::os::unix::fs::symlink(&link, &second).unwrap();
        write_bytes(&second, b"newer\n").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"newer\n");
        assert!(std::fs::symlink_metadata(&second).unwrap().file_type().is_symlink());
    }

    #[test]
    fn failed_write_leaves_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        std::fs::write(&path, "old").unwrap();
        let err = write_atomically(&path, |out| {
            out.write_all(b"half")?;
            Err(io::Error::other("boom"))
        });
        assert!(err.is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary left behind");
        write_bytes(&path, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
    }

    /// The advice follows the writing a stretch of [`ADVISE_BYTES`] at a time, each one
    /// covering the last two stretches, and the file is what was written.
    #[test]
    fn a_long_staged_file_is_advised_written_back_as_it_grows() {
        let dir = tempfile::tempdir().unwrap();
        let file = std::fs::File::create(dir.path().join("long.csv")).unwrap();
        let mut out = WrittenBack::new(&file);
        let piece: Vec<u8> = (0..64 << 10).map(|k| (k % 251) as u8).collect();
        let mut marks = vec![];
        for _ in 0..(3 * ADVISE_BYTES as usize + (200 << 10)) / piece.len() {
            out.write_all(&piece).unwrap();
            if marks.last() != Some(&out.advised) {
                marks.push(out.advised);
            }
        }
        out.flush().unwrap();
        let m = ADVISE_BYTES;
        assert_eq!(marks, vec![(0, 0), (0, m), (m, 2 * m), (2 * m, 3 * m)]);
        let written = std::fs::read(dir.path().join("long.csv")).unwrap();
        assert_eq!(written.len() as u64, out.written);
        assert!(written.chunks(piece.len()).all(|c| c == piece.as_slice()));
    }

    #[test]
    fn staged_outputs_are_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::write(&a, "old a").unwrap();
        let mut staged = Staged::new();
        staged.add_bytes(&a, b"new a").unwrap();
        assert!(staged.add(&b, |_| Err(io::Error::other("boom"))).is_err());
        drop(staged);
        assert_eq!(
            std::fs::read_to_string(&a).unwrap(),
            "old a",
            "the first output is not replaced when the second fails"
        );
        assert!(!b.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary left behind");
    }

    #[cfg(unix)]
    #[test]
    fn a_replaced_file_keeps_its_mode_and_a_symlink_is_written_through() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.csv");
        std::fs::write(&target, "old").unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_bytes(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(),
            "the link stays a link"
        );
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(std::fs::metadata(&target).unwrap().permissions().mode() & 0o777, 0o640);
        let fresh = dir.path().join("fresh.csv");
        write_bytes(&fresh, b"x").unwrap();
        assert_eq!(std::fs::metadata(&fresh).unwrap().permissions().mode() & 0o777, 0o644);
    }

    fn age(path: &Path, seconds: u64) {
        let when = std::time::SystemTime::now() - Duration::from_secs(seconds);
        std::fs::File::open(path).unwrap().set_modified(when).unwrap();
    }

    #[test]
    fn the_next_write_removes_a_killed_runs_temporaries_older_than_an_hour_only() {
        let dir = tempfile::tempdir().unwrap();
        let (old, young, other) = (
            dir.path().join(".sans-tmp-old"),
            dir.path().join(".sans-tmp-young"),
            dir.path().join("old-but-mine"),
        );
        for p in [&old, &young, &other] {
            std::fs::write(p, "leftover").unwrap();
        }
        age(&old, 3601);
        age(&other, 7200);
        age(&young, 3500);
        write_bytes(&dir.path().join("out.csv"), b"x").unwrap();
        assert!(!old.exists(), "a temporary older than an hour is a killed run's: removed");
        assert!(young.exists(), "a younger one may be a running command's: kept");
        assert!(other.exists(), "only the suite's own naming is touched");
        let report = dir.path().join("report");
        std::fs::write(&old, "again").unwrap();
        age(&old, 3601);
        StagedDir::new(&report, Replaces::Made("check")).unwrap().commit().unwrap();
        assert!(!old.exists(), "a staged folder cleans its parent too");
    }

    #[test]
    fn clean_removes_temporaries_of_every_age_below_the_root_and_reports_them() {
        let root = tempfile::tempdir().unwrap();
        let deep = root.path().join("fixtures/recorded/car");
        std::fs::create_dir_all(&deep).unwrap();
        std::fs::create_dir_all(root.path().join(".git/.sans-tmp-kept")).unwrap();
        let file = deep.join(".sans-tmp-abc");
        std::fs::write(&file, "12345").unwrap();
        let folder = root.path().join(".sans-tmp-dir");
        std::fs::create_dir_all(folder.join("inner")).unwrap();
        std::fs::write(folder.join("inner/plot.svg"), "123").unwrap();
        std::fs::write(root.path().join("keep.csv"), "x").unwrap();
        age(&file, 10);
        age(&folder, 120);
        let young = clean(root.path(), Duration::from_secs(60), 8).unwrap();
        assert_eq!(
            young.removed,
            vec![folder.clone()],
            "the 10-s-old file is younger than the minimum age"
        );
        assert_eq!(young.bytes, 3);
        let shallow = clean(root.path(), Duration::ZERO, 2).unwrap();
        assert_eq!(shallow, Cleaned::default(), "three levels down is beyond a depth of 2");
        let all = clean(root.path(), Duration::ZERO, 3).unwrap();
        assert_eq!((all.removed, all.bytes), (vec![file], 5));
        assert!(
            root.path().join("keep.csv").exists()
                && root.path().join(".git/.sans-tmp-kept").exists()
        );
    }

    #[test]
    fn a_report_an_earlier_version_wrote_is_replaced_and_nothing_else_is() {
        let dir = tempfile::tempdir().unwrap();
        let report = dir.path().join("report");
        std::fs::create_dir_all(report.join("plots")).unwrap();
        for f in ["check.txt", "check.json", "index.html", "plots/a.svg"] {
            std::fs::write(report.join(f), "x").unwrap();
        }
        assert!(check_folder_target("--report", &report, Replaces::Made("check")).is_ok());
        assert!(
            check_folder_target("--out", &report, Replaces::Made("reproduce")).is_err(),
            "not reproduce's"
        );
        std::fs::write(report.join("plots/thesis.tex"), "x").unwrap();
        assert!(
            check_folder_target("--report", &report, Replaces::Made("check")).is_err(),
            "a file a report never holds"
        );
    }

    #[test]
    fn a_folder_output_not_committed_leaves_no_folder_it_made_above_it() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("new/deeper/report");
        drop(StagedDir::new(&target, Replaces::Made("check")).unwrap());
        assert!(!dir.path().join("new").exists(), "the parents it made are gone");
        // Committed, the parents hold it and stay; an existing parent is never removed.
        StagedDir::new(&target, Replaces::Made("check")).unwrap().commit().unwrap();
        assert!(target.join(MARKER).is_file());
        std::fs::create_dir(dir.path().join("kept")).unwrap();
        drop(StagedDir::new(&dir.path().join("kept/report"), Replaces::Made("check")).unwrap());
        assert!(dir.path().join("kept").is_dir());
    }

    #[test]
    fn a_staged_folder_replaces_the_old_one_as_a_whole() {
        let dir = tempfile::tempdir().unwrap();
        let report = dir.path().join("report");
        let first = StagedDir::new(&report, Replaces::Made("check")).unwrap();
        std::fs::write(first.path().join("stale.svg"), "old plot").unwrap();
        first.commit().unwrap();
        let failed = StagedDir::new(&report, Replaces::Made("check")).unwrap();
        std::fs::write(failed.path().join("check.txt"), "half").unwrap();
        drop(failed);
        assert_eq!(
            std::fs::read_to_string(report.join("stale.svg")).unwrap(),
            "old plot",
            "a failed run leaves the old report"
        );
        let staged = StagedDir::new(&report, Replaces::Made("check")).unwrap();
        std::fs::write(staged.path().join("check.txt"), "new").unwrap();
        staged.commit().unwrap();
        assert!(!report.join("stale.svg").exists(), "no stale files");
        assert_eq!(std::fs::read_to_string(report.join("check.txt")).unwrap(), "new");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "nothing else left beside it"
        );
    }
}
