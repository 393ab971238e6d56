//! The true position a run's navigation error is measured against, kept apart from the GPS:
//! a mission's position fields hold the GPS measurement on fix records, which is not the
//! truth once the GPS has noise.

use std::path::Path;

use crate::io::manifest::Manifest;
use crate::io::mission::{field, Mission, MissionRecord};

/// A truth file's rows: time, true north and east (ft).
pub type TruthRows = Vec<(f64, f64, f64)>;

/// Where a fixture's truth comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum TruthSource {
    /// The fixture's truth file (a recording's reference pose, `sim-ref`'s true track).
    File(String),
    /// The mission's own position fields: the generator adds no GPS noise (`sim-lisp`).
    MissionFields,
    /// A recording without a reference: only the GPS fixes, so only the error just before
    /// each period of fixes is measured (against the first fix).
    GpsFixesOnly,
}

/// The true north and east (ft) at each mission record, where known.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    pub source: TruthSource,
    pub positions: Vec<Option<(f64, f64)>>,
}

impl TruthSource {
    /// Says what the errors are measured against, for reports.
    pub fn describe(&self) -> String {
        match self {
            TruthSource::File(f) => format!("the true position in {f}"),
            TruthSource::MissionFields => "the true position (the mission's position fields; the generator adds no GPS noise)".into(),
            TruthSource::GpsFixesOnly => "GPS fixes only (the recording has no reference position): the error just before each period of fixes".into(),
        }
    }
}

/// A record's own position fields, north and east ([`Truth::mission_fields`]).
pub fn mission_position(record: &MissionRecord) -> Option<(f64, f64)> {
    Some((record.wide[field::NORTH], record.wide[field::EAST]))
}

impl Truth {
    /// The mission's position fields at every record.
    pub fn mission_fields(mission: &Mission) -> Truth {
        Truth {
            source: TruthSource::MissionFields,
            positions: mission.records.iter().map(mission_position).collect(),
        }
    }

    /// The GPS position on fix records only.
    pub fn gps_fixes(mission: &Mission) -> Truth {
        let positions = mission
            .records
            .iter()
            .map(|r| r.gps_fix().then_some((r.wide[field::NORTH], r.wide[field::EAST])))
            .collect();
        Truth { source: TruthSource::GpsFixesOnly, positions }
    }

    /// A fixture's truth: its truth file, else the mission's fields for a generator without
    /// GPS noise, else (a recording) the GPS fixes.
    pub fn of_fixture(
        manifest_path: &Path,
        manifest: &Manifest,
        mission: &Mission,
    ) -> anyhow::Result<Truth> {
        match (&manifest.truth, manifest.generator.as_str()) {
            (Some(file), _) => {
                let path = crate::io::manifest::contained_path(manifest_path, file)?;
                let rows = read_truth(&path)?;
                Self::aligned(&path, &rows, mission)
            }
            (None, "recorded") => Ok(Self::gps_fixes(mission)),
            (None, "sim-ref") if manifest.noise.model != "none" => {
                anyhow::bail!("{}: a sim-ref fixture with GPS noise needs its truth file (`truth = \"truth.csv\"`, written by `sans simulate --manifest`)", manifest_path.display())
            }
            (None, _) => Ok(Self::mission_fields(mission)),
        }
    }

    /// Truth rows matched to the mission's records by time (within a microsecond).
    pub(crate) fn aligned(
        path: &Path,
        rows: &[(f64, f64, f64)],
        mission: &Mission,
    ) -> anyhow::Result<Truth> {
        let mut positions = vec![None; mission.records.len()];
        let mut j = 0;
        for (line, (t, n, e)) in rows.iter().enumerate() {
            anyhow::ensure!(
                t.is_finite() && n.is_finite() && e.is_finite(),
                "{}:{}: expected finite numbers",
                path.display(),
                line + 2
            );
            while j < mission.records.len() && mission.records[j].time() < t - 1e-6 {
                j += 1;
            }
            if j == mission.records.len() || (mission.records[j].time() - t).abs() > 1e-6 {
                anyhow::bail!(
                    "{}:{}: time {t} is not the time of a mission record",
                    path.display(),
                    line + 2
                );
            }
            positions[j] = Some((*n, *e));
        }
        // A truth may be sparser than the mission (a reference pose at 1 Hz), but it must span
        // it: records before its first row or after its last would be left out of every
        // statistic unsaid.
        let records = mission.records.len();
        if let Some(k) =
            [0, records.saturating_sub(1)].into_iter().find(|&k| positions.get(k) == Some(&None))
        {
            let (first, last) =
                (rows.first().map_or(f64::NAN, |r| r.0), rows.last().map_or(f64::NAN, |r| r.0));
            anyhow::bail!(
                "{}: the truth spans t = {first} … {last} s ({} rows) but not the mission's record {} (t = {}): expected a row at the mission's first and last record's time, and between as often as it has one",
                path.display(),
                rows.len(),
                k + 1,
                mission.records[k].time(),
            );
        }
        Ok(Truth {
            source: TruthSource::File(
                path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
            ),
            positions,
        })
    }
}

/// Reads a fixture's truth file: (time, north, east).
pub fn read_truth(path: &Path) -> anyhow::Result<Vec<(f64, f64, f64)>> {
    let text = crate::io::bounded::read_to_string(path, crate::io::bounded::LARGE)?;
    let mut out = vec![];
    for (i, line) in text.lines().enumerate().skip(1) {
        let v: Vec<f64> =
            line.split(',').map(|x| x.parse()).collect::<Result<_, _>>().map_err(|e| {
                anyhow::anyhow!("{}:{}: {e}: expected three numbers", path.display(), i + 1)
            })?;
        anyhow::ensure!(v.len() == 3, "{}:{}: expected three numbers", path.display(), i + 1);
        out.push((v[0], v[1], v[2]));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mission() -> Mission {
        Mission::from_fn(4, |k| {
            let mut v = [0.0; 16];
            v[field::TIME] = k as f64 * 0.1;
            v[field::NORTH] = 10.0 * k as f64;
            v[field::GPS_FIX] = (k == 2) as u8 as f64;
            v
        })
    }

    #[test]
    fn each_source_by_hand() {
        let m = mission();
        assert_eq!(Truth::mission_fields(&m).positions[3], Some((30.0, 0.0)));
        assert_eq!(Truth::gps_fixes(&m).positions, vec![None, None, Some((20.0, 0.0)), None]);
        let sparse = [(0.0, 0.5, 0.5), (0.1, 1.0, 2.0), (0.3, 3.0, 4.0)];
        let t = Truth::aligned(Path::new("truth.csv"), &sparse, &m).unwrap();
        assert_eq!(t.positions, vec![Some((0.5, 0.5)), Some((1.0, 2.0)), None, Some((3.0, 4.0))]);
        // One that ends, or starts, inside the mission: refused, naming the record it misses.
        for (rows, record) in [
            (&sparse[..2], "record 4 (t = 0.30000000000000004)"),
            (&sparse[1..], "record 1 (t = 0)"),
        ] {
            let e = Truth::aligned(Path::new("truth.csv"), rows, &m).unwrap_err().to_string();
            assert!(e.contains("truth.csv: the truth spans") && e.contains(record), "{e}");
        }
        let e = Truth::aligned(Path::new("truth.csv"), &[(0.15, 1.0, 2.0)], &m)
            .unwrap_err()
            .to_string();
        assert!(e.contains("truth.csv:2: time 0.15"), "{e}");
        assert!(Truth::aligned(Path::new("truth.csv"), &[(0.1, f64::NAN, 2.0)], &m).is_err());
    }
}
