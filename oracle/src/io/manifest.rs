//! Fixture manifests (`fixture.toml`): what a mission is, where it came from and how it was
//! made.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};

use crate::io::gains::GainOverrides;

/// A fixture manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Fixture name; snapshot names derive from it.
    pub name: String,
    /// Where the data came from (a thesis mission, a generator run, a recording).
    pub origin: String,
    /// The mission file, relative to the manifest.
    pub mission: String,
    /// The generator id (`sim-lisp`, `sim-ref`) or `recorded`.
    pub generator: String,
    pub units: Units,
    /// The water current the generator was given (none for recordings).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub currents: Option<Currents>,
    pub noise: Noise,
    /// Trajectory segments file, relative to the manifest, when not the thesis's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<String>,
    #[serde(default)]
    pub notes: String,
    /// For recordings: licence of the source data.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub licence: Option<String>,
    /// For recordings: the mapping file used, as text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mapping: Option<String>,
    /// For recordings: SHA-256 of each source file, by file name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub sources: BTreeMap<String, String>,
    /// The share of the mission's records each comparison must cover (0 < coverage ≤ 1;
    /// default every record): below it `check` fails, naming why the rest was not compared.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<f64>,
    /// For recordings: how the heading was made (e.g. unwrapped from a magnetometer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<String>,
    /// The truth file (time, true north and east in ft at each record), relative to the
    /// manifest: recordings with a reference pose, and `sim-ref` (whose fix records carry
    /// the noisy GPS). Without it the truth is the mission's own position fields (`sim-lisp`
    /// adds no GPS noise), or, for a recording, only the GPS fixes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<String>,
    /// For recordings whose speed is not through the water: `ground` or `air`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<String>,
    /// For recordings: samples dropped on import (invalid, outside `valid_range`), by stream.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub dropped: BTreeMap<String, u64>,
    /// Named gain sets (`[[gains]]`): `check` runs every must-agree pair under each as well
    /// as under the defaults, and the snapshots pin each set's `impls` with it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gains: Vec<GainSet>,
}

/// One named gain set of a fixture (e.g. an Appendix A figure's caption). A gain not given
/// keeps each implementation's own default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainSet {
    /// A plain name (letters, digits, `-`, `_`, `.`), unique in the manifest; snapshot names
    /// derive from it.
    pub name: String,
    /// What the set stands for, e.g. the thesis's caption.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub caption: String,
    /// The implementations the snapshots pin under this set (every port when empty); `check`
    /// runs every must-agree pair whatever this says.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub impls: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k1: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k3: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k4: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kb: Option<f64>,
}

impl GainSet {
    /// The set as `--gains` text (`k1=0,k3=0.1`).
    pub fn text(&self) -> String {
        let given =
            [("k1", self.k1), ("k2", self.k2), ("k3", self.k3), ("k4", self.k4), ("kb", self.kb)];
        given
            .iter()
            .filter_map(|(n, v)| v.map(|v| format!("{n}={v:?}")))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// The set's gains, validated as `--gains` is.
    pub fn gains(&self) -> anyhow::Result<GainOverrides> {
        GainOverrides::parse(&self.text())
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Units {
    pub length: String,
    pub time: String,
    pub angle: String,
}

impl Default for Units {
    /// The thesis's units.
    fn default() -> Self {
        Units { length: "ft".into(), time: "s".into(), angle: "rad".into() }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Currents {
    /// ft/s
    pub north: f64,
    /// ft/s
    pub east: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    /// `none`, `thesis`, or a noise-model file for `sim-ref`.
    pub model: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// The RNG that drew it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rng: Option<String>,
}

impl Manifest {
    pub fn read(path: &Path) -> anyhow::Result<Manifest> {
        let text = crate::io::bounded::read_to_string(path, crate::io::bounded::SMALL)?;
        let manifest: Manifest = toml::from_str(&text)
            .with_context(|| format!("{}: not a valid fixture manifest", path.display()))?;
        manifest.check_gain_sets().with_context(|| format!("{}: [[gains]]", path.display()))?;
        if let Some(c) = manifest.coverage {
            // The key's own line (a top-level key: the first line that sets it).
            let line = text
                .lines()
                .position(|l| {
                    l.trim_start()
                        .strip_prefix("coverage")
                        .is_some_and(|r| r.trim_start().starts_with('='))
                })
                .map_or(1, |k| k + 1);
            anyhow::ensure!(
                c > 0.0 && c <= 1.0,
                "{}:{line}: coverage: expected a share of the records above 0 and at most 1, found {c}",
                path.display()
            );
        }
        Ok(manifest)
    }

    /// Every gain set named plainly and once, with valid gains (that its `impls` are ports is
    /// the registry's to say: `registry::check_snapshot_ids`).
    fn check_gain_sets(&self) -> anyhow::Result<()> {
        anyhow::ensure!(
            self.gains.len() <= MAX_GAIN_SETS,
            "{} gain sets, more than the {MAX_GAIN_SETS} a fixture may name (each runs every must-agree pair and its negative controls in `check`): split them over fixtures, or use `sans sweep --grid`",
            self.gains.len()
        );
        let mut names = std::collections::HashSet::new();
        for (k, set) in self.gains.iter().enumerate() {
            let plain = !set.name.is_empty()
                && !set.name.starts_with('.')
                && set.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
            anyhow::ensure!(
                plain,
                "set {}: name `{}`: expected a plain name (letters, digits, -, _, .)",
                k + 1,
                set.name.escape_debug()
            );
            anyhow::ensure!(names.insert(set.name.as_str()), "`{}` is named twice", set.name);
            set.gains().with_context(|| format!("`{}`", set.name))?;
        }
        Ok(())
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a manifest serializes")
    }

    /// The mission file's path, which may not leave the manifest's folder.
    pub fn mission_path(&self, manifest_path: &Path) -> anyhow::Result<std::path::PathBuf> {
        contained_path(manifest_path, &self.mission)
    }
}

/// Every `fixture.toml` under `dir`, sorted by path.
pub fn discover_fixtures(dir: &Path) -> anyhow::Result<Vec<(std::path::PathBuf, Manifest)>> {
    anyhow::ensure!(
        dir.is_dir(),
        "{}: no such folder: expected the fixtures folder (`fixtures/` of the repository: run from its root, or give --fixtures FOLDER)",
        dir.display()
    );
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    // Each folder once, however symlinks loop back into the tree.
    let mut seen = std::collections::BTreeSet::new();
    while let Some(d) = stack.pop() {
        if !seen.insert(d.canonicalize().with_context(|| format!("cannot list {}", d.display()))?) {
            continue;
        }
        for entry in
            std::fs::read_dir(&d).with_context(|| format!("cannot list {}", d.display()))?
        {
            let path = entry?.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.file_name().is_some_and(|n| n == "fixture.toml") {
                let manifest = Manifest::read(&path)?;
                out.push((path, manifest));
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(out)
}

/// The most gain sets one fixture may name (the thesis's fixtures name up to 23).
pub const MAX_GAIN_SETS: usize = 1000;

/// `relative` resolved against the folder of `manifest_path`, refusing absolute paths and `..`.
pub fn contained_path(manifest_path: &Path, relative: &str) -> anyhow::Result<std::path::PathBuf> {
    let rel = Path::new(relative);
    if rel.is_absolute() || rel.components().any(|c| !matches!(c, std::path::Component::Normal(_)))
    {
        anyhow::bail!(
            "{}: path `{relative}` must stay inside the fixture folder",
            manifest_path.display()
        );
    }
    Ok(manifest_path.parent().unwrap_or(Path::new(".")).join(rel))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifest_round_trips_and_rejects_unknown_fields_and_escapes() {
        let m = Manifest {
            name: "x".into(),
            origin: "test".into(),
            mission: "mission.dat".into(),
            generator: "sim-lisp".into(),
            units: Units::default(),
            currents: Some(Currents { north: 0.5, east: 1.0 }),
            noise: Noise { model: "none".into(), seed: None, rng: None },
            trajectory: None,
            notes: String::new(),
            licence: None,
            mapping: None,
            sources: BTreeMap::new(),
            coverage: None,
            heading: None,
            truth: None,
            speed: None,
            dropped: BTreeMap::new(),
            gains: vec![],
        };
        #[cfg(unix)]
        {
            // A symlink loop under the fixtures is listed once, not forever.
            let dir = tempfile::tempdir().unwrap();
            let f = dir.path().join("a");
            std::fs::create_dir(&f).unwrap();
            std::fs::write(f.join("fixture.toml"), m.to_toml()).unwrap();
            std::os::unix::fs::symlink(dir.path(), f.join("loop")).unwrap();
            std::os::unix::fs::symlink(&f, dir.path().join("b")).unwrap();
            assert_eq!(discover_fixtures(dir.path()).unwrap().len(), 1);
        }
        let back: Manifest = toml::from_str(&m.to_toml()).unwrap();
        assert_eq!(back, m);
        assert!(toml::from_str::<Manifest>(&(m.to_toml() + "colour = 1\n")).is_err());
        assert!(contained_path(Path::new("f/fixture.toml"), "../x").is_err());
        assert!(contained_path(Path::new("f/fixture.toml"), "/etc/passwd").is_err());
        assert_eq!(
            contained_path(Path::new("f/fixture.toml"), "m.dat").unwrap(),
            Path::new("f/m.dat")
        );
    }

    const MINIMAL: &str = "name = \"x\"\norigin = \"o\"\nmission = \"m.dat\"\ngenerator = \"sim-lisp\"\n[units]\nlength = \"ft\"\ntime = \"s\"\nangle = \"rad\"\n[noise]\nmodel = \"none\"\n";

    fn read_with(gains: &str) -> anyhow::Result<Manifest> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fixture.toml");
        std::fs::write(&path, format!("{MINIMAL}{gains}")).unwrap();
        Manifest::read(&path).map_err(|e| anyhow::anyhow!("{e:#}"))
    }

    #[test]
    fn a_coverage_outside_its_range_is_named_by_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fixture.toml");
        for (value, ok) in
            [("1.0", true), ("0.25", true), ("0", false), ("2", false), ("-0.5", false)]
        {
            let (first, rest) = MINIMAL.split_at(MINIMAL.find("mission").unwrap());
            std::fs::write(&path, format!("{first}coverage = {value}\n{rest}")).unwrap();
            match Manifest::read(&path) {
                Ok(m) => assert!(ok && m.coverage == Some(value.parse().unwrap()), "{value}"),
                Err(e) => {
                    let e = e.to_string();
                    assert!(!ok && e.contains("fixture.toml:3: coverage: expected a share of the records above 0 and at most 1"), "{value}: {e}");
                }
            }
        }
    }

    #[test]
    fn a_fixture_names_at_most_its_limit_of_gain_sets() {
        let sets = |n: usize| {
            (0..n).map(|k| format!("[[gains]]\nname = \"s{k}\"\nk1 = 0.5\n")).collect::<String>()
        };
        assert_eq!(read_with(&sets(MAX_GAIN_SETS)).unwrap().gains.len(), MAX_GAIN_SETS);
        let e = read_with(&sets(MAX_GAIN_SETS + 1)).unwrap_err().to_string();
        assert!(e.contains("1001 gain sets, more than the 1000 a fixture may name"), "{e}");
    }

    #[test]
    fn gain_sets_read_back_as_gains_text() {
        let m = read_with("[[gains]]\nname = \"A-11\"\ncaption = \"Figure A-11\"\nimpls = [\"lisp-old\"]\nk1 = 0.0\nk3 = 0.1\n\n[[gains]]\nname = \"all\"\nk4 = 1\n").unwrap();
        assert_eq!(m.gains.len(), 2);
        assert_eq!(m.gains[0].text(), "k1=0.0,k3=0.1");
        assert_eq!(m.gains[0].gains().unwrap().wide("k3"), Some(0.1));
        assert_eq!(m.gains[1].text(), "k4=1.0");
        let back: Manifest = toml::from_str(&m.to_toml()).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn a_bad_gain_set_is_named_with_its_manifest() {
        let cases = [
            ("[[gains]]\nname = \"a b\"\n", "set 1: name `a b`: expected a plain name"),
            ("[[gains]]\nname = \".hidden\"\n", "set 1: name `.hidden`"),
            ("[[gains]]\nname = \"A\"\n[[gains]]\nname = \"A\"\n", "`A` is named twice"),
            ("[[gains]]\nname = \"A\"\nk1 = 25.0\n", "`A`: --gains: `k1` = 25 is out of range"),
            ("[[gains]]\nname = \"A\"\nk2 = -1.0\n", "`k2` = -1 is out of range"),
            ("[[gains]]\nname = \"A\"\nk5 = 1.0\n", "unknown field `k5`"),
            ("[[gains]]\nk1 = 1.0\n", "missing field `name`"),
        ];
        for (gains, expected) in cases {
            let err = read_with(gains).unwrap_err().to_string();
            assert!(
                err.contains("fixture.toml") && err.contains(expected),
                "{gains:?}: expected `{expected}` in {err}"
            );
        }
    }
}
