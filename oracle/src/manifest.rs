//! Fixture manifests (`fixture.toml`): what a mission is, where it came from and how it was
//! made.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};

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
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        toml::from_str(&text).with_context(|| format!("{}: not a valid fixture manifest", path.display()))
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
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    // Each folder once, however symlinks loop back into the tree.
    let mut seen = std::collections::BTreeSet::new();
    while let Some(d) = stack.pop() {
        if !seen.insert(d.canonicalize().with_context(|| format!("cannot list {}", d.display()))?) {
            continue;
        }
        for entry in std::fs::read_dir(&d).with_context(|| format!("cannot list {}", d.display()))? {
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

/// `relative` resolved against the folder of `manifest_path`, refusing absolute paths and `..`.
pub fn contained_path(manifest_path: &Path, relative: &str) -> anyhow::Result<std::path::PathBuf> {
    let rel = Path::new(relative);
    if rel.is_absolute() || rel.components().any(|c| !matches!(c, std::path::Component::Normal(_))) {
        anyhow::bail!("{}: path `{relative}` must stay inside the fixture folder", manifest_path.display());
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
            heading: None,
            truth: None,
            speed: None,
            dropped: BTreeMap::new(),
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
        assert_eq!(contained_path(Path::new("f/fixture.toml"), "m.dat").unwrap(), Path::new("f/m.dat"));
    }
}
