//! Every command's inputs and outputs, declared from its parsed arguments before it does any
//! work, and the rules that hold for all of them checked there at once: an output never names
//! an input or another output, never lies inside a folder that is read, a folder output
//! replaces only what [`atomic::check_folder_target`] allows and holds no input. The command
//! line builds one [`IoPlan`] per command (`cli::io_plan`) and checks it first; a test walks
//! clap's command tree so that no path argument of any command escapes it. Writing itself
//! (staging, all or none, devices written in place, clean-up on signals) is [`atomic`]'s.

use std::path::{Component, Path, PathBuf};

use crate::io::atomic::{self, Replaces};

/// What a path argument is to its command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A file that is read.
    Input,
    /// A folder searched for inputs (`--fixtures`): no output may be it or hold it.
    InputFolder,
    /// A file that is written (`-`: standard output).
    Output,
    /// A folder that is written as a whole.
    OutputFolder(Replaces),
}

/// One declared path: the flag (or positional's name) that gave it, as the user typed it.
#[derive(Debug, Clone, PartialEq)]
pub struct Declared {
    pub flag: String,
    pub path: PathBuf,
    pub role: Role,
}

/// A command's declared inputs and outputs.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct IoPlan {
    pub declared: Vec<Declared>,
}

impl IoPlan {
    pub fn new() -> Self {
        IoPlan::default()
    }

    pub fn with(mut self, flag: &str, path: &Path, role: Role) -> Self {
        self.declared.push(Declared { flag: flag.to_string(), path: path.to_path_buf(), role });
        self
    }

    pub fn input(self, flag: &str, path: &Path) -> Self {
        self.with(flag, path, Role::Input)
    }

    pub fn output(self, flag: &str, path: &Path) -> Self {
        self.with(flag, path, Role::Output)
    }

    pub fn input_folder(self, flag: &str, path: &Path) -> Self {
        self.with(flag, path, Role::InputFolder)
    }

    pub fn output_folder(self, flag: &str, path: &Path, replaces: Replaces) -> Self {
        self.with(flag, path, Role::OutputFolder(replaces))
    }

    /// An optional flag's input, when given.
    pub fn input_if(self, flag: &str, path: &Option<PathBuf>) -> Self {
        match path {
            Some(path) => self.input(flag, path),
            None => self,
        }
    }

    /// An optional flag's output, when given.
    pub fn output_if(self, flag: &str, path: &Option<PathBuf>) -> Self {
        match path {
            Some(path) => self.output(flag, path),
            None => self,
        }
    }

    /// Every declared path's flag, once each, in declaration order.
    pub fn flags(&self) -> Vec<&str> {
        let mut flags: Vec<&str> = vec![];
        for d in &self.declared {
            if !flags.contains(&d.flag.as_str()) {
                flags.push(&d.flag);
            }
        }
        flags
    }

    /// Refuses the plan, naming the flags, if an output could destroy an input, another
    /// output or a folder it must not replace.
    pub fn check(&self) -> anyhow::Result<()> {
        let inputs: Vec<&Declared> = self
            .declared
            .iter()
            .filter(|d| matches!(d.role, Role::Input | Role::InputFolder))
            .collect();
        let mut outputs: Vec<&Declared> = vec![];
        for out in
            self.declared.iter().filter(|d| matches!(d.role, Role::Output | Role::OutputFolder(_)))
        {
            if out.path.as_os_str() == "-" || atomic::is_special(&out.path) {
                // Standard output, a device or a FIFO: written into, never replaced.
                continue;
            }
            if let Role::OutputFolder(replaces) = out.role {
                atomic::check_folder_target(&out.flag, &out.path, replaces)?;
            } else {
                anyhow::ensure!(
                    !out.path.is_dir(),
                    "{} {} is a folder: expected a file to write",
                    out.flag,
                    out.path.display()
                );
            }
            for input in &inputs {
                refuse_overlap(out, input, "refusing to overwrite an input")?;
            }
            for other in &outputs {
                refuse_overlap(out, other, "each output needs its own file")?;
            }
            outputs.push(out);
        }
        Ok(())
    }
}

/// Refuses `out` where it is `other`, lies inside `other` (a folder), or, a folder itself,
/// holds `other`.
fn refuse_overlap(out: &Declared, other: &Declared, why: &str) -> anyhow::Result<()> {
    if other.path.as_os_str() == "-" || atomic::is_special(&other.path) {
        return Ok(());
    }
    let (o, p) = (identity(&out.path), identity(&other.path));
    let (shown, other_shown) = (
        format!("{} {}", out.flag, out.path.display()),
        format!("{} {}", other.flag, other.path.display()),
    );
    anyhow::ensure!(o != p, "{shown} names the same file as {other_shown}: {why}");
    // Inside a folder that is read is allowed (a report beside the fixtures it checks: the
    // files read are declared one by one where they could be replaced); inside a folder that
    // is replaced as a whole is not.
    if matches!(other.role, Role::OutputFolder(_)) {
        anyhow::ensure!(!o.starts_with(&p), "{shown} lies inside {other_shown}: {why}");
    }
    if matches!(out.role, Role::OutputFolder(_)) {
        anyhow::ensure!(
            !p.starts_with(&o),
            "{shown} holds {other_shown}, which it would replace: {why}"
        );
    }
    Ok(())
}

/// The file or folder a path names, for comparing: its longest existing ancestor resolved
/// (symlinks followed), then the rest of it (`.` and `..` applied first, by name).
pub fn identity(path: &Path) -> PathBuf {
    let absolute = normalised(&if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    });
    let mut known = absolute.clone();
    let mut rest = vec![];
    while std::fs::canonicalize(&known).is_err() {
        match (known.file_name(), known.parent()) {
            (Some(name), Some(parent)) => {
                rest.push(name.to_os_string());
                known = parent.to_path_buf();
            }
            _ => return absolute,
        }
    }
    let mut identity = std::fs::canonicalize(&known).unwrap_or(known);
    for name in rest.iter().rev() {
        identity.push(name);
    }
    identity
}

fn normalised(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(plan: IoPlan) -> String {
        format!("{:#}", plan.check().unwrap_err())
    }

    #[test]
    fn an_output_naming_an_input_or_another_output_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let m = dir.path().join("m.dat");
        std::fs::write(&m, "x").unwrap();
        let e = refused(
            IoPlan::new()
                .input("--mission", &m)
                .output("--out", &dir.path().join("./sub/../m.dat")),
        );
        assert!(
            e.contains("--out")
                && e.contains("--mission")
                && e.contains("refusing to overwrite an input"),
            "{e}"
        );
        let o = dir.path().join("o.csv");
        assert!(refused(
            IoPlan::new().input("--mission", &m).output("--out", &o).output("--script", &o)
        )
        .contains("each output needs its own file"));
        assert!(IoPlan::new().input("--mission", &m).output("--out", &o).check().is_ok());
        assert!(refused(IoPlan::new().output("--out", dir.path()))
            .contains("is a folder: expected a file"));
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_to_an_input_is_the_input() {
        let dir = tempfile::tempdir().unwrap();
        let m = dir.path().join("m.dat");
        std::fs::write(&m, "x").unwrap();
        let link = dir.path().join("link.dat");
        std::os::unix::fs::symlink(&m, &link).unwrap();
        assert!(refused(IoPlan::new().input("--mission", &m).output("--out", &link))
            .contains("refusing to overwrite an input"));
    }

    #[test]
    fn a_searched_folder_is_never_replaced_and_may_hold_outputs() {
        let dir = tempfile::tempdir().unwrap();
        let fx = dir.path().join("fx");
        std::fs::create_dir(&fx).unwrap();
        let check = Role::OutputFolder(Replaces::Made("check"));
        let e = refused(
            IoPlan::new().with("--fixtures", &fx, Role::InputFolder).with("--report", &fx, check),
        );
        assert!(e.contains("names the same file as --fixtures"), "{e}");
        std::fs::write(dir.path().join(atomic::MARKER), "made by `sans check`: the next `sans check` that writes here replaces this folder as a whole\n").unwrap();
        let e = refused(IoPlan::new().with("--fixtures", &fx, Role::InputFolder).with(
            "--report",
            dir.path(),
            check,
        ));
        assert!(e.contains("holds --fixtures"), "{e}");
        assert!(IoPlan::new()
            .with("--fixtures", &fx, Role::InputFolder)
            .with("--report", &fx.join("report"), check)
            .check()
            .is_ok());
        let e =
            refused(IoPlan::new().with("--report", &fx, check).output("--out", &fx.join("a.csv")));
        assert!(e.contains("lies inside --report"), "{e}");
    }

    #[test]
    fn a_folder_output_never_holds_an_input() {
        let dir = tempfile::tempdir().unwrap();
        let source = dir.path().join("work/gps.csv");
        std::fs::create_dir_all(source.parent().unwrap()).unwrap();
        std::fs::write(&source, "x").unwrap();
        let report = dir.path().join("work");
        let e = refused(IoPlan::new().input("SOURCES", &source).with(
            "--report",
            &report,
            Role::OutputFolder(Replaces::Made("check")),
        ));
        // The folder holds a file sans did not write: refused for that first.
        assert!(e.contains("did not write"), "{e}");
        std::fs::write(report.join(atomic::MARKER), "made by `sans check`: the next `sans check` that writes here replaces this folder as a whole\n").unwrap();
        let e = refused(IoPlan::new().input("SOURCES", &source).with(
            "--report",
            &report,
            Role::OutputFolder(Replaces::Made("check")),
        ));
        assert!(e.contains("holds SOURCES") && e.contains("refusing to overwrite an input"), "{e}");
    }

    #[test]
    fn folder_targets_are_replaced_only_when_empty_or_made_by_the_same_command() {
        let dir = tempfile::tempdir().unwrap();
        let check = Role::OutputFolder(Replaces::Made("check"));
        let mywork = dir.path().join("mywork");
        std::fs::create_dir(&mywork).unwrap();
        assert!(
            IoPlan::new().with("--report", &mywork, check).check().is_ok(),
            "an empty folder may be filled"
        );
        std::fs::write(mywork.join("thesis.tex"), "x").unwrap();
        assert!(
            refused(IoPlan::new().with("--report", &mywork, check)).contains("--report")
                && mywork.join("thesis.tex").exists()
        );
        let notes = dir.path().join("notes.txt");
        std::fs::write(&notes, "x").unwrap();
        assert!(refused(IoPlan::new().with(
            "--out",
            &notes,
            Role::OutputFolder(Replaces::Made("reproduce"))
        ))
        .contains("is not a folder"));
        assert!(refused(IoPlan::new().with("--out", Path::new("."), check))
            .contains("refusing to replace the current folder"));
        let staged =
            atomic::StagedDir::new(&dir.path().join("report"), Replaces::Made("check")).unwrap();
        staged.commit().unwrap();
        assert!(
            IoPlan::new().with("--report", &dir.path().join("report"), check).check().is_ok(),
            "made by check: replaced by check"
        );
        let e = refused(IoPlan::new().with(
            "--out",
            &dir.path().join("report"),
            Role::OutputFolder(Replaces::Made("reproduce")),
        ));
        assert!(e.contains("`sans reproduce` did not write"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_standard_output_are_never_compared_or_refused() {
        let null = Path::new("/dev/null");
        assert!(IoPlan::new()
            .input("--mission", null)
            .output("--out", null)
            .output("--script", null)
            .output("--estimate", Path::new("-"))
            .check()
            .is_ok());
    }

    #[test]
    fn identity_resolves_what_exists_and_applies_the_rest() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().canonicalize().unwrap();
        assert_eq!(identity(&dir.path().join("a/b/../c")), real.join("a/c"));
        assert_eq!(identity(&dir.path().join("./x")), real.join("x"));
    }
}
