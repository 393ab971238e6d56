//! `exec:NAME`: an implementation outside the suite — a C, Python or embedded port — run as a
//! program through files, as declared in `implementations.toml` (docs/guide/outside.md, "Outside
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
use crate::io::gains::GainOverrides;
use crate::io::mission::{read_mission_from, write_records, Format, Mission};
use crate::io::states::{parse_states, StateTrajectory};
use crate::tolerance_class::ToleranceClass;

/// The id prefix of an outside implementation.
pub const PREFIX: &str = "exec:";
/// Where the declarations are looked for without `--implementations`.
pub const DEFAULT_FILE: &str = "implementations.toml";
/// How long a program may run on one mission unless its declaration says otherwise: the
/// suite's longest fixture takes a slow (interpreted, ~10⁴ records/s) port seconds.
pub const DEFAULT_TIMEOUT_S: f64 = 120.0;
/// The longest time limit taken (a day): beyond it a limit is a mistake.
pub const MAX_TIMEOUT_S: f64 = 86_400.0;

/// `--exec-timeout`: replaces every declaration's limit.
static TIMEOUT_OVERRIDE: std::sync::OnceLock<std::time::Duration> = std::sync::OnceLock::new();

/// Sets the time limit of every outside run (`--exec-timeout`), checked as `timeout_s` is.
pub fn set_timeout(seconds: f64) -> anyhow::Result<()> {
    let limit = timeout(seconds)?;
    let _ = TIMEOUT_OVERRIDE.set(limit);
    Ok(())
}

fn timeout(seconds: f64) -> anyhow::Result<std::time::Duration> {
    anyhow::ensure!(
        seconds.is_finite() && seconds > 0.0 && seconds <= MAX_TIMEOUT_S,
        "expected seconds above 0 and at most {MAX_TIMEOUT_S}, found {seconds}"
    );
    Ok(std::time::Duration::from_secs_f64(seconds))
}

/// One declared outside implementation.
#[derive(Debug, Clone, PartialEq)]
pub struct Declaration {
    pub name: String,
    /// The program and its arguments, placeholders unreplaced.
    pub command: Vec<String>,
    /// The reference profile it claims to match: it must agree with `ref-{variant}:{profile}`.
    pub profile: Profile,
    pub variant: Variant,
    /// The float class of that pair (and so the float type of its values): the claimed
    /// profile's ([`ToleranceClass::claimed_by`]), never the program's own word.
    pub class: ToleranceClass,
    pub gain_names: &'static [&'static str],
    /// The declaration file (`{here}` is its folder).
    pub declared_in: PathBuf,
    /// How long one run may take before the program is stopped.
    pub timeout: std::time::Duration,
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
    /// Optional: if given, it must be the claimed profile's class.
    float: Option<String>,
    /// Optional: the columns the program writes; if given, every column the claimed profile
    /// keeps must be among them.
    columns: Option<Vec<String>>,
    timeout_s: Option<f64>,
}

/// Reads every declaration of `path`.
pub fn read_declarations(path: &Path) -> anyhow::Result<Vec<Declaration>> {
    let p = path.display();
    let text = crate::io::bounded::read_to_string(path, crate::io::bounded::SMALL)?;
    let file: File = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{p}{}: {}", toml_line(&text, e.span()), e.message()))?;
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
    span.map(|s| format!(":{}", text[..s.start.min(text.len())].matches('\n').count() + 1))
        .unwrap_or_default()
}

fn declaration(raw: Raw, path: &Path) -> anyhow::Result<Declaration> {
    anyhow::ensure!(
        !raw.name.is_empty()
            && raw.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)),
        "name: expected letters, digits, `-`, `_` or `.`"
    );
    anyhow::ensure!(
        !raw.command.is_empty() && !raw.command[0].is_empty(),
        "command: expected the program and its arguments, found nothing"
    );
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
    let class = claimed_class(profile, raw.float.as_deref(), raw.columns.as_deref())?;
    let gain_names = if profile == Profile::Cpp {
        crate::io::gains::CPP_GAINS
    } else {
        crate::io::gains::LISP_GAINS
    };
    let timeout = timeout(raw.timeout_s.unwrap_or(DEFAULT_TIMEOUT_S)).context("timeout_s")?;
    Ok(Declaration {
        name: raw.name,
        command: raw.command,
        profile,
        variant,
        class,
        gain_names,
        declared_in: path.to_path_buf(),
        timeout,
    })
}

/// The class a declaration of `profile` is judged in: the profile's, whatever the program
/// says; a `float` that contradicts it, or `columns` without one the profile keeps, is
/// refused with what the claim implies.
fn claimed_class(
    profile: Profile,
    float: Option<&str>,
    columns: Option<&[String]>,
) -> anyhow::Result<ToleranceClass> {
    let class = ToleranceClass::claimed_by(profile);
    if let Some(float) = float {
        anyhow::ensure!(
            ["single", "double", "double-with-float-matrices"].contains(&float),
            "float: expected single, double or double-with-float-matrices, found `{float}`"
        );
        anyhow::ensure!(
            float == class.key(),
            "float: the {} profile implies `{}` (the arithmetic of its original, which sets the tolerance), found `{float}`; give `{}` or leave the key out",
            profile.name(),
            class.key(),
            class.key()
        );
    }
    if let Some(columns) = columns {
        let written = crate::io::states::Columns::parse(columns.iter().map(String::as_str))
            .map_err(|c| {
                anyhow::anyhow!(
                    "columns: expected state columns ({}), found `{c}`",
                    crate::io::states::COLUMNS.join(", ")
                )
            })?;
        let missing = super::claimed_columns(profile).without(written);
        anyhow::ensure!(
            missing.is_empty(),
            "columns: the {} profile keeps {}; a program that does not write them cannot be judged against it (missing: {})",
            profile.name(),
            super::claimed_columns(profile).names().join(", "),
            missing.names().join(", ")
        );
    }
    Ok(class)
}

/// An outside implementation, run through its declared command.
pub struct Outside(pub Declaration);

impl Outside {
    /// The declaration's folder, absolute (the command runs elsewhere).
    fn here(&self) -> anyhow::Result<PathBuf> {
        let folder = self
            .0
            .declared_in
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        folder
            .canonicalize()
            .with_context(|| format!("{}: cannot resolve its folder", self.0.declared_in.display()))
    }

    /// The command with its placeholders replaced.
    fn command(&self, mission: &Path, gains: &str, out: &Path) -> anyhow::Result<Command> {
        let here = self.here()?;
        let replace = |arg: &str| {
            arg.replace("{mission}", &mission.to_string_lossy())
                .replace("{gains}", gains)
                .replace("{out}", &out.to_string_lossy())
                .replace("{here}", &here.to_string_lossy())
        };
        let args: Vec<String> = self.0.command.iter().map(|a| replace(a)).collect();
        let mut command = Command::new(&args[0]);
        command
            .args(&args[1..])
            .env("SANS_MISSION", mission)
            .env("SANS_GAINS", gains)
            .env("SANS_OUT", out)
            .stdin(Stdio::null());
        Ok(command)
    }

    fn id(&self) -> String {
        format!("{PREFIX}{}", self.0.name)
    }

    /// Runs `command` in `scratch` under the time limit; its output files are read once its
    /// whole process group is gone.
    fn execute(
        &self,
        command: &mut Command,
        scratch: &Path,
    ) -> anyhow::Result<std::process::Output> {
        let (id, declared) = (self.id(), self.0.declared_in.display());
        let (stdout, stderr) = (scratch.join(".sans-stdout"), scratch.join(".sans-stderr"));
        let file = |p: &Path| {
            std::fs::File::create(p).with_context(|| format!("cannot write {}", p.display()))
        };
        command.current_dir(scratch).stdout(file(&stdout)?).stderr(file(&stderr)?);
        let (mut child, group) =
            crate::io::cleanup::spawn_in_group(command).with_context(|| {
                format!("{id}: cannot run `{}` (declared in {declared})", self.0.command[0])
            })?;
        let limit = TIMEOUT_OVERRIDE.get().copied().unwrap_or(self.0.timeout);
        let status = {
            let _group = group;
            let status = wait_at_most(&mut child, limit);
            // Whatever it started and left running goes with it.
            crate::io::cleanup::kill_group(child.id());
            status
        };
        let Some(status) = status? else {
            let _ = child.wait();
            bail!("{id}: `{}` did not finish within {} s (timeout_s in {declared}, or --exec-timeout): stopped it and every process it started", self.0.command.join(" "), limit.as_secs_f64());
        };
        let read =
            |p: &Path| console_tail(p).with_context(|| format!("cannot read {}", p.display()));
        Ok(std::process::Output { status, stdout: read(&stdout)?, stderr: read(&stderr)? })
    }
}

/// The child's exit status, or `None` if it was still running after `limit` (it is killed).
fn wait_at_most(
    child: &mut std::process::Child,
    limit: std::time::Duration,
) -> anyhow::Result<Option<std::process::ExitStatus>> {
    let deadline = std::time::Instant::now() + limit;
    let mut pause = std::time::Duration::from_millis(1);
    loop {
        if let Some(status) = child.try_wait()? {
            return Ok(Some(status));
        }
        if std::time::Instant::now() >= deadline {
            let _ = child.kill();
            return Ok(None);
        }
        std::thread::sleep(
            pause.min(deadline.saturating_duration_since(std::time::Instant::now())),
        );
        pause = (pause * 2).min(std::time::Duration::from_millis(20));
    }
}

/// Writes `mission` as `traject.dat` text and checks that the text reads back to the very
/// records (both readings), so the program is given exactly what the suite's filters read.
fn mission_text(mission: &Mission, path: &Path) -> anyhow::Result<Vec<u8>> {
    let mut text = vec![];
    write_records(Format::Dat, &mission.records, &mut text)?;
    let back = read_mission_from(path, text.as_slice())?;
    if let Some(k) =
        (0..mission.records.len()).find(|&k| back.records.get(k) != Some(&mission.records[k]))
    {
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

    fn run(
        &self,
        mission: &Mission,
        gains: &GainOverrides,
        _options: RunOptions,
    ) -> anyhow::Result<Run> {
        let id = self.id();
        gains.check_known(&id, self.gain_names())?;
        let (scratch, _registered) = crate::io::cleanup::made(
            || tempfile::Builder::new().prefix("sans-exec-").tempdir(),
            |t| t.path(),
        )
        .context("cannot make a scratch folder")?;
        let (mission_path, out) =
            (scratch.path().join("mission.dat"), scratch.path().join("states.csv"));
        std::fs::write(&mission_path, mission_text(mission, &mission_path)?)
            .with_context(|| format!("cannot write {}", mission_path.display()))?;
        // The overrides as the claimed profile's original reads them, written out.
        let gains = gains.as_read_by(self.0.profile);
        let mut command = self.command(&mission_path, &gains.to_argument(), &out)?;
        let output = self.execute(&mut command, scratch.path())?;
        if !output.status.success() {
            bail!(
                "{id}: `{}` failed ({}); its error output ends:\n  {}",
                self.0.command.join(" "),
                output.status,
                tail(&output.stderr)
            );
        }
        anyhow::ensure!(
            out.is_file(),
            "{id}: `{}` exited 0 but wrote no state CSV to {{out}}",
            self.0.command.join(" ")
        );
        let text = crate::io::bounded::read_to_string(&out, crate::io::bounded::LARGE)
            .with_context(|| format!("{id}: its state CSV"))?;
        let rows = parse_states(Path::new(&format!("{id}'s states")), &text)?;
        let failure = one_row_per_record(&id, &rows, mission)?;
        Ok(Run {
            states: StateTrajectory { precision: self.0.class.precision(), rows },
            events: vec![],
            failure,
            artifacts: Artifacts {
                console_out: output.stdout,
                console_err: output.stderr,
                ..Default::default()
            },
        })
    }
}

/// How much of an outside program's standard output and error is kept: its messages, not
/// its data (a program writing gigabytes there must not become gigabytes in memory).
const CONSOLE_TAIL: u64 = 64 << 10;

/// The last [`CONSOLE_TAIL`] bytes of a console file, after a line saying how many came
/// before when there were more.
fn console_tail(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::{Read as _, Seek as _};
    let mut file = std::fs::File::open(path)?;
    let start = file.metadata()?.len().saturating_sub(CONSOLE_TAIL);
    file.seek(std::io::SeekFrom::Start(start))?;
    let mut out =
        if start > 0 { format!("[… {start} bytes before]\n").into_bytes() } else { vec![] };
    file.take(CONSOLE_TAIL).read_to_end(&mut out)?;
    Ok(out)
}

/// A result is judged row by row against the mission's records: one row per record, in
/// order, each at its record's time (exactly, or as the single-float a LISP-precision program
/// reads it), or it cannot be judged at all — in every command alike. Fewer rows than records
/// is a run that stopped where its rows end (as a built-in filter's does: every command says
/// so, none takes it for a finished run); more, or a row at another time, is an error.
pub(crate) fn one_row_per_record(
    id: &str,
    rows: &[crate::io::states::StateRow],
    mission: &Mission,
) -> anyhow::Result<Option<super::Failure>> {
    let records = mission.records.len();
    anyhow::ensure!(
        rows.len() <= records,
        "{id}: wrote {} rows for the {records} records of the mission: expected one row per record",
        rows.len()
    );
    for (k, (row, record)) in rows.iter().zip(&mission.records).enumerate() {
        let (t, expected) = (row.time(), record.time());
        if t != expected && (t as f32) != (expected as f32) {
            bail!(
                "{id}'s states:{}: field `time`: expected record {}'s time {expected}, found {t} (one row per record, in order)",
                k + 2,
                k + 1
            );
        }
    }
    Ok(mission.records.get(rows.len()).map(|record| super::Failure {
        index: rows.len(),
        time: record.time(),
        message: format!(
            "{id} gave {} rows for the {records} records of the mission (one row per record expected)",
            rows.len()
        ),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::states::{Precision, COLUMNS};

    #[test]
    fn a_console_is_kept_by_its_last_64_kib() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("err");
        std::fs::write(&path, b"short\n").unwrap();
        assert_eq!(console_tail(&path).unwrap(), b"short\n");
        let mut long = vec![b'a'; 100];
        long.extend(vec![b'b'; CONSOLE_TAIL as usize]);
        std::fs::write(&path, &long).unwrap();
        let kept = console_tail(&path).unwrap();
        assert!(kept.starts_with(b"[\xe2\x80\xa6 100 bytes before]\n"));
        assert_eq!(kept.len(), "[… 100 bytes before]\n".len() + CONSOLE_TAIL as usize);
        assert!(kept.ends_with(b"bbb"));
    }

    #[test]
    fn a_result_has_one_row_per_record_at_its_time() {
        let mission =
            Mission::from_fn(3, |k| crate::io::mission::level_record(k as f64 * 0.1, false));
        let row = |t: f64| {
            let mut values = [None; 15];
            values[crate::io::states::column::TIME] = Some(t);
            crate::io::states::StateRow { values, step: crate::io::states::StepKind::Integrated }
        };
        let single = 0.2f32 as f64;
        assert!(one_row_per_record("exec:x", &[row(0.0), row(0.1), row(single)], &mission)
            .unwrap()
            .is_none());
        let short = one_row_per_record("exec:x", &[row(0.0), row(0.1)], &mission).unwrap().unwrap();
        assert_eq!((short.index, short.time), (2, 0.2));
        assert_eq!(
            short.message,
            "exec:x gave 2 rows for the 3 records of the mission (one row per record expected)"
        );
        let long = [row(0.0), row(0.1), row(0.2), row(0.3)];
        let long = one_row_per_record("exec:x", &long, &mission).unwrap_err();
        assert_eq!(
            long.to_string(),
            "exec:x: wrote 4 rows for the 3 records of the mission: expected one row per record"
        );
        let late =
            one_row_per_record("exec:x", &[row(0.0), row(999.0), row(0.2)], &mission).unwrap_err();
        assert_eq!(late.to_string(), "exec:x's states:3: field `time`: expected record 2's time 0.1, found 999 (one row per record, in order)");
    }

    fn raw(name: &str, command: &[&str], (profile, variant, float): (&str, &str, &str)) -> Raw {
        Raw {
            name: name.into(),
            command: command.iter().map(|c| c.to_string()).collect(),
            profile: profile.into(),
            variant: variant.into(),
            float: (!float.is_empty()).then(|| float.into()),
            columns: None,
            timeout_s: None,
        }
    }

    /// Each field of a declaration is read as documented (`old` for `original` too, the
    /// C++'s gains for the C++ profile), the class is the claimed profile's whatever the
    /// program says, and anything else is named with what was expected.
    #[test]
    fn declarations_are_read_field_by_field() {
        let path = Path::new("dir/implementations.toml");
        let d =
            declaration(raw("my.port-1_x", &["./run", "{mission}"], ("clean", "old", "")), path)
                .unwrap();
        assert_eq!(
            (d.profile, d.variant, d.class, d.gain_names),
            (
                Profile::Clean,
                Variant::Original,
                ToleranceClass::Double,
                crate::io::gains::LISP_GAINS
            )
        );
        assert_eq!(
            (d.name.as_str(), d.command.len(), d.declared_in.as_path()),
            ("my.port-1_x", 2, path)
        );
        let c = declaration(raw("c", &["x"], ("cpp", "new", "double-with-float-matrices")), path)
            .unwrap();
        assert_eq!(
            (c.profile, c.variant, c.class, c.gain_names),
            (
                Profile::Cpp,
                Variant::New,
                ToleranceClass::DoubleWithFloatMatrices,
                crate::io::gains::CPP_GAINS
            )
        );
        let l = declaration(raw("l", &["x"], ("lisp", "original", "single")), path).unwrap();
        assert_eq!(
            (l.profile, l.variant, l.class),
            (Profile::Lisp, Variant::Original, ToleranceClass::Single)
        );
        let ok = ("lisp", "new", "single");
        for (bad, expected) in [
            (raw("", &["x"], ok), "name: expected letters, digits, `-`, `_` or `.`"),
            (raw("a b", &["x"], ok), "name: expected letters, digits, `-`, `_` or `.`"),
            (raw("a", &[], ok), "command: expected the program and its arguments, found nothing"),
            (raw("a", &[""], ok), "command: expected the program and its arguments, found nothing"),
            (
                raw("a", &["x"], ("fortran", "new", "single")),
                "profile: expected lisp, cpp or clean, found `fortran`",
            ),
            (
                raw("a", &["x"], ("lisp", "newer", "single")),
                "variant: expected new or original, found `newer`",
            ),
            (
                raw("a", &["x"], ("lisp", "new", "half")),
                "float: expected single, double or double-with-float-matrices, found `half`",
            ),
        ] {
            assert_eq!(declaration(bad, path).unwrap_err().to_string(), expected);
        }
    }

    /// A class the claim does not imply is refused, naming the one it does: no program
    /// widens its own tolerance.
    #[test]
    fn a_declared_class_must_be_the_claimed_profiles() {
        let path = Path::new("implementations.toml");
        for (bad, expected) in [
            (
                raw("a", &["x"], ("cpp", "new", "single")),
                "float: the cpp profile implies `double-with-float-matrices` (the arithmetic of its original, which sets the tolerance), found `single`; give `double-with-float-matrices` or leave the key out",
            ),
            (
                raw("a", &["x"], ("lisp", "new", "double")),
                "float: the lisp profile implies `single` (the arithmetic of its original, which sets the tolerance), found `double`; give `single` or leave the key out",
            ),
            (
                raw("a", &["x"], ("clean", "new", "double-with-float-matrices")),
                "float: the clean profile implies `double` (the arithmetic of its original, which sets the tolerance), found `double-with-float-matrices`; give `double` or leave the key out",
            ),
        ] {
            assert_eq!(declaration(bad, path).unwrap_err().to_string(), expected);
        }
    }

    /// `columns`, when given, must hold every column the claimed profile keeps: the list of
    /// those missing is named; a name that is no column is named with the schema's.
    #[test]
    fn a_declaration_that_cannot_write_a_required_column_is_refused() {
        let path = Path::new("implementations.toml");
        let with = |profile: &str, columns: &[&str]| Raw {
            columns: Some(columns.iter().map(|c| c.to_string()).collect()),
            ..raw("a", &["x"], (profile, "new", ""))
        };
        let cpp = super::super::claimed_columns(Profile::Cpp).names();
        assert!(declaration(with("cpp", &cpp), path).is_ok());
        let mut all = COLUMNS.to_vec();
        assert!(declaration(with("clean", &all), path).is_ok());
        all.retain(|c| !["north", "bias_q"].contains(c));
        assert_eq!(
            declaration(with("clean", &all), path).unwrap_err().to_string(),
            format!("columns: the clean profile keeps {}; a program that does not write them cannot be judged against it (missing: north, bias_q)", COLUMNS.join(", "))
        );
        let lisp: Vec<&str> =
            cpp.iter().copied().filter(|c| *c != "depth" && *c != "v_down").collect();
        let refused = declaration(with("lisp", &lisp), path).unwrap_err().to_string();
        assert!(refused.ends_with("(missing: bias_p, bias_q, bias_r)"), "{refused}");
        let unknown = declaration(with("cpp", &["north", "speed"]), path).unwrap_err().to_string();
        assert!(
            unknown.starts_with("columns: expected state columns (time, north,")
                && unknown.ends_with("found `speed`"),
            "{unknown}"
        );
    }

    /// A declaration file's errors name the file, the line of a TOML error and the
    /// implementation (1-based) of a field's.
    #[test]
    fn a_declaration_file_names_its_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("implementations.toml");
        let one = |name: &str| {
            format!("[[implementation]]\nname = \"{name}\"\ncommand = [\"x\"]\nprofile = \"lisp\"\nvariant = \"new\"\nfloat = \"single\"\n")
        };
        let error = |text: &str| {
            std::fs::write(&path, text).unwrap();
            format!("{:#}", read_declarations(&path).unwrap_err())
        };
        let p = path.display();
        assert!(error(&(one("a") + &one("a")))
            .starts_with(&format!("{p}: implementation 2 (`a`): declared twice")));
        assert!(error(&(one("a") + &one("b").replace("\"lisp\"", "\"c\"")))
            .starts_with(&format!("{p}: implementation 2 (`b`): profile: expected")));
        assert!(
            error(&(one("a") + "\n[[implementation]]\nname = 3\n")).starts_with(&format!("{p}:9:")),
            "{}",
            error(&(one("a") + "\n[[implementation]]\nname = 3\n"))
        );
        assert!(error(&one("a").replace("float", "floats")).starts_with(&format!("{p}:6:")));
        std::fs::write(&path, one("a") + &one("b")).unwrap();
        let names: Vec<String> =
            read_declarations(&path).unwrap().into_iter().map(|d| d.name).collect();
        assert_eq!(names, ["a", "b"]);
        assert!(format!("{:#}", read_declarations(&dir.path().join("none.toml")).unwrap_err())
            .starts_with("cannot read"));
        assert_eq!(toml_line("a\nb\nc", Some(4..5)), ":3");
        assert_eq!(toml_line("a", None), "");
    }

    /// The command runs with `{mission}`, `{gains}`, `{out}` and `{here}` replaced in every
    /// argument, the same three given in the environment, and nothing on standard input.
    #[test]
    fn the_command_has_its_placeholders_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let declared = declaration(
            raw(
                "a",
                &["{here}/run", "--in={mission}", "{gains}", "{out}{out}"],
                ("lisp", "new", "single"),
            ),
            &dir.path().join("implementations.toml"),
        )
        .unwrap();
        let outside = Outside(declared);
        let here = dir.path().canonicalize().unwrap();
        let command = outside
            .command(Path::new("/s/mission.dat"), "k1=0.4", Path::new("/s/states.csv"))
            .unwrap();
        assert_eq!(command.get_program(), here.join("run").as_os_str());
        let args: Vec<&std::ffi::OsStr> = command.get_args().collect();
        assert_eq!(args, ["--in=/s/mission.dat", "k1=0.4", "/s/states.csv/s/states.csv"]);
        let env: Vec<(&std::ffi::OsStr, Option<&std::ffi::OsStr>)> = command.get_envs().collect();
        for (key, value) in [
            ("SANS_MISSION", "/s/mission.dat"),
            ("SANS_GAINS", "k1=0.4"),
            ("SANS_OUT", "/s/states.csv"),
        ] {
            assert!(
                env.contains(&(std::ffi::OsStr::new(key), Some(std::ffi::OsStr::new(value)))),
                "{key}"
            );
        }
        assert_eq!(outside.id(), "exec:a");
        let dynamic: &dyn Implementation = &outside;
        assert_eq!(
            (dynamic.id(), dynamic.gain_names()),
            ("exec:a".to_string(), crate::io::gains::LISP_GAINS)
        );
        // Declared in the current folder (a bare file name): `{here}` is that folder.
        let bare = Outside(
            declaration(
                raw("b", &["x"], ("lisp", "new", "single")),
                Path::new("implementations.toml"),
            )
            .unwrap(),
        );
        assert_eq!(bare.here().unwrap(), std::env::current_dir().unwrap().canonicalize().unwrap());
        assert_eq!(tail(b"1\n2\n3\n4\n5\n6\n7\n"), "3\n  4\n  5\n  6\n  7");
        assert_eq!(tail(b"only"), "only");
    }

    /// A run gives the states its program writes, in its declared float type, with its
    /// console; a program that fails, writes nothing, or is given gains it does not take is an
    /// error that names it; a record with no exact decimal text is refused before it runs.
    #[test]
    fn an_outside_run_reads_what_its_program_writes_and_names_its_failures() {
        let dir = tempfile::tempdir().unwrap();
        let declared_in = dir.path().join("implementations.toml");
        // One row per record, at its time (t = 0 and 0.1).
        let row = |t: &str| format!("{t}{},I\n", ",0.25".repeat(14));
        let states = format!("{},step\n{}{}", COLUMNS.join(","), row("0"), row("0.1"));
        let program = |script: &str| {
            Outside(
                declaration(
                    raw("sh", &["sh", "-c", script, "sh", &states], ("cpp", "new", "")),
                    &declared_in,
                )
                .unwrap(),
            )
        };
        let mission = Mission {
            records: vec![
                crate::io::mission::MissionRecord::from_wide([0.0; 16]),
                crate::io::mission::MissionRecord::from_wide(std::array::from_fn(|k| match k {
                    crate::io::mission::field::GPS_FIX => 1.0,
                    crate::io::mission::field::TIME => 0.1,
                    _ => 0.1 * k as f64,
                })),
            ],
        };
        // The program is given the mission as `traject.dat` text, `{here}` the declaration's
        // folder.
        let mut expected = vec![];
        write_records(Format::Dat, &mission.records, &mut expected).unwrap();
        std::fs::write(dir.path().join("expected.dat"), &expected).unwrap();
        let none = GainOverrides::default();
        let run =
            program("cmp -s \"$SANS_MISSION\" {here}/expected.dat || exit 9; printf '%s' \"$1\" > \"$SANS_OUT\"; echo said; echo warned >&2").run(&mission, &none, RunOptions::default()).unwrap();
        assert_eq!(run.states.precision, Precision::Double);
        assert_eq!((run.states.rows.len(), run.states.rows[0].values[1]), (2, Some(0.25)));
        assert_eq!(
            (run.artifacts.console_out, run.artifacts.console_err),
            (b"said\n".to_vec(), b"warned\n".to_vec())
        );
        let failed = program("echo broke >&2; exit 3")
            .run(&mission, &none, RunOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            failed.starts_with("exec:sh: `sh -c echo broke >&2; exit 3 sh")
                && failed.contains("failed (exit status: 3); its error output ends:\n  broke"),
            "{failed}"
        );
        let silent =
            program("true").run(&mission, &none, RunOptions::default()).unwrap_err().to_string();
        assert!(silent.contains("exited 0 but wrote no state CSV to {out}"), "{silent}");
        let gains = GainOverrides::parse("kb=0.1").unwrap();
        assert!(
            program("true").run(&mission, &gains, RunOptions::default()).is_err(),
            "the C++ profile takes no kb"
        );
        let inexact = Mission {
            records: vec![crate::io::mission::MissionRecord { wide: [0.1; 16], single: [0.2; 16] }],
        };
        let refused =
            program("true").run(&inexact, &none, RunOptions::default()).unwrap_err().to_string();
        assert!(refused.starts_with("record 1 of the mission has no decimal text"), "{refused}");
    }
}
