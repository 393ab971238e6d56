//! What a running command has staged (temporary files and folders) and the outside programs
//! it has started, so that SIGINT or SIGTERM removes the one and stops the other before the
//! process exits with 130 or 143: an interrupted command leaves nothing behind, as a failed
//! one does.
//!
//! Registration is a [`Guard`]: dropped (the file committed or removed, the program ended),
//! it forgets what it registered. [`install`] starts the one thread that waits for the
//! signals; the command line calls it first.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What is registered now, by guard number.
struct Registered {
    next: u64,
    paths: Vec<(u64, PathBuf)>,
    groups: Vec<(u64, u32)>,
}

static REGISTERED: Mutex<Registered> =
    Mutex::new(Registered { next: 0, paths: Vec::new(), groups: Vec::new() });

fn registered() -> std::sync::MutexGuard<'static, Registered> {
    // A panic elsewhere never makes the list unusable: it holds plain data.
    REGISTERED.lock().unwrap_or_else(|e| e.into_inner())
}

/// Keeps one path or process group registered while it lives.
#[must_use = "dropping the guard forgets the registration at once"]
#[derive(Debug)]
pub struct Guard(u64);

impl Drop for Guard {
    fn drop(&mut self) {
        let mut r = registered();
        r.paths.retain(|(k, _)| *k != self.0);
        r.groups.retain(|(k, _)| *k != self.0);
    }
}

/// Registers a staged file or folder, removed (a folder with everything in it) on a signal.
pub fn path(path: &Path) -> Guard {
    let mut r = registered();
    let k = r.next;
    r.next += 1;
    r.paths.push((k, path.to_path_buf()));
    Guard(k)
}

/// Makes a staged file or folder and registers it in one step, under the registry's lock: a
/// signal's clean-up either comes first (and exits before it is made) or removes it, so no
/// temporary is left by a signal between its making and its registration.
pub fn made<T>(
    make: impl FnOnce() -> std::io::Result<T>,
    path_of: impl FnOnce(&T) -> &Path,
) -> std::io::Result<(T, Guard)> {
    let mut r = registered();
    let made = make()?;
    let k = r.next;
    r.next += 1;
    r.paths.push((k, path_of(&made).to_path_buf()));
    Ok((made, Guard(k)))
}

/// Starts `command` as the leader of its own process group and registers the group, killed
/// on a signal. The spawn happens under the registry's lock, so a signal's clean-up either
/// comes first (and exits before the program starts) or kills it: no program is started
/// unregistered while the clean-up runs.
pub fn spawn_in_group(
    command: &mut std::process::Command,
) -> std::io::Result<(std::process::Child, Guard)> {
    #[cfg(unix)]
    std::os::unix::process::CommandExt::process_group(command, 0);
    if !SPAWNED.swap(true, std::sync::atomic::Ordering::SeqCst) {
        adopt_orphans();
    }
    let mut r = registered();
    let child = command.spawn()?;
    let k = r.next;
    r.next += 1;
    r.groups.push((k, child.id()));
    Ok((child, Guard(k)))
}

/// The paths registered now.
#[cfg(test)]
fn registered_paths() -> Vec<PathBuf> {
    registered().paths.iter().map(|(_, p)| p.clone()).collect()
}

/// Kills the process groups (SIGKILL: a program that ignores SIGTERM must not outlive us),
/// then removes the paths.
fn clean_up(r: &Registered) {
    for (_, leader) in &r.groups {
        kill_group(*leader);
    }
    kill_leftovers();
    for (_, path) in &r.paths {
        remove(path);
    }
}

/// Kills a process group with SIGKILL (one already gone is no error).
pub fn kill_group(leader: u32) {
    #[cfg(unix)]
    if let Some(pid) = rustix::process::Pid::from_raw(leader as i32) {
        let _ = rustix::process::kill_process_group(pid, rustix::process::Signal::KILL);
    }
}

/// Whether this process has started an outside program: only then can it have orphans to
/// adopt and kill (the other commands pay nothing for it).
static SPAWNED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Makes this process the reaper of the orphans its programs leave (Linux): a descendant
/// that left its program's process group (`setsid`) becomes this process's child when its
/// parent ends, so [`kill_leftovers`] still finds it. Done before the first program starts.
fn adopt_orphans() {
    #[cfg(target_os = "linux")]
    let _ = rustix::process::set_child_subreaper(Some(rustix::process::getpid()));
}

/// Kills what the command's programs left running: every child of this process (at the end
/// of a command, only adopted orphans are left) with its process group, round after round
/// while a killed one's own orphans come to this process in turn (at most 20 rounds), and
/// reaps them.
pub fn kill_leftovers() {
    if !SPAWNED.load(std::sync::atomic::Ordering::SeqCst) {
        return;
    }
    #[cfg(target_os = "linux")]
    for _ in 0..20 {
        let children = children_of(std::process::id());
        if children.is_empty() {
            return;
        }
        for pid in children {
            kill_group(pid);
            if let Some(pid) = rustix::process::Pid::from_raw(pid as i32) {
                let _ = rustix::process::kill_process(pid, rustix::process::Signal::KILL);
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
        while let Ok(Some(_)) = rustix::process::wait(rustix::process::WaitOptions::NOHANG) {}
    }
}

/// The processes whose parent is `parent`, from `/proc/PID/stat` (`PID (COMM) STATE PPID …`;
/// the command name may hold spaces and parentheses, so the fields are read after the last
/// `)`).
#[cfg(target_os = "linux")]
fn children_of(parent: u32) -> Vec<u32> {
    let Ok(entries) = std::fs::read_dir("/proc") else { return vec![] };
    entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|pid| {
            let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
            let fields = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
            fields.split_whitespace().nth(1).and_then(|p| p.parse::<u32>().ok()) == Some(parent)
        })
        .collect()
}

fn remove(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            // Other threads may still be writing into a staged folder (a report's plots):
            // `remove_dir_all` then meets a file made after it listed the folder and stops.
            // Renamed first, the folder takes no new files by its path.
            let doomed = path.with_file_name(format!(
                "{}.removing",
                path.file_name().map_or_else(Default::default, |n| n.to_string_lossy())
            ));
            let target = if std::fs::rename(path, &doomed).is_ok() { doomed } else { path.into() };
            let _ = std::fs::remove_dir_all(&target);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

/// Starts the thread that, on SIGINT, SIGTERM or SIGHUP (a closed terminal, a dropped ssh
/// session), cleans up and exits with 128 + the signal.
pub fn install() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            return;
        };
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // The list stays locked until the exit: nothing is registered or committed
                // half-way after the clean-up started.
                clean_up(&registered());
                std::process::exit(128 + signal);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn what_is_made_is_registered_with_it_and_a_failure_registers_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let (file, guard) = made(
            || tempfile::Builder::new().prefix(".sans-tmp-").tempfile_in(dir.path()),
            |t| t.path(),
        )
        .unwrap();
        assert!(registered_paths().contains(&file.path().to_path_buf()));
        drop(guard);
        assert!(!registered_paths().contains(&file.path().to_path_buf()));
        let missing = dir.path().join("no/such/folder");
        let failed =
            made(|| std::fs::create_dir(&missing).map(|_| missing.clone()), |p| p.as_path());
        assert!(failed.is_err());
        assert!(!registered_paths().contains(&missing), "nothing registered for a failure");
    }

    #[test]
    fn a_guard_registers_until_it_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        let ga = path(&a);
        let gb = path(&b);
        assert!(registered_paths().contains(&a) && registered_paths().contains(&b));
        drop(ga);
        assert!(!registered_paths().contains(&a) && registered_paths().contains(&b));
        drop(gb);
        assert!(!registered_paths().contains(&b));
    }

    #[test]
    fn clean_up_removes_registered_files_and_folders_only() {
        let dir = tempfile::tempdir().unwrap();
        let (file, folder, kept) = (
            dir.path().join(".sans-tmp-f"),
            dir.path().join(".sans-tmp-d"),
            dir.path().join("kept"),
        );
        std::fs::write(&file, "x").unwrap();
        std::fs::create_dir_all(folder.join("inner")).unwrap();
        std::fs::write(folder.join("inner/plot.svg"), "x").unwrap();
        std::fs::write(&kept, "x").unwrap();
        // Not the process's own list: other tests run beside this one.
        clean_up(&Registered {
            next: 2,
            paths: vec![(0, file.clone()), (1, folder.clone())],
            groups: vec![],
        });
        assert!(!file.exists() && !folder.exists() && kept.exists());
        let names: Vec<_> =
            std::fs::read_dir(dir.path()).unwrap().flatten().map(|e| e.file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("kept")], "nothing renamed is left either");
    }

    #[test]
    fn a_folder_still_written_into_is_removed_whole() {
        // A writer keeps making files in the staged folder while it is removed (a report's
        // plots on other threads): renamed first, it takes no new files by its path.
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join(".sans-tmp-report");
        std::fs::create_dir_all(&folder).unwrap();
        let writer = {
            let folder = folder.clone();
            std::thread::spawn(move || {
                for k in 0..2000 {
                    let _ = std::fs::write(folder.join(format!("plot-{k}.svg")), "x");
                }
            })
        };
        std::thread::sleep(std::time::Duration::from_millis(2));
        remove(&folder);
        writer.join().unwrap();
        let left: Vec<_> =
            std::fs::read_dir(dir.path()).unwrap().flatten().map(|e| e.file_name()).collect();
        assert!(left.is_empty(), "left {left:?}");
    }
}
