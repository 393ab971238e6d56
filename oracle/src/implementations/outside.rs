//! `exec:NAME`: an implementation outside the suite — a C, Python or embedded port — run as a
//! program through files, as declared in `implementations.toml` (README, "Outside
//! implementations").
//!
//! The protocol: the suite makes an empty scratch folder, writes the mission there as
//! `mission.dat` (the `traject.dat` form, 16 whitespace-separated fields a line; each value the
//! shortest decimal of its double reading, checked to read back to both of the suite's readings
//! exactly), and runs the declared command in that folder with `{mission}`, `{gains}`, `{out}`
//! and `{here}` replaced (also given as `SANS_MISSION`, `SANS_GAINS`, `SANS_OUT`). `{gains}` is
//! the overrides as `--gains` takes them (`k1=0.4,k3=0.2`, empty for the defaults: the program
//! uses its original's own). The program writes the common state CSV (docs/DESIGN.md) to
//! `{out}` and exits 0; anything else is an error that names it.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{bail, Context as _};
use sans_reference::{Profile, Variant};
use serde::Deserialize;

use super::{Artifacts, Implementation, Run, RunOptions};
use crate::gains::GainOverrides;
use crate::mission::{read_mission_from, write_records, Format, Mission};
use crate::states::{parse_states, StateTrajectory};
use crate::tolerance::ToleranceClass;

/// The id prefix of an outside implementation.
pub const PREFIX: &str = "exec:";
/// Where the declarations are looked for without `--implementations`.
pub const DEFAULT_FILE: &str = "implementations.toml";

/// One declared outside implementation.
#[derive(Debug, Clone, PartialEq)]
pub struct Declaration {
    pub name: String,
    /// The program and its arguments, placeholders unreplaced.
    pub command: Vec<String>,
    /// The reference profile it claims to match: it must agree with `ref-{variant}:{profile}`.
    pub profile: Profile,
    pub variant: Variant,
    /// The float class of that pair (and so the float type of its values).
    pub class: ToleranceClass,
    pub gain_names: &'static [&'static str],
    /// The declaration file (`{here}` is its folder).
    pub declared_in: PathBuf,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    implementation: Vec<Raw>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    name: String,
    command: Vec<String>,
    profile: String,
    variant: String,
    float: String,
}

/// Reads every declaration of `path`.
pub fn read_declarations(path: &Path) -> anyhow::Result<Vec<Declaration>> {
    let p = path.display();
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {p}"))?;
    let file: File = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{p}{}: {}", toml_line(&text, e.span()), e.message()))?;
    let mut out: Vec<Declaration> = vec![];
    for (k, raw) in file.implementation.into_iter().enumerate() {
        let at = format!("{p}: implementation {} (`{}`)", k + 1, raw.name);
        let declaration = declaration(raw, path).with_context(|| at.clone())?;
        anyhow::ensure!(!out.iter().any(|d| d.name == declaration.name), "{at}: declared twice");
        out.push(declaration);
    }
    Ok(out)
}

/// Where a TOML error is, as `:LINE` (1-based).
fn toml_line(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    span.map(|s| format!(":{}", text[..s.start.min(text.len())].matches('\n').count() + 1)).unwrap_or_default()
}

fn declaration(raw: Raw, path: &Path) -> anyhow::Result<Declaration> {
    anyhow::ensure!(!raw.name.is_empty() && raw.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)), "name: expected letters, digits, `-`, `_` or `.`");
    anyhow::ensure!(!raw.command.is_empty() && !raw.command[0].is_empty(), "command: expected the program and its arguments, found nothing");
    let profile = match raw.profile.as_str() {
        "lisp" => Profile::Lisp,
        "cpp" => Profile::Cpp,
        "clean" => Profile::Clean,
        other => bail!("profile: expected lisp, cpp or clean, found `{other}`"),
    };
    let variant = match raw.variant.as_str() {
        "new" => Variant::New,
        "original" | "old" => Variant::Original,
        other => bail!("variant: expected new or original, found `{other}`"),
    };
    let class = match raw.float.as_str() {
        "single" => ToleranceClass::Single,
        "double" => ToleranceClass::Double,
        "double-with-float-matrices" => ToleranceClass::DoubleWithFloatMatrices,
        other => bail!("float: expected single, double or double-with-float-matrices, found `{other}`"),
    };
    let gain_names = if profile == Profile::Cpp { crate::gains::CPP_GAINS } else { crate::gains::LISP_GAINS };
    Ok(Declaration { name: raw.name, command: raw.command, profile, variant, class, gain_names, declared_in: path.to_path_buf() })
}

/// An outside implementation, run through its declared command.
pub struct Outside(pub Declaration);

impl Outside {
    /// The declaration's folder, absolute (the command runs elsewhere).
    fn here(&self) -> anyhow::Result<PathBuf> {
        let folder = self.0.declared_in.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        folder.canonicalize().with_context(|| format!("{}: cannot resolve its folder", self.0.declared_in.display()))
    }

    /// The command with its placeholders replaced.
    fn command(&self, mission: &Path, gains: &str, out: &Path) -> anyhow::Result<Command> {
        let here = self.here()?;
        let replace = |arg: &str| arg.replace("{mission}", &mission.to_string_lossy()).replace("{gains}", gains).replace("{out}", &out.to_string_lossy()).replace("{here}", &here.to_string_lossy());
        let args: Vec<String> = self.0.command.iter().map(|a| replace(a)).collect();
        let mut command = Command::new(&args[0]);
        command.args(&args[1..]).env("SANS_MISSION", mission).env("SANS_GAINS", gains).env("SANS_OUT", out).stdin(Stdio::null());
        Ok(command)
    }

    fn id(&self) -> String {
        format!("{PREFIX}{}", self.0.name)
    }
}

/// Writes `mission` as `traject.dat` text and checks that the text reads back to the very
/// records (both readings), so the program is given exactly what the suite's filters read.
fn mission_text(mission: &Mission, path: &Path) -> anyhow::Result<Vec<u8>> {
    let mut text = vec![];
    write_records(Format::Dat, &mission.records, &mut text)?;
    let back = read_mission_from(path, text.as_slice())?;
    if let Some(k) = (0..mission.records.len()).find(|&k| back.records.get(k) != Some(&mission.records[k])) {
        bail!("record {} of the mission has no decimal text that reads back to both of its readings; it cannot be handed to an outside implementation exactly", k + 1);
    }
    Ok(text)
}

/// The last lines of a program's error output, for a message.
fn tail(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(5)..].join("\n  ")
}

impl Implementation for Outside {
    fn id(&self) -> String {
        Outside::id(self)
    }

    fn gain_names(&self) -> &'static [&'static str] {
        self.0.gain_names
    }

    fn run(&self, mission: &Mission, gains: &GainOverrides, _options: RunOptions) -> anyhow::Result<Run> {
        let id = self.id();
        gains.check_known(&id, self.gain_names())?;
        let scratch = tempfile::Builder::new().prefix("sans-exec-").tempdir().context("cannot make a scratch folder")?;
        let (mission_path, out) = (scratch.path().join("mission.dat"), scratch.path().join("states.csv"));
        std::fs::write(&mission_path, mission_text(mission, &mission_path)?).with_context(|| format!("cannot write {}", mission_path.display()))?;
        let mut command = self.command(&mission_path, &gains.to_argument(), &out)?;
        let declared = self.0.declared_in.display();
        let output = command.current_dir(scratch.path()).output().with_context(|| format!("{id}: cannot run `{}` (declared in {declared})", self.0.command[0]))?;
        if !output.status.success() {
            bail!("{id}: `{}` failed ({}); its error output ends:\n  {}", self.0.command.join(" "), output.status, tail(&output.stderr));
        }
        let text = std::fs::read_to_string(&out).with_context(|| format!("{id}: `{}` exited 0 but wrote no state CSV to {{out}}", self.0.command.join(" ")))?;
        let rows = parse_states(Path::new(&format!("{id}'s states")), &text)?;
        Ok(Run {
            states: StateTrajectory { precision: self.0.class.precision(), rows },
            events: vec![],
            failure: None,
            artifacts: Artifacts { console_out: output.stdout, console_err: output.stderr, ..Default::default() },
        })
    }
}
